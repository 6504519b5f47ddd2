// The robot's clock: CLOCK_MONOTONIC, counted from the clock's construction so that stamps
// start near zero, and absolute-deadline sleeps with clock_nanosleep(TIMER_ABSTIME).
#pragma once

#include "hal/interfaces.hpp"

namespace locopush::hal {

class PosixClock : public Clock {
 public:
  PosixClock();
  TimeUs now_us() const override;
  /// Sleeps until `deadline_us`; an interrupted sleep resumes towards the same deadline (a
  /// bounded number of times). Returns the lateness [us], >= 0.
  TimeUs sleep_until(TimeUs deadline_us) override;
  /// Unix time minus now_us(): turns HAL stamps into wall-clock time (candump logs).
  TimeUs wall_offset_us() const;

 private:
  TimeUs epoch_ns_;  ///< CLOCK_MONOTONIC at construction [ns]
};

}  // namespace locopush::hal
