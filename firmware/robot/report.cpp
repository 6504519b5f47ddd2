#include "firmware/robot/report.hpp"

#include <cinttypes>
#include <cstring>

namespace locopush::robot {

void print_prepare_report(std::FILE* out, const PrepareReport& r) {
  std::fprintf(out, "realtime (%s):", to_string(r.mode));
  for (int i = 0; i < kPrepareSteps; ++i) {
    std::fprintf(out, " %s=%s", to_string(static_cast<PrepareStep>(i)), to_string(r.status[i]));
    if (r.error[i] != 0) std::fprintf(out, " (%s)", std::strerror(r.error[i]));
  }
  std::fprintf(out, "\n");
}

void print_loop_stats(std::FILE* out, const LoopStats& s, RunStatus status, hal::TimeUs period_us) {
  std::fprintf(out, "loop: %s after %" PRIu64 " ticks (stop: %s at tick %" PRIu64 ", stopped %" PRIu64
               " ticks later), period %" PRId64 " us\n",
               to_string(status), s.ticks, to_string(s.stop_cause), s.stop_tick, s.ticks_to_stop,
               static_cast<std::int64_t>(period_us));
  std::fprintf(out, "loop: late wake-ups %" PRIu64 ", missed ticks %" PRIu64
               ", wake-up lateness mean %.1f us, jitter (sd) %.1f us, p99 <= %" PRId64 " us, p99.9 <= %" PRId64
               " us, max %" PRId64 " us\n",
               s.late_wakeups, s.missed_ticks, s.mean_late_us(), s.jitter_us(),
               static_cast<std::int64_t>(s.late_quantile_us(0.99)), static_cast<std::int64_t>(s.late_quantile_us(0.999)),
               static_cast<std::int64_t>(s.max_late_us));
  std::fprintf(out, "loop: tick mean %.1f us, max %" PRId64 " us\n", s.mean_tick_us(),
               static_cast<std::int64_t>(s.max_tick_us));
}

void print_link_stats(std::FILE* out, const char* name, const hal::LinkStats& s) {
  std::fprintf(out,
               "link %-6s sent %u received %u dropped %u bad %u rejected %u timeouts %u device_errors %u\n",
               name, s.frames_sent, s.frames_received, s.frames_dropped, s.bad_frames, s.rejected_values,
               s.timeouts, s.device_errors);
}

void print_alloc_counts(std::FILE* out, const AllocCounts& c) {
  std::fprintf(out, "heap after start: %" PRIu64 " allocations, %" PRIu64 " frees%s\n", c.allocations, c.frees,
               c.allocations == 0 ? "" : "  <-- the loop allocated");
}

void print_task_stats(std::FILE* out, const loop::TaskStats* stats) {
  std::fprintf(out, "%-13s %10s %8s %8s %8s %8s %9s\n", "task", "runs", "min_us", "mean_us", "max_us",
               "budget", "overruns");
  for (const loop::TaskSpec& t : loop::kSchedule) {
    const loop::TaskStats& s = stats[static_cast<int>(t.id)];
    const double mean = s.runs > 0 ? static_cast<double>(s.total_us) / static_cast<double>(s.runs) : 0.0;
    std::fprintf(out, "%-13s %10" PRIu64 " %8u %8.1f %8u %8u %9u\n", t.name, s.runs,
                 s.runs > 0 ? s.min_us : 0u, mean, s.max_us, static_cast<unsigned>(t.budget_us), s.overruns);
  }
}

void print_firmware_counters(std::FILE* out, const loop::FirmwareCounters& c) {
  std::fprintf(out,
               "firmware: imu_rejected %u mocap_rejected %u motor_states_rejected %u stage1 %u solves / %u "
               "failures, stage2 %u / %u, plan_fallbacks %u commands_refused %u nonfinite_outputs %u "
               "log_dropped %u\n",
               c.imu_rejected, c.mocap_rejected, c.motor_states_rejected, c.stage1_solves, c.stage1_failures,
               c.stage2_solves, c.stage2_failures, c.plan_fallbacks, c.commands_refused, c.nonfinite_outputs,
               c.log_dropped);
}

void print_supervisor(std::FILE* out, const loop::Supervisor& s) {
  std::fprintf(out, "mode: %s", loop::to_string(s.mode()));
  if (s.has_fault()) std::fprintf(out, " (last fault %s)", loop::to_string(s.last_fault()));
  std::fprintf(out, "; faults:");
  bool any = false;
  for (int i = 0; i < loop::kFaultCount; ++i) {
    const loop::Fault f = static_cast<loop::Fault>(i);
    if (s.fault_count(f) == 0) continue;
    std::fprintf(out, " %s=%u", loop::to_string(f), s.fault_count(f));
    any = true;
  }
  std::fprintf(out, "%s\n", any ? "" : " none");
}

void print_log_drain(std::FILE* out, const LogDrainStats& s, const char* csv, std::uint32_t ring_dropped,
                     const char* can, std::uint32_t can_dropped) {
  if (csv != nullptr && csv[0] != '\0') {
    std::fprintf(out, "log: %" PRIu64 " rows to %s, dropped by the ring %u, lost to write errors %" PRIu64 "\n", s.rows,
                 csv, ring_dropped, s.rows_lost);
  }
  if (can != nullptr && can[0] != '\0') {
    std::fprintf(out, "log: %" PRIu64 " CAN frames to %s, dropped by the ring %u\n", s.can_records, can, can_dropped);
  }
  const double wall_s = static_cast<double>(s.wall_ns) * 1e-9;
  std::fprintf(out,
               "log: drain %s on %d CPUs, %" PRIu64 " passes (at most %u rows in one), %" PRIu64
               " bytes, write errors %u, CPU %.3f s of %.3f s (%.2f %%)\n",
               s.fifo ? "SCHED_FIFO" : "SCHED_OTHER", s.pinned_cpus, s.passes, s.max_pass_rows, s.bytes,
               s.write_errors, static_cast<double>(s.thread_cpu_ns) * 1e-9, wall_s, 100.0 * s.cpu_share());
}

}  // namespace locopush::robot
