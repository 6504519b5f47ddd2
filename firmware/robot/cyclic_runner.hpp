// The cyclic executive's outer loop: one tick of a target per period, on absolute deadlines.
//
// The deadline runs on a fixed grid: deadline += period after every tick, never re-based on
// the time of the wake-up, so the loop does not drift however late single wake-ups are. A
// wake-up more than late_threshold_us after its deadline counts as late. When the loop comes
// back a whole period or more behind (a tick that overran, a machine that stalled), the grid
// points it slept through are not made up with a burst of ticks: they count as missed and the
// tick runs for the newest grid point that has passed.
//
// Stopping: once stop_requested() says so (a signal) or the duration is reached, the runner
// calls target.request_stop() once and keeps ticking until target.stopped() (for the firmware:
// it is in Damping), at most stop_timeout_ticks more ticks.
//
// Target: anything with  void tick();  void request_stop();  bool stopped() const;
// The firmware adapter (firmware_target.hpp) is one; the dry run's closed loop is another.
#pragma once

#include <cstdint>

#include "hal/interfaces.hpp"

namespace locopush::robot {

struct LoopConfig {
  hal::TimeUs period_us = 1000;
  hal::TimeUs late_threshold_us = 200;
  /// Stop once this many periods have passed since the start (ticks run plus ticks missed, so
  /// it is a duration even on a machine that misses ticks); 0: no limit.
  std::uint64_t max_periods = 0;
  std::uint64_t stop_timeout_ticks = 5000;  ///< ticks allowed from the stop request to stopped()
};

enum class RunStatus : std::uint8_t {
  Stopped,      ///< stopped on request and the target reached its stopped state
  StopTimeout,  ///< the target did not reach its stopped state in stop_timeout_ticks
};
const char* to_string(RunStatus s);

enum class StopCause : std::uint8_t { None, Signal, Duration };
const char* to_string(StopCause c);

/// What the loop saw. Wake-up lateness in bins of kLateBinUs; the last bin holds the rest.
struct LoopStats {
  static constexpr int kLateBins = 101;
  static constexpr hal::TimeUs kLateBinUs = 10;

  std::uint64_t ticks = 0;
  std::uint64_t late_wakeups = 0;   ///< woke more than late_threshold_us after the deadline
  std::uint64_t missed_ticks = 0;   ///< grid points slept through without a tick
  hal::TimeUs max_late_us = 0;
  double sum_late_us = 0.0, sum_late_sq_us2 = 0.0;
  hal::TimeUs max_tick_us = 0;      ///< longest target.tick()
  double sum_tick_us = 0.0;
  std::uint32_t late_histogram[kLateBins] = {};
  hal::TimeUs first_deadline_us = 0;
  hal::TimeUs last_deadline_us = 0;   ///< the grid point of the last tick
  StopCause stop_cause = StopCause::None;
  std::uint64_t stop_tick = 0;        ///< tick count when the stop was requested
  std::uint64_t ticks_to_stop = 0;    ///< ticks from the request to stopped()

  double mean_late_us() const { return ticks > 0 ? sum_late_us / static_cast<double>(ticks) : 0.0; }
  double mean_tick_us() const { return ticks > 0 ? sum_tick_us / static_cast<double>(ticks) : 0.0; }
  /// Standard deviation of the wake-up lateness (the jitter).
  double jitter_us() const;
  /// Upper edge of the bin holding the p-quantile of the lateness (p in [0, 1]).
  hal::TimeUs late_quantile_us(double p) const;
};

/// The default stop source: a SIGINT/SIGTERM seen (realtime.hpp).
bool signal_stop_requested();

template <class Target>
RunStatus run_cyclic(Target& target, hal::Clock& clock, const LoopConfig& config, LoopStats& stats,
                     bool (*stop_requested)() = signal_stop_requested) {
  const hal::TimeUs period = config.period_us > 0 ? config.period_us : 1;
  hal::TimeUs deadline = clock.now_us() + period;
  stats.first_deadline_us = deadline;
  bool stopping = false;
  // One iteration per tick; it ends through a stop (a signal, the tick limit, or the timeout).
  for (;;) {
    const hal::TimeUs late = clock.sleep_until(deadline);
    ++stats.ticks;
    if (late > config.late_threshold_us) ++stats.late_wakeups;
    if (late > stats.max_late_us) stats.max_late_us = late;
    const double late_d = static_cast<double>(late);
    stats.sum_late_us += late_d;
    stats.sum_late_sq_us2 += late_d * late_d;
    const hal::TimeUs bin = late / LoopStats::kLateBinUs;
    ++stats.late_histogram[bin < LoopStats::kLateBins ? bin : LoopStats::kLateBins - 1];
    if (late >= period) {
      const hal::TimeUs skipped = late / period;
      stats.missed_ticks += static_cast<std::uint64_t>(skipped);
      deadline += skipped * period;  // still on the grid
    }
    stats.last_deadline_us = deadline;

    const hal::TimeUs start = clock.now_us();
    target.tick();
    const hal::TimeUs took = clock.now_us() - start;
    if (took > stats.max_tick_us) stats.max_tick_us = took;
    stats.sum_tick_us += static_cast<double>(took);

    if (!stopping) {
      StopCause cause = StopCause::None;
      if (stop_requested != nullptr && stop_requested()) {
        cause = StopCause::Signal;
      } else if (config.max_periods > 0 && stats.ticks + stats.missed_ticks >= config.max_periods) {
        cause = StopCause::Duration;
      }
      if (cause != StopCause::None) {
        stopping = true;
        stats.stop_cause = cause;
        stats.stop_tick = stats.ticks;
        target.request_stop();
      }
    }
    if (stopping) {
      stats.ticks_to_stop = stats.ticks - stats.stop_tick;
      if (target.stopped()) return RunStatus::Stopped;
      if (stats.ticks_to_stop >= config.stop_timeout_ticks) return RunStatus::StopTimeout;
    }
    deadline += period;
  }
}

}  // namespace locopush::robot
