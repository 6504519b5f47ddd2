#include "firmware/control/gait.hpp"

#include <CppUTest/TestHarness.h>

#include <cstdlib>
#include <limits>

using namespace locopush::control;

namespace {
constexpr int FR = 0, FL = 1, RR = 2, RL = 3;
constexpr double kTick_s = 0.001;
}  // namespace

TEST_GROUP(Gait) {
  GaitScheduler gait;
  void run(double seconds) {
    const int ticks = static_cast<int>(seconds / kTick_s + 0.5);
    for (int i = 0; i < ticks; ++i) CHECK(gait.advance(kTick_s) == GaitStatus::Ok);
  }
};

TEST(Gait, StandsOnAllFourFeetByDefault) {
  for (int leg = 0; leg < kNumLegs; ++leg) CHECK_TRUE(gait.in_stance(leg));
  run(1.0);
  for (int leg = 0; leg < kNumLegs; ++leg) CHECK_TRUE(gait.in_stance(leg));
}

TEST(Gait, TrotMovesDiagonalPairsTogetherAndOppositePairsInAntiphase) {
  gait.request(GaitType::Trot);
  int swings_seen = 0;
  for (int i = 0; i < 900; ++i) {
    CHECK_EQUAL(gait.in_stance(FR), gait.in_stance(RL));
    CHECK_EQUAL(gait.in_stance(FL), gait.in_stance(RR));
    CHECK(gait.in_stance(FR) != gait.in_stance(FL));
    if (!gait.in_stance(FR)) ++swings_seen;
    gait.advance(kTick_s);
  }
  CHECK_TRUE(swings_seen > 0);
}

TEST(Gait, TrotStartsWithTheFrontRightPairOnTheGround) {
  gait.request(GaitType::Trot);
  CHECK_TRUE(gait.in_stance(FR));
  CHECK_FALSE(gait.in_stance(FL));
  DOUBLES_EQUAL(0.0, gait.leg(FL).progress, 1e-12);
}

TEST(Gait, EachFootIsDownForTheDutyFractionOfACycle) {
  GaitParams p;
  p.period_s = 0.4;
  p.duty = 0.6;
  CHECK(gait.configure(p) == GaitStatus::Ok);
  gait.request(GaitType::Trot);
  int stance_ticks[kNumLegs] = {0, 0, 0, 0};
  const int cycle_ticks = 400;
  for (int i = 0; i < cycle_ticks; ++i) {
    for (int leg = 0; leg < kNumLegs; ++leg) stance_ticks[leg] += gait.in_stance(leg) ? 1 : 0;
    gait.advance(kTick_s);
  }
  // 60% of 400 ticks; a tick at a phase boundary may fall either way in floating point.
  for (int leg = 0; leg < kNumLegs; ++leg) CHECK_TRUE(std::abs(stance_ticks[leg] - 240) <= 1);
}

TEST(Gait, SwingProgressRunsFromZeroToOneOverTheSwingTime) {
  gait.request(GaitType::Trot);
  // FL lifts at t = 0 and swings for 0.15 s.
  DOUBLES_EQUAL(0.15, gait.leg(FL).swing_time_s, 1e-12);
  run(0.075);
  DOUBLES_EQUAL(0.5, gait.leg(FL).progress, 1e-9);
  DOUBLES_EQUAL(0.075, gait.leg(FL).remaining_s, 1e-9);
  run(0.074);
  CHECK_FALSE(gait.in_stance(FL));
  run(0.002);
  CHECK_TRUE(gait.in_stance(FL));
}

TEST(Gait, HorizonContactsPredictWhatTheFeetWillDo) {
  gait.request(GaitType::Trot);
  run(0.047);  // an arbitrary phase
  constexpr int N = 10;
  constexpr double dt_mpc = 0.03;
  bool predicted[N][kNumLegs];
  gait.horizon_contacts(dt_mpc, predicted);
  GaitScheduler future = gait;
  for (int k = 0; k < N; ++k) {
    for (int leg = 0; leg < kNumLegs; ++leg) CHECK_EQUAL(predicted[k][leg], future.in_stance(leg));
    for (int t = 0; t < 30; ++t) future.advance(kTick_s);
  }
}

TEST(Gait, DefaultHorizonSpansOneTrotCycle) {
  gait.request(GaitType::Trot);
  bool contact[10][kNumLegs];
  gait.horizon_contacts(0.03, contact);
  int changes = 0;
  for (int k = 1; k < 10; ++k) changes += (contact[k][FR] != contact[k - 1][FR]) ? 1 : 0;
  LONGS_EQUAL(1, changes);  // half the horizon in stance, half in swing
}

TEST(Gait, ShortStepHorizonKeepsTheGaitPeriod) {
  // The literal dt = 3 ms reading: the horizon is 30 ms, the trot still 0.3 s.
  gait.request(GaitType::Trot);
  bool contact[10][kNumLegs];
  gait.horizon_contacts(0.003, contact);
  for (int k = 0; k < 10; ++k) CHECK_TRUE(contact[k][FR]);
  DOUBLES_EQUAL(0.3, gait.params().period_s, 0.0);
}

TEST(Gait, StandRequestLetsSwingingFeetLandThenKeepsAllDown) {
  gait.request(GaitType::Trot);
  run(0.05);  // FL and RR are a third into their swing
  CHECK_FALSE(gait.in_stance(FL));
  const double remaining = gait.leg(FL).remaining_s;
  gait.request(GaitType::Stand);
  CHECK_TRUE(gait.settling());
  CHECK_FALSE(gait.in_stance(FL));
  CHECK_TRUE(gait.in_stance(FR));
  run(remaining - 0.002);
  CHECK_FALSE(gait.in_stance(RR));
  run(0.004);
  CHECK_FALSE(gait.settling());
  run(1.0);
  for (int leg = 0; leg < kNumLegs; ++leg) CHECK_TRUE(gait.in_stance(leg));
}

TEST(Gait, RejectsBadParametersAndKeepsTheOldOnes) {
  GaitParams p;
  p.period_s = 0.0;
  CHECK(gait.configure(p) == GaitStatus::BadParams);
  p.period_s = 0.3;
  p.duty = 1.0;
  CHECK(gait.configure(p) == GaitStatus::BadParams);
  p.duty = std::numeric_limits<double>::quiet_NaN();
  CHECK(gait.configure(p) == GaitStatus::BadParams);
  DOUBLES_EQUAL(0.5, gait.params().duty, 0.0);
}

TEST(Gait, RejectsBadTimeSteps) {
  gait.request(GaitType::Trot);
  run(0.01);
  const double phase = gait.phase();
  CHECK(gait.advance(-0.001) == GaitStatus::BadTimeStep);
  CHECK(gait.advance(0.0) == GaitStatus::BadTimeStep);
  CHECK(gait.advance(std::numeric_limits<double>::infinity()) == GaitStatus::BadTimeStep);
  DOUBLES_EQUAL(phase, gait.phase(), 0.0);
}
