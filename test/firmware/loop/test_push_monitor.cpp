// The push monitor on recorded-like situations: a box yanked away, a box turning away, a push
// that moves nothing, a push that gets nowhere, a trunk that tilts, a plan beyond the feet.
#include "firmware/loop/push_monitor.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>

using namespace locopush::loop;

TEST_GROUP(PushMonitor) {
  PushMonitor monitor;
  PushMonitorInput in;
  void setup() override {
    PushMonitorParams p;
    p.max_push_N = 70.0;
    monitor.configure(p);
    in.pushing = true;
    in.planned_push_N = 25.0;
    in.box_speed_mps = 0.3;
    in.reference_speed_mps = 0.3;
  }
  // A healthy push at 0.3 m/s for `seconds`, from path position s0; returns the last verdict.
  PushVerdict push_for(double seconds, double s0 = 0.0, double speed = 0.3) {
    PushVerdict v;
    const long start = in.now_us;
    for (long t = 0; t <= static_cast<long>(seconds * 1000); ++t) {
      in.now_us = start + t * 1000;
      in.s_box_m = s0 + speed * t * 1e-3;
      v = monitor.update(in);
    }
    return v;
  }
};

TEST(PushMonitor, AHealthyPushRaisesNothing) {
  const PushVerdict v = push_for(10.0);
  CHECK(v.contact == ContactLoss::None);
  CHECK_FALSE(v.stalled);
  CHECK_FALSE(v.unsafe);
}

TEST(PushMonitor, ABoxThatJumpedDuringThePushIsLostAtOnce) {
  push_for(2.0);
  in.box_jumped_at_us = in.now_us;
  CHECK(push_for(0.001, 0.6).contact == ContactLoss::Jumped);
  // A jump before this push began (the recovery's own start) does not count again.
  monitor.reset();
  in.pushing = false;
  monitor.update(in);
  in.pushing = true;
  in.now_us += 200000;
  CHECK(push_for(1.0, 0.6).contact == ContactLoss::None);
}

TEST(PushMonitor, ABoxTurningAwayFromThePathIsLostOnceThePushHasSettled) {
  in.heading_error_rad = 1.2;
  CHECK(push_for(0.3).contact == ContactLoss::None);  // a fresh push may start skewed
  CHECK(push_for(0.3).contact == ContactLoss::TurnedAway);
  monitor.reset();
  in.heading_error_rad = -1.0;  // within 1.1 rad
  CHECK(push_for(2.0).contact == ContactLoss::None);
  in.heading_error_rad = std::numeric_limits<double>::quiet_NaN();
  CHECK(push_for(0.6).contact == ContactLoss::TurnedAway);
}

TEST(PushMonitor, APushThatMovesNothingIsLostAfterItsTime) {
  push_for(1.0);
  in.box_speed_mps = 0.0;
  CHECK(push_for(0.5, 0.3, 0.0).contact == ContactLoss::None);
  CHECK(push_for(0.2, 0.3, 0.0).contact == ContactLoss::NotFollowing);
  // Standing still without a planned push is not a lost contact.
  monitor.reset();
  in.planned_push_N = 2.0;
  CHECK(push_for(2.0, 0.3, 0.0).contact == ContactLoss::None);
}

TEST(PushMonitor, NoProgressAlongThePathForItsTimeIsAStallButNotAtTheEnd) {
  push_for(1.0);
  CHECK_FALSE(push_for(3.9, 0.3, 0.005).stalled);  // 2 cm in 3.9 s
  CHECK_TRUE(push_for(0.2, 0.32, 0.005).stalled);
  monitor.reset();
  in.done = true;
  CHECK_FALSE(push_for(6.0, 1.0, 0.0).stalled);
}

TEST(PushMonitor, ATiltOrAPushBeyondTheFeetIsUnsafe) {
  in.tilt_rad = 0.16;
  CHECK_FALSE(push_for(1.0).unsafe);
  in.tilt_rad = 0.18;
  CHECK_TRUE(push_for(0.001).unsafe);
  in.tilt_rad = 0.0;
  in.planned_push_N = 80.0;
  CHECK_FALSE(push_for(0.1).unsafe);
  CHECK_TRUE(push_for(0.15).unsafe);
}

TEST(PushMonitor, ABoxThatKeepsLeaningIsTippingASingleLeaningSampleIsNot) {
  push_for(1.0);
  in.box_tilt_rad = 0.065;  // under the limit (0.07 rad): the box rocks
  CHECK_FALSE(push_for(1.0).box_tipping);
  in.box_tilt_rad = 0.08;
  CHECK_FALSE(push_for(0.02).box_tipping);  // one or two mocap samples
  in.box_tilt_rad = 0.0;
  CHECK_FALSE(push_for(0.1).box_tipping);   // and back: the lean starts again from zero
  in.box_tilt_rad = 0.08;
  CHECK_FALSE(push_for(0.02).box_tipping);
  CHECK_TRUE(push_for(0.011).box_tipping);  // 31 ms in all
  in.box_tilt_rad = std::numeric_limits<double>::quiet_NaN();  // cannot come from the estimator
  monitor.reset();
  CHECK_FALSE(push_for(0.02).box_tipping);
  CHECK_TRUE(push_for(0.011).box_tipping);
}

TEST(PushMonitor, OutsideAPushItSaysNothing) {
  in.pushing = false;
  in.box_jumped_at_us = 0;
  in.tilt_rad = 1.0;
  in.box_tilt_rad = 1.0;
  const PushVerdict v = push_for(5.0);
  CHECK(v.contact == ContactLoss::None);
  CHECK_FALSE(v.stalled || v.unsafe || v.box_tipping);
}
