// The plant's own leg kinematics: conventions, Jacobian against finite differences, IK round trip.
#include "test/sim/plant_legs.hpp"

#include <CppUTest/TestHarness.h>

#include <Eigen/Dense>

using namespace locopush::sim;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kExact = 1e-12;
constexpr double kFiniteDifferenceStep_rad = 1e-6;
constexpr double kFiniteDifferenceTolerance_m = 1e-8;

// Joint angles across the workspace, inside the A1's ranges (calf in -2.6965..-0.9163).
const Eigen::Vector3d kPoses[] = {
    {0.0, 0.8, -1.6}, {0.3, 0.2, -1.0}, {-0.5, 1.4, -2.5}, {0.7, -0.6, -1.9}, {-0.1, 1.8, -1.2}};
}  // namespace

TEST_GROUP(PlantLegKinematics) {
  LegGeometry g;
};

TEST(PlantLegKinematics, ZeroAnglesHangTheFootStraightDownBesideTheHip) {
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d p = foot_position_body(g, leg, Eigen::Vector3d::Zero());
    DOUBLES_EQUAL(leg_front_sign(leg) * 0.1805, p.x(), kExact);
    DOUBLES_EQUAL(leg_side_sign(leg) * (0.047 + 0.0838), p.y(), kExact);
    DOUBLES_EQUAL(-0.4, p.z(), kExact);
  }
}

TEST(PlantLegKinematics, RightLegsAreOnTheNegativeYSide) {
  CHECK_TRUE(foot_position_body(g, kFR, Eigen::Vector3d::Zero()).y() < 0.0);
  CHECK_TRUE(foot_position_body(g, kRR, Eigen::Vector3d::Zero()).y() < 0.0);
  CHECK_TRUE(foot_position_body(g, kFL, Eigen::Vector3d::Zero()).y() > 0.0);
  CHECK_TRUE(hip_position_body(g, kRL).x() < 0.0);
}

TEST(PlantLegKinematics, PositiveThighAngleSwingsTheFootBackward) {
  const Eigen::Vector3d p = foot_position_body(g, kFL, Eigen::Vector3d(0.0, 0.3, 0.0));
  CHECK_TRUE(p.x() < hip_position_body(g, kFL).x());
}

TEST(PlantLegKinematics, NegativeCalfAngleBendsTheKneeBackwardAndLiftsTheFootForward) {
  // thigh 0, calf -pi/2: the calf points forward, horizontal, from the knee 0.2 m below the hip.
  const Eigen::Vector3d p = foot_position_body(g, kRR, Eigen::Vector3d(0.0, 0.0, -kPi / 2));
  DOUBLES_EQUAL(hip_position_body(g, kRR).x() + 0.2, p.x(), kExact);
  DOUBLES_EQUAL(-0.2, p.z(), kExact);
}

TEST(PlantLegKinematics, PositiveHipAngleSwingsTheFootToTheLeftOnEveryLeg) {
  for (int leg = 0; leg < kLegs; ++leg) {
    const double y0 = foot_position_body(g, leg, Eigen::Vector3d(0.0, 0.8, -1.6)).y();
    const double y1 = foot_position_body(g, leg, Eigen::Vector3d(0.2, 0.8, -1.6)).y();
    CHECK_TRUE(y1 > y0);
  }
}

TEST(PlantLegKinematics, JacobianMatchesFiniteDifferencesOfTheFootPosition) {
  const double h = kFiniteDifferenceStep_rad;
  for (int leg = 0; leg < kLegs; ++leg) {
    for (const Eigen::Vector3d& q : kPoses) {
      const Eigen::Matrix3d J = foot_jacobian_body(g, leg, q);
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d dq = h * Eigen::Vector3d::Unit(j);
        const Eigen::Vector3d column =
            (foot_position_body(g, leg, q + dq) - foot_position_body(g, leg, q - dq)) / (2 * h);
        for (int i = 0; i < 3; ++i) DOUBLES_EQUAL(column(i), J(i, j), kFiniteDifferenceTolerance_m);
      }
    }
  }
}

TEST(PlantLegKinematics, InverseKinematicsRecoversTheAnglesOfAnyReachableFoot) {
  for (int leg = 0; leg < kLegs; ++leg) {
    for (const Eigen::Vector3d& q : kPoses) {
      Eigen::Vector3d back;
      const IkResult r = leg_inverse_kinematics(g, leg, foot_position_body(g, leg, q), KneeLimit(0.05), back);
      CHECK_TRUE(r == IkResult::Ok);
      for (int j = 0; j < 3; ++j) DOUBLES_EQUAL(q(j), back(j), 1e-9);
    }
  }
}

TEST(PlantLegKinematics, FootUnderTheHipNeedsEqualAndOppositeThighAndCalfHalves) {
  // Foot 0.28 m straight below the thigh joint: q1 = -q2 / 2, hip angle 0.
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d target =
        hip_position_body(g, leg) + Eigen::Vector3d(0.0, leg_side_sign(leg) * 0.0838, -0.28);
    Eigen::Vector3d q;
    CHECK_TRUE(leg_inverse_kinematics(g, leg, target, KneeLimit(0.05), q) == IkResult::Ok);
    DOUBLES_EQUAL(0.0, q(0), 1e-12);
    DOUBLES_EQUAL(-0.5 * q(2), q(1), 1e-12);
    CHECK_TRUE(q(2) < -0.9163 && q(2) > -2.6965);
  }
}

TEST(PlantLegKinematics, AFootBeyondReachIsReportedWithFiniteNearestAngles) {
  Eigen::Vector3d q;
  const Eigen::Vector3d far = hip_position_body(g, kFR) + Eigen::Vector3d(0.0, -0.0838, -0.45);
  CHECK_TRUE(leg_inverse_kinematics(g, kFR, far, KneeLimit(0.05), q) == IkResult::OutOfReach);
  CHECK_TRUE(q.allFinite());
  const Eigen::Vector3d inside_hip_axis = hip_position_body(g, kFR) + Eigen::Vector3d(0.0, 0.0, -0.01);
  CHECK_TRUE(leg_inverse_kinematics(g, kFR, inside_hip_axis, KneeLimit(0.05), q) == IkResult::OutOfReach);
  CHECK_TRUE(q.allFinite());
}
