// Runs inside the UML guest (run_uml_can.sh): the real PF_CAN motor bus against the
// can_motor_emulator process on vcan0..vcan3, then kernel filters, a stalled emulator, and
// error frames (error-passive, bus-off, restart) sent on the bus.
//   can_integration_test --emulator-pid PID --result FILE --log FILE [--period-us P]
// The loop runs every P us (default 1000) with a reply timeout of 2 P: a UML guest pays tens of
// microseconds per system call, so run_uml_can.sh runs it slower than the robot's 1 kHz (the
// 1 ms timing itself is covered by the unit tests, on a manual clock).
// Writes "check NAME ok|FAIL detail" lines and a final "result pass|fail" to the result file.
#include "hal/can/socketcan_bus.hpp"
#include "hal/linux/posix_clock.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace locopush::hal;

namespace {

std::FILE* results = nullptr;
bool all_ok = true;

void check(const char* name, bool ok, const std::string& detail = "") {
  std::fprintf(results, "check %s %s %s\n", name, ok ? "ok" : "FAIL", detail.c_str());
  std::fflush(results);
  all_ok = all_ok && ok;
}

std::string str(long v) { return std::to_string(v); }

constexpr double kStand[3] = {0.0, 0.8, -1.6};  // hip, thigh, calf [rad]

MotorCommands stand_commands(double t_s) {
  MotorCommands c;
  for (int j = 0; j < kNumJoints; ++j) {
    c.joint[j].q = kStand[j % 3] + 0.1 * std::sin(2 * M_PI * t_s + j);
    c.joint[j].kp = 30.0;
    c.joint[j].kd = 1.0;
    c.joint[j].tau_ff = 0.5 * (j % 3) - 0.5;
  }
  return c;
}

/// Sends an error frame (or any frame) on an interface from a socket of our own.
bool inject(const char* ifname, canid_t id, unsigned controller_byte = 0) {
  RawCanSocketOpener opener;
  const int fd = opener.open(0, ifname, nullptr, 0);
  if (fd < 0) return false;
  struct can_frame f;
  std::memset(&f, 0, sizeof(f));
  f.can_id = id;
  f.can_dlc = (id & CAN_ERR_FLAG) ? CAN_ERR_DLC : 4;
  f.data[1] = static_cast<__u8>(controller_byte);
  const bool ok = ::write(fd, &f, sizeof(f)) == static_cast<ssize_t>(sizeof(f));
  ::close(fd);
  return ok;
}

struct Loop {
  SocketCanMotorBus& bus;
  PosixClock& clock;
  TimeUs period_us;
  MotorStates states;
  TimeUs next_us;
  long ticks = 0, ticks_all_fresh = 0, max_age_us = 0, device_errors = 0;

  /// One 1 ms cycle the way the firmware runs it: wait, read the replies, command again.
  void tick() {
    clock.sleep_until(next_us);
    next_us += period_us;
    const Status s = bus.receive(states);
    if (s == Status::DeviceError) ++device_errors;
    const TimeUs now = clock.now_us();
    bool fresh = true;
    for (const JointState& j : states.joint) {
      const TimeUs age = j.stamp_us < 0 ? 1000000 : now - j.stamp_us;
      fresh = fresh && age <= 2 * period_us;
      if (age > max_age_us) max_age_us = age;
    }
    ticks_all_fresh += fresh ? 1 : 0;
    ++ticks;
    bus.send(stand_commands(now * 1e-6));
  }
  void reset_stats() { ticks = ticks_all_fresh = max_age_us = device_errors = 0; }
  /// Ticks until `done` holds (at most `limit` ticks); true if it did.
  template <typename Pred>
  bool tick_until(Pred done, int limit) {
    for (int i = 0; i < limit; ++i) {
      if (done()) return true;
      tick();
    }
    return done();
  }
};

}  // namespace

int main(int argc, char** argv) {
  pid_t emulator = -1;
  const char* result_path = nullptr;
  const char* log_path = nullptr;
  TimeUs period_us = 1000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--emulator-pid") emulator = static_cast<pid_t>(std::atoi(argv[i + 1]));
    if (a == "--result") result_path = argv[i + 1];
    if (a == "--log") log_path = argv[i + 1];
    if (a == "--period-us") period_us = std::atoi(argv[i + 1]);
  }
  if (result_path == nullptr || log_path == nullptr || emulator <= 0 || period_us <= 0) {
    std::fprintf(stderr,
                 "usage: can_integration_test --emulator-pid PID --result FILE --log FILE\n");
    return 2;
  }
  results = std::fopen(result_path, "w");
  if (results == nullptr) return 1;

  static CanLogRecord storage[1 << 16];
  CanLog log{storage, 1 << 16};
  PosixClock clock;
  RawCanSocketOpener opener;
  MotorBusConfig config;
  const char* names[] = {"vcan0", "vcan1", "vcan2", "vcan3"};
  for (int leg = 0; leg < kNumLegs; ++leg) config.interfaces[leg] = names[leg];
  config.reply_timeout_us = 2 * period_us;
  std::fprintf(results, "period_us %ld reply_timeout_us %ld\n", static_cast<long>(period_us),
               static_cast<long>(config.reply_timeout_us));
  SocketCanMotorBus bus(config, clock, opener, &log);
  const Status opened = bus.open();
  check("open_pf_can_sockets", opened == Status::Ok, "errno " + str(bus.last_errno()));
  if (opened != Status::Ok) {
    std::fprintf(results, "result fail\n");
    return 1;
  }

  Loop loop{bus, clock, period_us, {}, clock.now_us() + period_us};
  check("enable", bus.enable(true) == Status::Ok);
  for (int i = 0; i < 100; ++i) loop.tick();  // warm-up
  loop.reset_stats();
  const LinkStats before = bus.stats();
  const TimeUs start_us = clock.now_us();
  constexpr int kTicks = 1000;
  for (int i = 0; i < kTicks; ++i) loop.tick();
  const LinkStats after = bus.stats();
  const long sent = after.frames_sent - before.frames_sent;
  const long received = after.frames_received - before.frames_received;
  std::fprintf(results, "%d ticks took %ld ms\n", kTicks,
               static_cast<long>((clock.now_us() - start_us) / 1000));
  check("exchange", sent == 12L * kTicks && received >= 12L * (kTicks - 10),
        "sent " + str(sent) + " received " + str(received));
  // Timing in a UML guest depends on the host's load: reported, not checked.
  std::fprintf(results, "note %ld/%ld ticks with every reply <= %ld us old, max age %ld us\n",
               loop.ticks_all_fresh, loop.ticks, static_cast<long>(2 * period_us), loop.max_age_us);
  check("no_bad_frames", after.bad_frames == 0 && after.frames_dropped == 0,
        "bad " + str(after.bad_frames) + " dropped " + str(after.frames_dropped));
  // Each joint reports a position inside its own commanded band (q0 ± 0.1 rad): replies reach
  // the right joints, whatever the guest's timing.
  bool in_band = true;
  for (int j = 0; j < kNumJoints; ++j) {
    in_band = in_band && std::fabs(loop.states.joint[j].q - kStand[j % 3]) <= 0.1 + 1e-3;
  }
  check("positions_follow_commands", in_band, "q4 " + std::to_string(loop.states.joint[4].q));

  // The kernel's receive filter keeps other ids away: the backend never sees them.
  inject("vcan1", 0x555);
  inject("vcan1", 0x001);  // a command id: not a reply either
  for (int i = 0; i < 20; ++i) loop.tick();
  check("kernel_filters_foreign_ids", bus.stats().bad_frames == 0,
        "bad " + str(bus.stats().bad_frames));

  // The motors stall for 8 periods: every joint becomes overdue (counted once), then recovers.
  const auto none_overdue = [&] {
    for (int j = 0; j < kNumJoints; ++j) {
      if (bus.reply_overdue(j)) return false;
    }
    return true;
  };
  loop.tick_until(none_overdue, 100);  // a loaded host may have made some late already
  const std::uint32_t timeouts_before = bus.stats().timeouts;
  bool overdue[kNumJoints] = {};
  ::kill(emulator, SIGSTOP);
  for (int i = 0; i < 8; ++i) {
    loop.tick();
    for (int j = 0; j < kNumJoints; ++j) overdue[j] = overdue[j] || bus.reply_overdue(j);
  }
  ::kill(emulator, SIGCONT);
  const bool recovered = loop.tick_until(none_overdue, 100);
  const long timeouts = bus.stats().timeouts - timeouts_before;
  bool all_overdue = true;
  for (bool o : overdue) all_overdue = all_overdue && o;
  check("stall_counts_timeouts", all_overdue && recovered && timeouts >= 12,
        "timeouts " + str(timeouts));

  // Error frames on vcan2: error-passive, bus-off (DeviceError, faults), restart.
  const auto state_is = [&](BusState s) {
    return [&bus, s] { return bus.bus_stats(2).state == s; };
  };
  inject("vcan2", CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  const bool passive = loop.tick_until(state_is(BusState::Passive), 50);
  check("error_passive", passive, bus_state_name(bus.bus_stats(2).state));
  inject("vcan2", CAN_ERR_FLAG | CAN_ERR_BUSOFF);
  const bool off = loop.tick_until(state_is(BusState::BusOff), 50);
  loop.reset_stats();
  for (int i = 0; i < 5; ++i) loop.tick();
  check("bus_off",
        off && loop.device_errors == 5 && loop.states.joint[7].fault && !loop.states.joint[4].fault,
        "device-error ticks " + str(loop.device_errors));
  inject("vcan2", CAN_ERR_FLAG | CAN_ERR_RESTARTED);
  const bool active = loop.tick_until(state_is(BusState::Active), 50);
  loop.tick();  // the next receive() clears the faults of a bus that is back
  check("restarted", active && !loop.states.joint[7].fault);

  bus.enable(false);
  const int log_fd = ::open(log_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const char* const log_names[] = {"vcan0", "vcan1", "vcan2", "vcan3"};
  const int drained = log.drain(log_fd, log_names, 4, clock.wall_offset_us(), 1 << 16);
  ::close(log_fd);
  check("backend_log", drained > 0 && log.dropped() == 0, "records " + str(drained));

  std::fprintf(results, "stats frames_sent %u frames_received %u timeouts %u device_errors %u\n",
               bus.stats().frames_sent, bus.stats().frames_received, bus.stats().timeouts,
               bus.stats().device_errors);
  std::fprintf(results, "result %s\n", all_ok ? "pass" : "fail");
  std::fclose(results);
  return all_ok ? 0 : 1;
}
