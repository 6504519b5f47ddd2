// A clock the test moves by hand.
#pragma once

#include "hal/interfaces.hpp"

namespace locopush::testing {

class TestClock final : public hal::Clock {
 public:
  hal::TimeUs now_us() const override { return now_; }
  hal::TimeUs sleep_until(hal::TimeUs deadline_us) override {
    if (deadline_us > now_) now_ = deadline_us;
    return 0;
  }
  void advance(hal::TimeUs dt_us) { now_ += dt_us; }

 private:
  hal::TimeUs now_ = 1000;
};

}  // namespace locopush::testing
