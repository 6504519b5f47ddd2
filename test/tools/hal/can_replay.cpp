// can_replay FILE.log: feeds a `candump -l` log back through the Mini-Cheetah codec and prints
// one CSV line per decoded motor frame:
//   time,bus,can_id,kind,joint,p,v,kp,kd,tau
// kind is command, reply, or for control frames enter_motor_mode / exit_motor_mode /
// zero_position; fields a kind does not have are empty. joint is 0..11 (FR, FL, RR, RL x
// hip, thigh, calf). Other frames (error frames, IMU, unknown ids) are counted on stderr.
//
// The leg of a bus is the number its name ends in (can0 -> FR, vcan3 -> RL); --bus NAME=LEG
// overrides it. --master-id HEX is the replies' id (default 000).
#include "candump_log.hpp"
#include "hal/can/motor_codec.hpp"
#include "hal/types.hpp"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>

using namespace locopush;

namespace {

struct Options {
  const char* file = nullptr;
  std::uint32_t master_id = 0;
  std::map<std::string, int> legs;
};

int leg_of(const Options& o, const std::string& bus) {
  const auto it = o.legs.find(bus);
  if (it != o.legs.end()) return it->second;
  if (bus.empty() || !std::isdigit(static_cast<unsigned char>(bus.back()))) return -1;
  const int leg = bus.back() - '0';
  return leg < hal::kNumLegs ? leg : -1;
}

bool parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--master-id" && i + 1 < argc) {
      o.master_id = static_cast<std::uint32_t>(std::strtoul(argv[++i], nullptr, 16));
    } else if (a == "--bus" && i + 1 < argc) {
      const std::string spec = argv[++i];
      const std::size_t eq = spec.find('=');
      if (eq == std::string::npos) return false;
      o.legs[spec.substr(0, eq)] = std::atoi(spec.c_str() + eq + 1);
    } else if (o.file == nullptr && a.rfind("--", 0) != 0) {
      o.file = argv[i];
    } else {
      return false;
    }
  }
  return o.file != nullptr;
}

const char* control_name(hal::MotorControl c) {
  switch (c) {
    case hal::MotorControl::EnterMotorMode: return "enter_motor_mode";
    case hal::MotorControl::ExitMotorMode: return "exit_motor_mode";
    case hal::MotorControl::ZeroPosition: return "zero_position";
  }
  return "control";
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse_args(argc, argv, o)) {
    std::fprintf(stderr, "usage: can_replay FILE.log [--master-id HEX] [--bus NAME=LEG]...\n");
    return 2;
  }
  std::ifstream in(o.file);
  if (!in) {
    std::perror(o.file);
    return 1;
  }
  const hal::MotorRanges ranges;
  long commands = 0, replies = 0, controls = 0, errors = 0, other = 0, unparsable = 0;
  std::printf("time,bus,can_id,kind,joint,p,v,kp,kd,tau\n");
  std::string line;
  tools::CandumpRecord r;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (!tools::parse_candump_line(line, r)) {
      ++unparsable;
      continue;
    }
    const hal::CanFrame& f = r.frame;
    const int leg = leg_of(o, r.bus);
    char head[96];
    std::snprintf(
        head, sizeof(head), "%lld.%06lld,%s,%03X", static_cast<long long>(r.time_us / 1000000),
        static_cast<long long>(r.time_us % 1000000), r.bus.c_str(), f.id & hal::kCanEffMask);
    hal::MotorControl what;
    hal::JointCommand c;
    hal::MotorReply reply;
    const bool motor_id = f.id >= 1 && f.id <= hal::kJointsPerLeg;
    if (f.id & hal::kCanErrFlag) {
      ++errors;
    } else if (leg < 0) {
      ++other;
    } else if (motor_id && hal::decode_control(f, what)) {
      std::printf("%s,%s,%d,,,,,\n", head, control_name(what),
                  leg * 3 + static_cast<int>(f.id) - 1);
      ++controls;
    } else if (motor_id && hal::decode_command(f, ranges, c) == hal::Status::Ok) {
      std::printf("%s,command,%d,%.6f,%.6f,%.6f,%.6f,%.6f\n", head,
                  leg * 3 + static_cast<int>(f.id) - 1, c.q, c.dq, c.kp, c.kd, c.tau_ff);
      ++commands;
    } else if (f.id == o.master_id && hal::decode_reply(f, ranges, reply) == hal::Status::Ok &&
               reply.motor_id >= 1 && reply.motor_id <= hal::kJointsPerLeg) {
      std::printf("%s,reply,%d,%.6f,%.6f,,,%.6f\n", head, leg * 3 + reply.motor_id - 1, reply.q,
                  reply.dq, reply.tau);
      ++replies;
    } else {
      ++other;
    }
  }
  std::fprintf(
      stderr,
      "commands %ld, replies %ld, control %ld, error frames %ld, other %ld, unparsable lines %ld\n",
      commands, replies, controls, errors, other, unparsable);
  return 0;
}
