// Tests of the A1 parameter table (firmware/model/a1_params.hpp) against the spec's numbers.
#include "firmware/model/a1_params.hpp"

#include <CppUTest/TestHarness.h>

using namespace locopush::model;

TEST_GROUP(A1Parameters){};

TEST(A1Parameters, JointIndexRunsLegByLegInTheOrderHipThighCalf) {
  static_assert(joint_index(Leg::FR, Joint::Hip) == 0);
  static_assert(joint_index(Leg::RL, Joint::Calf) == kNumJoints - 1);
  const Joint joints[] = {Joint::Hip, Joint::Thigh, Joint::Calf};
  int expected = 0;
  for (const Leg leg : kAllLegs) {
    for (const Joint joint : joints) LONGS_EQUAL(expected++, joint_index(leg, joint));
  }
  LONGS_EQUAL(12, expected);
  LONGS_EQUAL(12, kNumJoints);
}

TEST(A1Parameters, LegsAreOrderedFrontRightFrontLeftRearRightRearLeft) {
  STRCMP_EQUAL("FR", to_string(kAllLegs[0]));
  STRCMP_EQUAL("FL", to_string(kAllLegs[1]));
  STRCMP_EQUAL("RR", to_string(kAllLegs[2]));
  STRCMP_EQUAL("RL", to_string(kAllLegs[3]));
  for (int i = 0; i < kNumLegs; ++i) LONGS_EQUAL(i, leg_index(kAllLegs[i]));
}

TEST(A1Parameters, SignsPutEachHipInItsOwnQuadrant) {
  // Body frame x forward, y left: right legs at -y, rear legs at -x.
  DOUBLES_EQUAL(1.0, fore_sign(Leg::FR), 0.0);
  DOUBLES_EQUAL(-1.0, side_sign(Leg::FR), 0.0);
  DOUBLES_EQUAL(1.0, fore_sign(Leg::FL), 0.0);
  DOUBLES_EQUAL(1.0, side_sign(Leg::FL), 0.0);
  DOUBLES_EQUAL(-1.0, fore_sign(Leg::RR), 0.0);
  DOUBLES_EQUAL(-1.0, side_sign(Leg::RR), 0.0);
  DOUBLES_EQUAL(-1.0, fore_sign(Leg::RL), 0.0);
  DOUBLES_EQUAL(1.0, side_sign(Leg::RL), 0.0);
}

TEST(A1Parameters, JointLimitsAgreeWithTheSpecsRoundedRadians) {
  // The spec quotes the URDF's degree limits in radians to four decimals.
  DOUBLES_EQUAL(-0.8029, a1::kHipLimits.min_rad, 5e-5);
  DOUBLES_EQUAL(0.8029, a1::kHipLimits.max_rad, 5e-5);
  DOUBLES_EQUAL(-1.0472, a1::kThighLimits.min_rad, 5e-5);
  DOUBLES_EQUAL(4.1888, a1::kThighLimits.max_rad, 5e-5);
  DOUBLES_EQUAL(-2.6965, a1::kCalfLimits.min_rad, 5e-5);
  DOUBLES_EQUAL(-0.9163, a1::kCalfLimits.max_rad, 5e-5);
  DOUBLES_EQUAL(a1::kHipLimits.max_rad, a1::kJointLimits[static_cast<int>(Joint::Hip)].max_rad,
                0.0);
  DOUBLES_EQUAL(a1::kThighLimits.min_rad, a1::kJointLimits[static_cast<int>(Joint::Thigh)].min_rad,
                0.0);
  DOUBLES_EQUAL(a1::kCalfLimits.min_rad, a1::kJointLimits[static_cast<int>(Joint::Calf)].min_rad,
                0.0);
}

TEST(A1Parameters, TotalMassIsTheTrunkPlusFourLegsOfLinks) {
  // 6.0 + 4 * (0.696 + 1.013 + 0.166 + 0.06) kg.
  DOUBLES_EQUAL(1.935, a1::kLegMass_kg, 1e-12);
  DOUBLES_EQUAL(13.74, a1::kTotalMass_kg, 1e-12);
}
