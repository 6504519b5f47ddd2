// The Linux clock: monotonic microseconds from near zero, absolute-deadline sleeps.
#include "hal/linux/posix_clock.hpp"

#include <CppUTest/TestHarness.h>

#include <ctime>

using namespace locopush::hal;

TEST_GROUP(PosixClock) { PosixClock clock; };

TEST(PosixClock, StartsNearZeroAndNeverGoesBack) {
  TimeUs last = clock.now_us();
  CHECK(last >= 0 && last < 100000);
  for (int i = 0; i < 1000; ++i) {
    const TimeUs t = clock.now_us();
    CHECK(t >= last);
    last = t;
  }
}

TEST(PosixClock, SleepsUntilAnAbsoluteDeadline) {
  const TimeUs deadline = clock.now_us() + 2000;
  const TimeUs late = clock.sleep_until(deadline);
  CHECK(clock.now_us() >= deadline);
  CHECK(late >= 0);
  CHECK(late < 50000);  // generous: CI machines are busy
}

TEST(PosixClock, ReturnsAtOnceForAPastDeadline) {
  const TimeUs before = clock.now_us();
  const TimeUs late = clock.sleep_until(before - 1000);
  CHECK(late >= 1000);
  CHECK(clock.now_us() - before < 50000);
}

TEST(PosixClock, KnowsTheWallClockOffset) {
  const TimeUs unix_us = static_cast<TimeUs>(std::time(nullptr)) * 1000000;
  const TimeUs mapped = clock.now_us() + clock.wall_offset_us();
  CHECK(mapped - unix_us > -2000000 && mapped - unix_us < 2000000);
}
