// locopush_dryrun [--config FILE] [--duration S] [--log-csv FILE] [--quiet]
//
// The robot program's real-time path on a desk: the same runner (run_cyclic on absolute
// CLOCK_MONOTONIC deadlines), the same stop sequence (FirmwareTarget) and the same allocation
// guard as locopush_robot, but each tick is one tick of the closed loop: the plant, the
// simulated HAL and the firmware. Real-time setup is best effort here. Prints the loop's
// late wake-ups and jitter, the firmware's task times and where the box ended up.
//
// With --config, the robot config gives the path, the box (to the plant and the firmware
// alike), the controller, cpu, priority and duration; the device keys are ignored. Without
// it: a 0.3 m/s straight push of the default 5 kg box. Ctrl-C stops it as on the robot.
//
// The log: with --log-csv FILE (or the config's log_csv) the robot program's drain thread
// writes the firmware's rows to FILE while the loop runs, in the simulator's log.csv columns
// (the ground-truth ones empty, as on the robot). The simulated buses carry no CAN frames,
// so can_log is ignored.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include <fcntl.h>
#include <unistd.h>

#include "firmware/control/path_csv.hpp"
#include "firmware/robot/alloc_guard.hpp"
#include "firmware/robot/cyclic_runner.hpp"
#include "firmware/robot/firmware_target.hpp"
#include "firmware/robot/log_drain.hpp"
#include "firmware/robot/realtime.hpp"
#include "firmware/robot/report.hpp"
#include "firmware/robot/robot_config.hpp"
#include "firmware/robot/text_file.hpp"
#include "hal/linux/posix_clock.hpp"
#include "test/sim/closed_loop.hpp"

using namespace locopush;

namespace {

constexpr const char* kProgram = "locopush_dryrun";

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: %s [--config FILE] [--duration S] [--log-csv FILE] [--quiet]\n"
               "  --config FILE   a robot config (path, box, controller, cpu, priority, duration, log)\n"
               "  --duration S    seconds of real time to run (default: the config's, else 10)\n"
               "  --log-csv FILE  write the firmware's per-tick log here (default: the config's log_csv)\n"
               "  --quiet         only the loop's timing and log lines\n",
               kProgram);
}

bool read_config(const char* file, robot::RobotConfig& config, control::Path& path) {
  static char text[16 * 1024];
  robot::ReadResult rr = robot::read_text_file(file, text, sizeof(text));
  if (rr.status != robot::ReadStatus::Ok) {
    std::fprintf(stderr, "%s: %s: cannot read: %s\n", kProgram, file, robot::to_string(rr.status));
    return false;
  }
  const robot::RobotConfigResult r = robot::parse_robot_config(text, rr.size, config);
  if (!r.ok()) {
    std::fprintf(stderr, "%s: %s:%d: %s (key '%s')\n", kProgram, file, r.line, r.message, r.key);
    return false;
  }
  char name[512];
  static char csv[64 * 1024];
  if (!robot::resolve_relative(file, config.path_file, name, sizeof(name))) return false;
  rr = robot::read_text_file(name, csv, sizeof(csv));
  if (rr.status != robot::ReadStatus::Ok) {
    std::fprintf(stderr, "%s: %s: cannot read: %s\n", kProgram, name, robot::to_string(rr.status));
    return false;
  }
  static control::Waypoint w[control::Path::kMaxWaypoints];
  const control::PathCsvResult pr = control::parse_path_csv(csv, rr.size, w, control::Path::kMaxWaypoints);
  if (pr.status != control::PathCsvStatus::Ok) {
    std::fprintf(stderr, "%s: %s:%d: %s\n", kProgram, name, pr.line, pr.message);
    return false;
  }
  if (path.set(w, pr.count) != control::PathStatus::Ok) {
    std::fprintf(stderr, "%s: %s: path refused\n", kProgram, name);
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const char* config_file = nullptr;
  double duration_s = -1.0;
  bool quiet = false;
  const char* log_csv = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) {
      config_file = argv[++i];
    } else if (std::strcmp(argv[i], "--duration") == 0 && i + 1 < argc) {
      char* end = nullptr;
      duration_s = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0' || !(duration_s > 0.0 && duration_s <= 1.0e5)) {
        std::fprintf(stderr, "%s: --duration wants seconds > 0\n", kProgram);
        return 1;
      }
    } else if (std::strcmp(argv[i], "--log-csv") == 0 && i + 1 < argc) {
      log_csv = argv[++i];
    } else if (std::strcmp(argv[i], "--quiet") == 0) {
      quiet = true;
    } else {
      usage(std::strcmp(argv[i], "--help") == 0 ? stdout : stderr);
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 1;
    }
  }

  robot::RobotConfig rc;
  sim::ClosedLoopConfig cfg;
  if (config_file != nullptr) {
    if (!read_config(config_file, rc, cfg.path)) return 2;
  } else {
    // The closed-loop tests' start: head on the rear face of the box, path from its centre.
    const control::Waypoint w[2] = {{0.48, 0.0, 0.3}, {6.48, 0.0, 0.0}};
    cfg.path.set(w, 2);
    rc.cpu = -1;
  }
  if (duration_s < 0.0) duration_s = rc.duration_s > 0.0 ? rc.duration_s : 10.0;
  cfg.firmware = robot::firmware_config(rc);
  // The robot's configuration is for the A1; this plant's legs are massless and frictionless.
  cfg.firmware.box_learning.balance = loop::BalanceModel::massless_legs();
  cfg.plant.box.mass_kg = rc.box_mass_kg;
  cfg.plant.box.depth_a_m = rc.box_depth_m;
  cfg.plant.box.width_b_m = rc.box_width_m;
  cfg.plant.box.mu = rc.box_mu;

  // All allocation happens here, before the loop.
  auto closed_loop = std::make_unique<sim::ClosedLoop>(cfg);
  if (closed_loop->config_error() != nullptr) {
    std::fprintf(stderr, "%s: %s\n", kProgram, closed_loop->config_error());
    return 2;
  }
  hal::PosixClock clock;

  // The log's drain thread, as in the robot program: before the real-time setup.
  static char log_name[2 * robot::RobotConfig::kPathLen];
  if (log_csv == nullptr && rc.log_csv[0] != '\0') {
    // From the config: relative to its folder, as on the robot.
    if (!robot::resolve_relative(config_file, rc.log_csv, log_name, sizeof(log_name))) {
      std::fprintf(stderr, "%s: log_csv name too long\n", kProgram);
      return 2;
    }
    log_csv = log_name;
  }
  static robot::LogDrain drain;
  int csv_fd = -1;
  if (log_csv != nullptr) {
    csv_fd = ::open(log_csv, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (csv_fd < 0) {
      std::fprintf(stderr, "%s: log '%s': cannot create: %s\n", kProgram, log_csv, std::strerror(errno));
      return 2;
    }
    robot::LogDrainConfig dc;
    dc.csv_fd = csv_fd;
    dc.period_ms = rc.log_period_ms;
    dc.priority = rc.log_priority;
    dc.cpu = rc.log_cpu;
    dc.avoid_cpu = rc.cpu;
    drain.attach(closed_loop->firmware().log());
    const robot::DrainStatus ds = drain.start(dc);
    if (ds != robot::DrainStatus::Ok) {
      std::fprintf(stderr, "%s: the log's drain thread: %s\n", kProgram, robot::to_string(ds));
      return 4;
    }
  }

  robot::RealtimeConfig rt;
  rt.mode = robot::RealtimeMode::BestEffort;
  rt.cpu = rc.cpu;
  rt.priority = rc.priority;
  rt.prefault_stack_kib = rc.prefault_stack_kib;
  const robot::PrepareReport prep = robot::prepare_realtime(rt);
  robot::print_prepare_report(stdout, prep);
  if (!prep.all_ok()) std::printf("%s: warning: not every real-time step worked (best effort)\n", kProgram);
  if (!robot::install_stop_handlers()) {
    std::fprintf(stderr, "%s: cannot install the signal handlers\n", kProgram);
    return 4;
  }

  robot::LoopConfig lc;
  lc.period_us = loop::kTickUs;
  lc.late_threshold_us = rc.late_threshold_us;
  lc.max_periods = static_cast<std::uint64_t>(duration_s * 1e6 / loop::kTickUs + 0.5);
  lc.stop_timeout_ticks = rc.stop_hold_ms * 1000u / loop::kTickUs + 1000u;
  robot::FirmwareTarget<sim::ClosedLoop, loop::DefaultFirmware> target(
      *closed_loop, closed_loop->firmware(), rc.stop_hold_ms * 1000u / loop::kTickUs);
  robot::LoopStats stats;
  std::printf("%s: %.1f s in real time, late threshold %u us\n", kProgram, duration_s, rc.late_threshold_us);
  std::fflush(stdout);

  robot::alloc_guard_arm(robot::AllocGuardMode::Count);
  const robot::RunStatus rs = robot::run_cyclic(target, clock, lc, stats);
  robot::alloc_guard_disarm();
  drain.stop();
  if (csv_fd >= 0) ::close(csv_fd);

  robot::print_loop_stats(stdout, stats, rs, lc.period_us);
  if (csv_fd >= 0) {
    robot::print_log_drain(stdout, drain.stats(), log_csv, closed_loop->firmware().log().dropped(), nullptr, 0);
  }
  if (!quiet) {
    robot::print_firmware_report(stdout, closed_loop->firmware());
    robot::print_alloc_counts(stdout, robot::alloc_guard_counts());
    const auto& truth = closed_loop->plant().truth();
    std::printf("sim: t %.3f s, box at (%.3f, %.3f) m, yaw %.3f rad, commands %s\n",
                static_cast<double>(closed_loop->now_us()) * 1e-6, truth.box.x_m, truth.box.y_m,
                truth.box.yaw_rad, closed_loop->all_commands_valid() ? "all valid" : "SOME INVALID");
  }
  return rs == robot::RunStatus::Stopped ? 0 : 5;
}
