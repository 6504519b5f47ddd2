#include "firmware/robot/cyclic_runner.hpp"

#include <cmath>

#include "firmware/robot/realtime.hpp"

namespace locopush::robot {

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::Stopped: return "stopped";
    case RunStatus::StopTimeout: return "stop-timeout";
  }
  return "unknown";
}

const char* to_string(StopCause c) {
  switch (c) {
    case StopCause::None: return "none";
    case StopCause::Signal: return "signal";
    case StopCause::Duration: return "duration";
  }
  return "unknown";
}

double LoopStats::jitter_us() const {
  if (ticks < 2) return 0.0;
  const double n = static_cast<double>(ticks);
  const double mean = sum_late_us / n;
  const double var = sum_late_sq_us2 / n - mean * mean;
  return var > 0.0 ? std::sqrt(var) : 0.0;
}

hal::TimeUs LoopStats::late_quantile_us(double p) const {
  if (ticks == 0) return 0;
  const double want = p * static_cast<double>(ticks);
  std::uint64_t seen = 0;
  for (int b = 0; b < kLateBins; ++b) {
    seen += late_histogram[b];
    if (static_cast<double>(seen) >= want) {
      return b < kLateBins - 1 ? static_cast<hal::TimeUs>(b + 1) * kLateBinUs : max_late_us;
    }
  }
  return max_late_us;
}

bool signal_stop_requested() { return stop_requested(); }

}  // namespace locopush::robot
