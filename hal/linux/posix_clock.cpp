#include "hal/linux/posix_clock.hpp"

#include <cerrno>
#include <ctime>

namespace locopush::hal {

namespace {

constexpr TimeUs kNsPerUs = 1000;
constexpr TimeUs kNsPerS = 1000000000;
constexpr int kMaxInterruptions = 16;

TimeUs read_ns(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return static_cast<TimeUs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

}  // namespace

PosixClock::PosixClock() : epoch_ns_(read_ns(CLOCK_MONOTONIC)) {}

TimeUs PosixClock::now_us() const { return (read_ns(CLOCK_MONOTONIC) - epoch_ns_) / kNsPerUs; }

TimeUs PosixClock::sleep_until(TimeUs deadline_us) {
  const TimeUs deadline_ns = epoch_ns_ + deadline_us * kNsPerUs;
  struct timespec ts;
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  for (int i = 0; i < kMaxInterruptions; ++i) {
    if (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != EINTR) break;
  }
  const TimeUs late = now_us() - deadline_us;
  return late > 0 ? late : 0;
}

TimeUs PosixClock::wall_offset_us() const { return read_ns(CLOCK_REALTIME) / kNsPerUs - now_us(); }

}  // namespace locopush::hal
