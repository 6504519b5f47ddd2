// fuzz_seeds DIR: writes seed corpora for the fuzz targets into DIR/<target>/: CRC-valid
// MAVLink frames (plain, signed, trimmed, full length, after garbage, behind other messages),
// motor, control, error and IMU frames, candump lines, and the simulator's path, obstacle and
// config files.
#include "hal/can/imu_codec.hpp"
#include "hal/can/motor_codec.hpp"
#include "hal/mocap/mavlink.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace locopush::hal;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::string root;
int written = 0;

void save(const std::string& target, const std::string& name, const Bytes& bytes) {
  const std::string dir = root + "/" + target;
  ::mkdir(dir.c_str(), 0755);
  std::FILE* f = std::fopen((dir + "/" + name).c_str(), "wb");
  if (f == nullptr) return;
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  ++written;
}

Bytes mocap_frame(std::uint8_t compid, std::uint8_t seq, std::uint64_t t,
                  const std::uint8_t* sig = nullptr) {
  AttPosMocap m;
  m.sysid = 1;
  m.compid = compid;
  m.seq = seq;
  m.time_usec = t;
  m.q[0] = 0.9f;
  m.q[3] = 0.4359f;
  m.x = 1.25f;
  m.y = -0.5f;
  m.z = -0.3f;
  Bytes out(kMavlinkMaxFrame);
  out.resize(encode_att_pos_mocap(m, out.data(), out.size(), sig));
  return out;
}

Bytes operator+(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

Bytes frame_case(std::uint8_t which, const CanFrame& f) {
  Bytes b = {which};
  std::uint8_t id[4];
  std::memcpy(id, &f.id, 4);
  b.insert(b.end(), id, id + 4);
  b.push_back(f.dlc);
  b.insert(b.end(), f.data, f.data + 8);
  return b;
}

void mavlink_seeds() {
  const std::uint8_t sig[kMavlinkSignatureLength] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
  save("fuzz_mavlink", "robot", Bytes{16} + mocap_frame(1, 1, 1000));
  save("fuzz_mavlink", "robot_and_box",
       Bytes{3} + mocap_frame(1, 1, 1000) + mocap_frame(2, 1, 1000) + mocap_frame(1, 2, 2000));
  save("fuzz_mavlink", "signed",
       Bytes{64} + mocap_frame(1, 1, 1000, sig) + mocap_frame(1, 2, 2000));
  save("fuzz_mavlink", "garbage_first", Bytes{7, 0xFD, 0x13, 0xFE, 0xFD} + mocap_frame(2, 9, 5000));

  AttPosMocap zero;
  zero.sysid = zero.compid = 1;
  Bytes trimmed(kMavlinkMaxFrame);
  trimmed.resize(encode_att_pos_mocap(zero, trimmed.data(), trimmed.size()));
  save("fuzz_mavlink", "trimmed", Bytes{1} + trimmed);

  std::uint8_t payload[kAttPosMocapMaxLength];
  for (std::size_t i = 0; i < sizeof(payload); ++i) payload[i] = static_cast<std::uint8_t>(i + 1);
  Bytes full(kMavlinkMaxFrame);
  full.resize(encode_mavlink_v2({3, 1, 2}, kAttPosMocapId, kAttPosMocapCrcExtra, payload,
                                sizeof(payload), nullptr, full.data(), full.size()));
  save("fuzz_mavlink", "full_length", Bytes{40} + full);

  const std::uint8_t heartbeat[9] = {0, 0, 0, 0, 6, 8, 0xC0, 4, 3};
  Bytes hb(kMavlinkMaxFrame);
  hb.resize(encode_mavlink_v2({1, 1, 1}, 0, 50, heartbeat, sizeof(heartbeat), nullptr, hb.data(),
                              hb.size()));
  save("fuzz_mavlink", "heartbeat_then_mocap", Bytes{9} + hb + mocap_frame(1, 1, 1000));
}

void codec_seeds() {
  const MotorRanges r;
  JointCommand c;
  c.q = 0.8;
  c.dq = -2.0;
  c.kp = 40.0;
  c.kd = 1.0;
  c.tau_ff = 3.5;
  Bytes doubles = {0};
  const double v[5] = {c.q, c.dq, c.kp, c.kd, c.tau_ff};
  const auto* p = reinterpret_cast<const std::uint8_t*>(v);
  doubles.insert(doubles.end(), p, p + sizeof(v));
  save("fuzz_can_codecs", "encode_command", doubles);

  CanFrame f;
  encode_command(2, c, r, f);
  save("fuzz_can_codecs", "command", frame_case(1, f));
  encode_reply(MotorReply{3, -1.6, 0.5, 2.0}, 0, r, f);
  save("fuzz_can_codecs", "reply", frame_case(1, f));
  save("fuzz_can_codecs", "control",
       frame_case(1, encode_control(1, MotorControl::EnterMotorMode)));
  CanFrame err;
  err.id = kCanErrFlag | 0x44;  // controller problem + bus-off
  err.dlc = 8;
  err.data[1] = 0x20;
  save("fuzz_can_codecs", "error_frame", frame_case(1, err));

  ImuSample s;
  s.gyro[2] = 0.5;
  s.accel[2] = 9.81;
  CanFrame imu[kImuFramesPerSample];
  encode_imu(s, 5, kImuDefaultBaseId, imu);
  Bytes parts = {2};
  for (const CanFrame& part : imu) {
    const Bytes b = frame_case(0, part);
    parts.insert(parts.end(), b.begin() + 1, b.end());
  }
  save("fuzz_can_codecs", "imu_sample", parts);
}

void candump_seeds() {
  const char* lines[] = {"(1700000000.123456) can0 001#8A3D7771483338FF\n",
                         "(1700000000.123500) can0 000#0270A38CC680\n",
                         "(1700000000.123600) vcan2 20000040#0000000000000000\n",
                         "(0.000001) can1 1ABCDEF0#11\n",
                         "(0.000001) can1 7FF#R\n",
                         "(12.000000) can4 100#FF3F0000000000A0\n"};
  int i = 0;
  for (const char* line : lines) {
    save("fuzz_candump", "line" + std::to_string(i++), Bytes(line, line + std::strlen(line)));
  }
}

void text_seeds(const std::string& target, std::initializer_list<const char*> texts) {
  int i = 0;
  for (const char* t : texts) save(target, "text" + std::to_string(i++), Bytes(t, t + std::strlen(t)));
}

// The simulator's text inputs: path files, obstacle files, config files.
void simulator_input_seeds() {
  text_seeds("fuzz_path_csv",
             {"x_m,y_m,speed_mps\n0.48,0,0.3\n3.48,0,0\n",
              "# L path\r\n x_m , y_m , speed_mps \r\n0,0,0.5 # go\r\n\r\n2,0,0.1\r\n2,1.5e0,0",
              "\xEF\xBB\xBFx_m,y_m,speed_mps\n-1.25,+.5,2\n1e-3,5.,0\n",
              "x_m,y_m,speed_mps\n0,0,1\n0.0005,0,1\n"});
  text_seeds("fuzz_obstacles",
             {"cx_m,cy_m,half_x_m,half_y_m\n2.0,-0.55,0.3,0.2\n0.9,0.75,0.4,0.25\n",
              "# none\ncx_m,cy_m,half_x_m,half_y_m\n",
              "cx_m,cy_m,half_x_m,half_y_m\r\n1,1,0,1\r\n"});
  text_seeds("fuzz_config",
             {"scenario = obstacles\ncontroller = heuristic\nbox-mass = 7.5\nbox_size = 0.5x0.3\nmu = 0.2\n",
              "# run\npath = p.csv\nobstacles = o.csv\nduration = 12\nmocap-latency-ms = 20\n"
              "mocap_noise_m = 0.002\nseed = 42\nplot = true\nout = results\n",
              "imu-gyro-noise=0.01\nimu-accel-noise = 0.1\nbox-gap=0.2\ncorner-blend = 0.3\n"
              "success-tol = 0.05\noverrun-hold = false\nquiet = yes\n"});
  // The robot program's config file (firmware/robot/a1.conf is the full example).
  text_seeds("fuzz_robot_config",
             {"can_fr = can0\ncan_fl = can1\ncan_rr = can2\ncan_rl = can3\ncan_imu = can4\n"
              "mocap_device = /dev/ttyUSB0\nmocap_baud = 921600\nmocap_robot_id = 1\nmocap_box_id = 2\n"
              "path_file = a1_path.csv\nbox_mass_kg = 5.0\nbox_depth_m = 0.4\nbox_width_m = 0.4\n"
              "box_mu = 0.2\ncontroller = hmpc\n",
              "# how it runs\r\npath_file = p.csv # the path\r\ncpu = 3\r\npriority = 80\r\n"
              "realtime = best_effort\r\nduration_s = 10\r\nlate_threshold_us = 200\r\n"
              "prefault_stack_kib = 256\r\nstop_hold_ms = 500\r\nalloc_guard = abort\r\n",
              "path_file=x\ncontroller=fixed\n",
              "path_file = p.csv\npriority = 80\nlog_csv = run.csv\ncan_log = /tmp/a1_can.log\n"
              "log_period_ms = 10\nlog_priority = 10\nlog_cpu = 0\n"});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  root = argv[1];
  ::mkdir(root.c_str(), 0755);
  mavlink_seeds();
  codec_seeds();
  candump_seeds();
  simulator_input_seeds();
  std::printf("fuzz_seeds: %d seed files in %s\n", written, root.c_str());
  return 0;
}
