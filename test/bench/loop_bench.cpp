// loop_bench: wall time of the whole closed loop (firmware + simulated HAL + plant) per 1 ms
// tick, on a stand-up followed by a straight push (host program, not a test).
//
//   loop_bench [--seconds S] [--speed MPS] [--controller fixed|heuristic|hmpc] [--repeat R]
//
// The setup is sim_probe's: a straight path from x = 0.48 m at 0.3 m/s, controller (c). The
// loop is built once per pass (outside the timed region) and ticked for S simulated seconds.
// Printed per pass, and the fastest pass again at the end:
//   - wall time per tick [us] and the real-time factor (simulated / wall time);
//   - per firmware task: runs, total, mean and max [us], from Firmware::stats(TaskId) (the
//     firmware measures each run with the real clock, rounded to whole microseconds, so tasks
//     shorter than 0.5 us read as 0);
//   - the rest of the tick: the plant, the simulated HAL and the harness, taken as the
//     difference between the wall time and the firmware tasks' total.
// It asserts nothing; timing is never a test.
#include "test/sim/closed_loop.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using namespace locopush;

struct Options {
  double seconds = 10.0;
  double speed_mps = 0.3;
  loop::ControllerKind controller = loop::ControllerKind::Hmpc;
  int repeat = 1;
};

void usage() {
  std::fprintf(stderr,
               "usage: loop_bench [--seconds S] [--speed MPS] [--controller fixed|heuristic|hmpc]"
               " [--repeat R]\n");
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--seconds" && has_value) {
      o.seconds = std::atof(argv[++i]);
    } else if (a == "--speed" && has_value) {
      o.speed_mps = std::atof(argv[++i]);
    } else if (a == "--repeat" && has_value) {
      o.repeat = std::atoi(argv[++i]);
    } else if (a == "--controller" && has_value) {
      const std::string c = argv[++i];
      if (c == "fixed") {
        o.controller = loop::ControllerKind::FixedContact;
      } else if (c == "heuristic") {
        o.controller = loop::ControllerKind::Heuristic;
      } else if (c == "hmpc") {
        o.controller = loop::ControllerKind::Hmpc;
      } else {
        return false;
      }
    } else {
      return false;
    }
  }
  return o.seconds > 0.0 && o.repeat > 0;
}

struct PassResult {
  double wall_s = 0.0;
  long ticks = 0;
  std::uint64_t task_total_us[loop::kTaskCount] = {};
  std::uint64_t task_runs[loop::kTaskCount] = {};
  std::uint32_t task_max_us[loop::kTaskCount] = {};
  std::uint32_t stage1_solves = 0, stage2_solves = 0;
  std::uint32_t stage1_failures = 0, stage2_failures = 0;
  // Iterations and statuses of the QP solves, per stage (index 0: stage 1, 1: stage 2).
  static constexpr int kIterBins = 32;
  long iterations[2][kIterBins] = {};
  long status_count[2][mpc::kQpStatusCount] = {};
  const char* final_mode = "";
  double box_x_m = 0.0;
};

bool run_pass(const Options& o, PassResult& r) {
  sim::ClosedLoopConfig cfg;
  cfg.firmware.controller = o.controller;
  // As in sim_probe: the overrun fault must not trip because the host shares its CPU.
  cfg.firmware.supervisor.overrun_limit = 64;
  cfg.firmware.supervisor.overrun_window_ticks = 2;
  const control::Waypoint w[2] = {{0.48, 0.0, o.speed_mps}, {6.48, 0.0, 0.0}};
  cfg.path.set(w, 2);
  sim::ClosedLoop loop(cfg);
  if (loop.config_error() != nullptr) {
    std::fprintf(stderr, "loop_bench: configuration: %s\n", loop.config_error());
    return false;
  }
  const hal::TimeUs start_us = loop.now_us();
  const auto end_us = start_us + static_cast<hal::TimeUs>(o.seconds * 1e6 + 0.5);
  const auto t0 = std::chrono::steady_clock::now();
  long ticks = 0;
  const auto& fc = loop.firmware().counters();
  std::uint32_t seen[2] = {0, 0};
  while (loop.now_us() < end_us) {
    loop.tick();
    ++ticks;
    // A stage that ran this tick changed its solve or failure count; its result is then the
    // latest one (reading it costs nothing measurable next to a tick).
    const std::uint32_t now[2] = {fc.stage1_solves + fc.stage1_failures,
                                  fc.stage2_solves + fc.stage2_failures};
    for (int s = 0; s < 2; ++s) {
      if (now[s] == seen[s]) continue;
      seen[s] = now[s];
      const mpc::QpResult& q = s == 0 ? loop.firmware().contact_plan().qp : loop.firmware().stage2_output().qp;
      const int it = q.iterations < PassResult::kIterBins ? q.iterations : PassResult::kIterBins - 1;
      ++r.iterations[s][it];
      ++r.status_count[s][static_cast<int>(q.status)];
    }
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.ticks = ticks;
  const auto& fw = loop.firmware();
  for (int i = 0; i < loop::kTaskCount; ++i) {
    const loop::TaskStats& s = fw.stats(static_cast<loop::TaskId>(i));
    r.task_total_us[i] = s.total_us;
    r.task_runs[i] = s.runs;
    r.task_max_us[i] = s.max_us;
  }
  r.stage1_solves = fw.counters().stage1_solves;
  r.stage2_solves = fw.counters().stage2_solves;
  r.stage1_failures = fw.counters().stage1_failures;
  r.stage2_failures = fw.counters().stage2_failures;
  r.final_mode = loop::to_string(fw.mode());
  r.box_x_m = loop.plant().truth().box.x_m;
  return true;
}

void print_pass(const char* label, const PassResult& r) {
  const double wall_us = r.wall_s * 1e6;
  const double per_tick = wall_us / static_cast<double>(r.ticks);
  const double sim_s = static_cast<double>(r.ticks) * loop::kTickUs * 1e-6;
  std::printf("%s: %ld ticks (%.1f s simulated) in %.3f s wall: %.2f us/tick, real-time factor %.1fx\n",
              label, r.ticks, sim_s, r.wall_s, per_tick, sim_s / r.wall_s);
  std::uint64_t fw_total = 0;
  std::printf("  %-14s %8s %12s %10s %8s %10s %7s\n", "task", "runs", "total_us", "mean_us", "max_us",
              "us/tick", "share");
  for (int i = 0; i < loop::kTaskCount; ++i) {
    fw_total += r.task_total_us[i];
    const double mean = r.task_runs[i] > 0
                            ? static_cast<double>(r.task_total_us[i]) / static_cast<double>(r.task_runs[i])
                            : 0.0;
    std::printf("  %-14s %8llu %12llu %10.2f %8u %10.2f %6.1f%%\n", loop::kSchedule[i].name,
                static_cast<unsigned long long>(r.task_runs[i]),
                static_cast<unsigned long long>(r.task_total_us[i]), mean, r.task_max_us[i],
                static_cast<double>(r.task_total_us[i]) / static_cast<double>(r.ticks),
                100.0 * static_cast<double>(r.task_total_us[i]) / wall_us);
  }
  const double rest = wall_us - static_cast<double>(fw_total);
  std::printf("  %-14s %8s %12.0f %10s %8s %10.2f %6.1f%%\n", "firmware", "", static_cast<double>(fw_total),
              "", "", static_cast<double>(fw_total) / static_cast<double>(r.ticks),
              100.0 * static_cast<double>(fw_total) / wall_us);
  std::printf("  %-14s %8s %12.0f %10s %8s %10.2f %6.1f%%\n", "plant+hal+rest", "", rest, "", "",
              rest / static_cast<double>(r.ticks), 100.0 * rest / wall_us);
  for (int s = 0; s < 2; ++s) {
    long n = 0, sum = 0, max_it = 0;
    for (int i = 0; i < PassResult::kIterBins; ++i) {
      n += r.iterations[s][i];
      sum += i * r.iterations[s][i];
      if (r.iterations[s][i] > 0) max_it = i;
    }
    std::printf("  stage %d QP: %ld results, iterations mean %.2f max %ld; histogram", s + 1, n,
                n > 0 ? static_cast<double>(sum) / static_cast<double>(n) : 0.0, max_it);
    for (int i = 0; i <= max_it; ++i) std::printf(" %ld", r.iterations[s][i]);
    std::printf("; status");
    for (int i = 0; i < mpc::kQpStatusCount; ++i) {
      if (r.status_count[s][i] > 0) std::printf(" %s %ld", mpc::to_string(static_cast<mpc::QpStatus>(i)), r.status_count[s][i]);
    }
    std::printf("\n");
  }
  std::printf("  solves: stage 1 %u (%u failed), stage 2 %u (%u failed); mode at the end %s, box x %.3f m\n",
              r.stage1_solves, r.stage1_failures, r.stage2_solves, r.stage2_failures, r.final_mode,
              r.box_x_m);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    usage();
    return 2;
  }
  PassResult best;
  bool have_best = false;
  for (int pass = 0; pass < o.repeat; ++pass) {
    PassResult r;
    if (!run_pass(o, r)) return 1;
    char label[32];
    std::snprintf(label, sizeof label, "loop_bench pass %d", pass + 1);
    print_pass(label, r);
    if (!have_best || r.wall_s < best.wall_s) best = r;
    have_best = true;
  }
  if (o.repeat > 1) print_pass("loop_bench fastest", best);
  return 0;
}
