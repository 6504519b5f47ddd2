// Tests of the A1 leg model (firmware/model/leg_kinematics.hpp).
//
// Expected values come from outside the code under test where possible: hand-computed poses,
// finite differences of forward kinematics, virtual work, mirror symmetry and lever arms.
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "alloc_counter.hpp"
#include "firmware/model/a1_params.hpp"
#include "firmware/model/leg_kinematics.hpp"

#include <CppUTest/TestHarness.h>

using Eigen::Matrix3d;
using Eigen::Vector3d;
using namespace locopush::model;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Value i of n evenly spaced over a joint's range, both ends included exactly.
double grid_angle(JointLimits limits, int i, int n) {
  if (i == n - 1) return limits.max_rad;
  return limits.min_rad + (limits.max_rad - limits.min_rad) * i / (n - 1);
}

/// Calls f(q) for every pose of an n x n x n grid over the joint ranges.
template <typename F>
void for_each_grid_pose(int n, F&& f) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        f(Vector3d(grid_angle(a1::kHipLimits, i, n), grid_angle(a1::kThighLimits, j, n),
                   grid_angle(a1::kCalfLimits, k, n)));
}

/// Uniformly random poses inside the joint limits, reproducible.
class RandomPoses {
 public:
  explicit RandomPoses(unsigned seed) : rng_(seed) {}
  Vector3d next() {
    return Vector3d(in(a1::kHipLimits), in(a1::kThighLimits), in(a1::kCalfLimits));
  }
  double in(JointLimits limits) { return uniform(limits.min_rad, limits.max_rad); }
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }

 private:
  std::mt19937 rng_;
};

SimpleString describe(Leg leg, const Vector3d& q_rad) {
  return StringFromFormat("%s at q = (%.6f, %.6f, %.6f) rad", to_string(leg), q_rad(0), q_rad(1),
                          q_rad(2));
}

SimpleString describe(const Vector3d& v) {
  return StringFromFormat("(%.12f, %.12f, %.12f)", v(0), v(1), v(2));
}

void check_near(const Vector3d& expected, const Vector3d& actual, double tolerance,
                const SimpleString& context) {
  if (!((expected - actual).cwiseAbs().maxCoeff() <= tolerance)) {
    FAIL((context + ": expected " + describe(expected) + ", got " + describe(actual))
             .asCharString());
  }
}

/// Weight on each foot when all four share the robot's total mass [N].
double foot_load_N() { return a1::kTotalMass_kg * kGravity_mps2 / kNumLegs; }

Vector3d mirror_y(const Vector3d& v) { return Vector3d(v.x(), -v.y(), v.z()); }

/// Position of the thigh joint in the body frame when the hip angle is zero.
Vector3d thigh_joint_at_zero_hip(Leg leg) {
  return hip_position_body(leg) + Vector3d(0.0, side_sign(leg) * a1::kAbductionOffset_m, 0.0);
}

}  // namespace

// ---- Forward kinematics, checked by hand ---------------------------------------------------

TEST_GROUP(LegForwardKinematics){};

TEST(LegForwardKinematics, AllZeroAnglesHangEveryFootStraightBelowItsThighJoint) {
  const Vector3d zero = Vector3d::Zero();
  check_near(Vector3d(0.1805, -0.1308, -0.4), foot_position_body(Leg::FR, zero), 1e-15, "FR");
  check_near(Vector3d(0.1805, 0.1308, -0.4), foot_position_body(Leg::FL, zero), 1e-15, "FL");
  check_near(Vector3d(-0.1805, -0.1308, -0.4), foot_position_body(Leg::RR, zero), 1e-15, "RR");
  check_near(Vector3d(-0.1805, 0.1308, -0.4), foot_position_body(Leg::RL, zero), 1e-15, "RL");
  check_near(Vector3d(0.0, -0.0838, -0.4), foot_position_hip(Leg::FR, zero), 1e-15, "FR hip frame");
}

TEST(LegForwardKinematics, PositiveThighAngleSwingsTheFootBackward) {
  // Thigh at +90 degrees, knee straight: the leg points straight back along -x.
  check_near(Vector3d(-0.4, -0.0838, 0.0), foot_position_hip(Leg::FR, Vector3d(0.0, kPi / 2, 0.0)),
             1e-15, "FR");
}

TEST(LegForwardKinematics, NegativeCalfAngleFoldsTheShankForwardUnderABackwardKnee) {
  // Thigh vertical, calf at -90 degrees: knee 0.2 m below the thigh joint, shank pointing forward.
  check_near(Vector3d(0.2, 0.0838, -0.2), foot_position_hip(Leg::FL, Vector3d(0.0, 0.0, -kPi / 2)),
             1e-15, "FL");
}

TEST(LegForwardKinematics, RightAngleKneePutsTheFootBelowTheThighJoint) {
  // Thigh 45 degrees back, calf -90: an isosceles right triangle, foot 0.2*sqrt(2) below.
  const Vector3d q(0.0, kPi / 4, -kPi / 2);
  check_near(Vector3d(-0.1805, -0.1308, -0.28284271247461906), foot_position_body(Leg::RR, q),
             1e-15, "RR");
}

TEST(LegForwardKinematics, PositiveHipAngleSwingsTheFootTowardsPlusY) {
  // Straight leg, hip +30 degrees: the hip-frame point (0, 0.0838, -0.4) rotated about x gives
  // y = 0.0838 cos30 + 0.4 sin30, z = 0.0838 sin30 - 0.4 cos30.
  const Vector3d q(kPi / 6, 0.0, 0.0);
  check_near(Vector3d(0.0, 0.27257292883713596, -0.3045101615137755), foot_position_hip(Leg::FL, q),
             1e-15, "FL (outward)");
  // On a right leg the same angle swings the foot inward, towards the body (also +y).
  check_near(Vector3d(0.0, 0.2 - 0.07257292883713596, -0.0419 - 0.34641016151377544),
             foot_position_hip(Leg::FR, q), 1e-15, "FR (inward)");
}

// ---- Inverse kinematics --------------------------------------------------------------------

TEST_GROUP(LegInverseKinematics){};

TEST(LegInverseKinematics, InverseUndoesForwardOverTheWorkspaceOfEveryLeg) {
  // 17 values per joint, both limits included: 4913 poses per leg, none skipped. Poses where the
  // foot passes through the abduction singularity (leg plane horizontal) are included too; the
  // two abduction branches then coincide, which IK handles.
  constexpr int kPerJoint = 17;
  int poses = 0;
  for (const Leg leg : kAllLegs) {
    for_each_grid_pose(kPerJoint, [&](const Vector3d& q) {
      const Vector3d target = foot_position_body(leg, q);
      Vector3d q_ik = Vector3d::Zero();
      const IkStatus status = inverse_kinematics(leg, target, q_ik);
      if (status != IkStatus::Ok)
        FAIL((describe(leg, q) + ": " + to_string(status)).asCharString());
      CHECK_TEXT(within_limits(q_ik), describe(leg, q).asCharString());
      check_near(target, foot_position_body(leg, q_ik), 1e-9, describe(leg, q));
      ++poses;
    });
  }
  LONGS_EQUAL(4 * kPerJoint * kPerJoint * kPerJoint, poses);
}

TEST(LegInverseKinematics, InverseUndoesForwardAtRandomPosesOfEveryLeg) {
  RandomPoses poses(12345u);
  for (const Leg leg : kAllLegs) {
    for (int n = 0; n < 20000; ++n) {
      const Vector3d q = poses.next();
      const Vector3d target = foot_position_body(leg, q);
      Vector3d q_ik = Vector3d::Zero();
      const IkStatus status = inverse_kinematics(leg, target, q_ik);
      if (status != IkStatus::Ok)
        FAIL((describe(leg, q) + ": " + to_string(status)).asCharString());
      check_near(target, foot_position_body(leg, q_ik), 1e-9, describe(leg, q));
    }
  }
}

TEST(LegInverseKinematics, RecoversTheJointAnglesWhereTheSolutionIsUnique) {
  // With the foot well below the thigh axis (leg-plane z < -0.05 m) and |hip| <= 0.25 rad, the
  // other abduction branch needs |hip| > 0.25 + 2 atan(0.05 / 0.0838) > 0.8029: out of limits.
  RandomPoses poses(777u);
  int checked = 0;
  for (const Leg leg : kAllLegs) {
    for (int n = 0; n < 20000; ++n) {
      Vector3d q;
      q(0) = poses.uniform(-0.25, 0.25);
      q(1) = poses.in(a1::kThighLimits);
      q(2) = poses.in(a1::kCalfLimits);
      const double leg_plane_z_m =
          -a1::kThighLength_m * std::cos(q(1)) - a1::kCalfLength_m * std::cos(q(1) + q(2));
      if (leg_plane_z_m > -0.05) continue;
      Vector3d q_ik = Vector3d::Zero();
      CHECK(inverse_kinematics(leg, foot_position_body(leg, q), q_ik) == IkStatus::Ok);
      check_near(q, q_ik, 1e-9, describe(leg, q));
      ++checked;
    }
  }
  CHECK(checked > 20000);
}

TEST(LegInverseKinematics, PrefersTheFootBelowTheThighAxisWhenBothAbductionBranchesFit) {
  // q_above puts the foot 9.6398 mm above the thigh axis in the leg plane (z = -0.2 cos 2.2 -
  // 0.2 cos 1.0). The other branch reaches the same point with the hip rolled by
  // 2 atan(0.0096398 / 0.0838) = 0.229059 rad, well inside the limits; IK must return that one.
  const Vector3d q_above(0.0, 2.2, -1.2);
  for (const Leg leg : kAllLegs) {
    const Vector3d target = foot_position_body(leg, q_above);
    Vector3d q = Vector3d::Zero();
    CHECK(inverse_kinematics(leg, target, q) == IkStatus::Ok);
    const double leg_plane_z_m =
        -a1::kThighLength_m * std::cos(q(1)) - a1::kCalfLength_m * std::cos(q(1) + q(2));
    CHECK_TEXT(leg_plane_z_m < 0.0, to_string(leg));
    DOUBLES_EQUAL(0.229059, std::fabs(q(0)), 1e-6);
    check_near(target, foot_position_body(leg, q), 1e-9, to_string(leg));
  }
}

TEST(LegInverseKinematics, TargetsARoundingErrorInsideTheHipAxisCylinderStillSolve) {
  // Foot 0.3 m straight back at thigh-axis height, i.e. on the cylinder of radius 0.0838 m
  // around the hip axis (the abduction singularity). Squared radius 1e-13 m^2 short of it is
  // rounding and must solve (foot error ~1e-13 / (2 * 0.0838) m); 1e-10 m^2 short is a real miss.
  const double abd_sq = a1::kAbductionOffset_m * a1::kAbductionOffset_m;
  for (const Leg leg : kAllLegs) {
    const double side = side_sign(leg);
    const Vector3d nearly =
        hip_position_body(leg) + Vector3d(-0.3, side * std::sqrt(abd_sq - 1e-13), 0.0);
    Vector3d q = Vector3d::Zero();
    CHECK(inverse_kinematics(leg, nearly, q) == IkStatus::Ok);
    check_near(nearly, foot_position_body(leg, q), 1e-11, to_string(leg));

    const Vector3d inside =
        hip_position_body(leg) + Vector3d(-0.3, side * std::sqrt(abd_sq - 1e-10), 0.0);
    CHECK(inverse_kinematics(leg, inside, q) == IkStatus::OutOfReach);
  }
}

TEST(LegInverseKinematics, TargetsBeyondTheStretchedLegAreOutOfReach) {
  for (const Leg leg : kAllLegs) {
    const Vector3d thigh_joint = thigh_joint_at_zero_hip(leg);
    const Vector3d targets[] = {
        thigh_joint + Vector3d(0.0, 0.0, -0.401),  // 1 mm beyond straight down
        thigh_joint + Vector3d(0.3, 0.0, -0.3),    // 0.424 m diagonally
        thigh_joint + Vector3d(-0.41, 0.0, 0.0),   // straight back
        Vector3d(5.0, -3.0, 2.0),                  // across the room
    };
    for (const Vector3d& target : targets) {
      const Vector3d sentinel(0.1, 0.2, -1.5);
      Vector3d q = sentinel;
      const IkStatus status = inverse_kinematics(leg, target, q);
      STRCMP_EQUAL(to_string(IkStatus::OutOfReach), to_string(status));
      check_near(sentinel, q, 0.0, "output left unchanged");
    }
  }
}

TEST(LegInverseKinematics, TargetsCloserToTheHipAxisThanTheAbductionOffsetAreOutOfReach) {
  // The thigh joint circles the hip x axis at radius 0.0838 m: nothing inside that cylinder.
  for (const Leg leg : kAllLegs) {
    const Vector3d hip = hip_position_body(leg);
    const Vector3d targets[] = {
        hip,                                                // on the axis
        hip + Vector3d(-0.2, 0.0, -0.05),                   // 0.05 m from the axis
        hip + Vector3d(0.1, side_sign(leg) * 0.06, -0.05),  // 0.078 m from the axis
    };
    for (const Vector3d& target : targets) {
      Vector3d q = Vector3d::Zero();
      const IkStatus status = inverse_kinematics(leg, target, q);
      STRCMP_EQUAL(to_string(IkStatus::OutOfReach), to_string(status));
      check_near(Vector3d::Zero(), q, 0.0, "output left unchanged");
    }
  }
}

TEST(LegInverseKinematics, ReachableTargetsThatNeedAJointBeyondItsLimitSaySo) {
  for (const Leg leg : kAllLegs) {
    const double abd_m = side_sign(leg) * a1::kAbductionOffset_m;
    const Vector3d thigh_joint = thigh_joint_at_zero_hip(leg);
    const Vector3d targets[] = {
        thigh_joint + Vector3d(0.0, 0.0, -0.39),  // knee nearly straight: calf above -52.5 deg
        thigh_joint + Vector3d(0.0, 0.0, -0.05),  // knee folded past -154.5 deg
        // Hip at +60 degrees (limit 46): leg-plane point (0, abd, -0.3) rotated by 60 about x.
        hip_position_body(leg) +
            Vector3d(0.0, 0.5 * abd_m + 0.3 * std::sqrt(0.75), std::sqrt(0.75) * abd_m - 0.5 * 0.3),
    };
    for (const Vector3d& target : targets) {
      Vector3d q = Vector3d::Constant(0.5);
      const IkStatus status = inverse_kinematics(leg, target, q);
      STRCMP_EQUAL(to_string(IkStatus::OutsideJointLimits), to_string(status));
      check_near(Vector3d::Constant(0.5), q, 0.0, "output left unchanged");
    }
  }
}

TEST(LegInverseKinematics, NonFiniteTargetsAreRejectedWithoutTouchingTheOutput) {
  const double bad_values[] = {kNaN, kInf, -kInf};
  for (const Leg leg : kAllLegs) {
    for (int axis = 0; axis < 3; ++axis) {
      for (const double bad : bad_values) {
        Vector3d target = stand_foot_position_body(leg, a1::kStandHeightNominal_m);
        target(axis) = bad;
        const Vector3d sentinel(0.0, 0.8, -1.6);
        Vector3d q = sentinel;
        const IkStatus status = inverse_kinematics(leg, target, q);
        STRCMP_EQUAL(to_string(IkStatus::NonFiniteInput), to_string(status));
        CHECK(all_finite(q));
        check_near(sentinel, q, 0.0, "output left unchanged");
      }
    }
  }
}

TEST(LegInverseKinematics, StatusesAgreeWithTheGeometryForAnyTargetAroundTheHip) {
  // Random targets in a 1.2 m box around each hip, most of them unreachable. Ok must mean an
  // exact, admissible solution; OutOfReach must mean the geometry cannot get there; any other
  // status leaves the output alone. No NaN anywhere (the IEEE754 plugin would fail the test).
  std::mt19937 rng(2024u);
  std::uniform_real_distribution<double> coordinate(-0.6, 0.6);
  int ok = 0, out_of_reach = 0, outside_limits = 0;
  for (const Leg leg : kAllLegs) {
    for (int n = 0; n < 50000; ++n) {
      const Vector3d offset(coordinate(rng), coordinate(rng), coordinate(rng));
      const Vector3d target = hip_position_body(leg) + offset;
      const Vector3d sentinel(-0.3, 2.0, -2.0);
      Vector3d q = sentinel;
      const IkStatus status = inverse_kinematics(leg, target, q);
      CHECK(all_finite(q));
      // Reachability from first principles: distance from the hip axis, then from the thigh joint.
      const double axis_distance_sq = offset.y() * offset.y() + offset.z() * offset.z();
      const double abd_sq = a1::kAbductionOffset_m * a1::kAbductionOffset_m;
      const bool inside_cylinder = axis_distance_sq < abd_sq;
      const double reach_m =
          inside_cylinder ? 0.0 : std::hypot(offset.x(), std::sqrt(axis_distance_sq - abd_sq));
      const bool geometric = !inside_cylinder && reach_m <= 0.4;
      switch (status) {
        case IkStatus::Ok:
          ++ok;
          CHECK(geometric);
          CHECK(within_limits(q));
          check_near(target, foot_position_body(leg, q), 1e-9, describe(target));
          break;
        case IkStatus::OutOfReach:
          ++out_of_reach;
          CHECK(!geometric);
          check_near(sentinel, q, 0.0, "output left unchanged");
          break;
        case IkStatus::OutsideJointLimits:
          ++outside_limits;
          CHECK(geometric);
          check_near(sentinel, q, 0.0, "output left unchanged");
          break;
        case IkStatus::NonFiniteInput: FAIL("finite target reported as non-finite");
      }
    }
  }
  // Each outcome must actually have been exercised.
  CHECK(ok > 1000);
  CHECK(out_of_reach > 1000);
  CHECK(outside_limits > 1000);
}

// ---- Jacobian ------------------------------------------------------------------------------

TEST_GROUP(LegJacobian){};

TEST(LegJacobian, MatchesCentralDifferencesOfForwardKinematicsOnEveryLeg) {
  // Step 1e-6 rad: truncation ~h^2/6 * |p'''| < 1e-13 m/rad, rounding ~1e-16 m / h = 1e-10 m/rad.
  // The 1e-8 tolerance is a hundred times below the 1e-6 the spec asks for and still 100x above
  // the expected error.
  constexpr double kStep_rad = 1e-6;
  RandomPoses random(99u);
  for (const Leg leg : kAllLegs) {
    auto check_pose = [&](const Vector3d& q) {
      const Matrix3d jacobian = foot_jacobian(leg, q);
      for (int j = 0; j < 3; ++j) {
        const Vector3d dq = Vector3d::Unit(j) * kStep_rad;
        const Vector3d column =
            (foot_position_body(leg, q + dq) - foot_position_body(leg, q - dq)) / (2.0 * kStep_rad);
        check_near(column, jacobian.col(j), 1e-8,
                   describe(leg, q) + StringFromFormat(", column %d", j));
      }
    };
    for_each_grid_pose(9, check_pose);
    for (int n = 0; n < 2000; ++n) check_pose(random.next());
  }
}

TEST(LegJacobian, IsTheSameInTheHipAndBodyFrames) {
  // The frames differ by a translation only, so finite differences in the hip frame agree too.
  const Vector3d q(0.3, 0.9, -1.7);
  constexpr double kStep_rad = 1e-6;
  for (const Leg leg : kAllLegs) {
    const Vector3d dq = Vector3d::Unit(0) * kStep_rad;
    const Vector3d column =
        (foot_position_hip(leg, q + dq) - foot_position_hip(leg, q - dq)) / (2.0 * kStep_rad);
    check_near(column, foot_jacobian(leg, q).col(0), 1e-8, describe(leg, q));
  }
}

TEST(LegJacobian, FootKinematicsGivesExactlyThePositionAndJacobianOfTheSeparateCalls) {
  // The controller takes both from one evaluation; the log of a run must not change for it.
  // Exact equality: the combined call must do the same arithmetic, not merely close arithmetic.
  RandomPoses random(7u);
  for (const Leg leg : kAllLegs) {
    for (int n = 0; n < 500; ++n) {
      const Vector3d q = random.next();
      const FootKinematics kin = foot_kinematics(leg, q);
      const Vector3d p = foot_position_body(leg, q);
      const Matrix3d J = foot_jacobian(leg, q);
      for (int i = 0; i < 3; ++i) {
        CHECK_TEXT(kin.position_body_m(i) == p(i), describe(leg, q).asCharString());
        for (int j = 0; j < 3; ++j) CHECK_TEXT(kin.jacobian(i, j) == J(i, j), describe(leg, q).asCharString());
      }
    }
  }
}

// ---- Torque map ----------------------------------------------------------------------------

TEST_GROUP(LegTorqueMap){};

TEST(LegTorqueMap, JointWorkEqualsTheWorkTheFootDoesOnTheEnvironment) {
  // Virtual work: the motors' work tau.dq goes into the environment as f.dp, f being the force
  // the foot applies. dp from a central FK difference over dq ~ 1e-5 rad: its truncation error
  // is ~|dq|^3/24 * |p'''| ~ 1e-17 m and its rounding ~1e-16 m; with |f| <= 87 N both terms are
  // below 1e-14 J, while the work itself is ~1e-4 J. Tolerance 1e-12 J.
  std::mt19937 rng(31u);
  std::uniform_real_distribution<double> force(-50.0, 50.0);
  std::uniform_real_distribution<double> magnitude(0.5e-5, 1e-5);
  std::bernoulli_distribution negative(0.5);
  RandomPoses poses(32u);
  for (const Leg leg : kAllLegs) {
    for (int n = 0; n < 5000; ++n) {
      const Vector3d q = poses.next();
      const Vector3d f_foot(force(rng), force(rng), force(rng));
      Vector3d dq;
      for (int j = 0; j < 3; ++j) dq(j) = (negative(rng) ? -1.0 : 1.0) * magnitude(rng);
      const Vector3d dp =
          foot_position_body(leg, q + 0.5 * dq) - foot_position_body(leg, q - 0.5 * dq);
      const double joint_work_J = joint_torque_from_foot_force(leg, q, f_foot).dot(dq);
      const double foot_work_J = f_foot.dot(dp);
      DOUBLES_EQUAL_TEXT(foot_work_J, joint_work_J, 1e-12, describe(leg, q).asCharString());
    }
  }
}

TEST(LegTorqueMap, StanceTorqueIsTheFootForceMapWithTheReactionReversed) {
  const Vector3d q(-0.2, 0.8, -1.6);
  const Vector3d f_grf(10.0, -5.0, 40.0);
  for (const Leg leg : kAllLegs) {
    check_near(joint_torque_from_foot_force(leg, q, -f_grf), stance_torque_from_grf(leg, q, f_grf),
               1e-15, describe(leg, q));
  }
}

TEST(LegTorqueMap, TheInverseMapsUndoTheForwardMapsAtRandomPosesOfEveryLeg) {
  // f -> tau = J^T f -> f again, and dq -> v = J dq -> dq again. The error of a 3 x 3 solve is
  // about its condition number times the rounding of its inputs; poses with cond(J) above 1e4
  // (near the stretched leg) are left out, so 1e-9 relative is a margin of about 1e3.
  RandomPoses random(41u);
  std::mt19937 rng(43u);
  std::uniform_real_distribution<double> component(-60.0, 60.0);
  int solved = 0;
  for (const Leg leg : kAllLegs) {
    for (int n = 0; n < 500; ++n) {
      const Vector3d q = random.next();
      const Matrix3d J = foot_jacobian(leg, q);
      const Eigen::JacobiSVD<Matrix3d> svd(J);
      const double cond = svd.singularValues()(0) / svd.singularValues()(2);
      if (!(std::fabs(J.determinant()) > 1e-6) || cond > 1e4) continue;  // near the stretched leg
      const Vector3d f(component(rng), component(rng), component(rng));
      Vector3d f_back(NAN, NAN, NAN);
      CHECK_TRUE(foot_force_from_joint_torque(J, joint_torque_from_foot_force(J, f), 1e-6, f_back));
      CHECK_TEXT((f_back - f).norm() <= 1e-9 * f.norm(), describe(leg, q).asCharString());
      const Vector3d dq = f / 10.0;  // rad/s
      Vector3d dq_back(NAN, NAN, NAN);
      CHECK_TRUE(joint_rates_from_foot_velocity(J, J * dq, 1e-6, dq_back));
      CHECK_TEXT((dq_back - dq).norm() <= 1e-9 * dq.norm(), describe(leg, q).asCharString());
      ++solved;
    }
  }
  CHECK_TRUE(solved > 1500);  // most admissible poses are far from singular
}

TEST(LegTorqueMap, TheInverseMapsRefuseASingularOrNonFiniteJacobianAndLeaveTheResult) {
  // The stretched leg (knee at zero) has its thigh and calf columns parallel: det J = 0.
  const Matrix3d stretched = foot_jacobian(Leg::FL, Vector3d(0.1, 0.3, 0.0));
  DOUBLES_EQUAL(0.0, stretched.determinant(), 1e-15);
  Matrix3d nan_jacobian = foot_jacobian(Leg::FL, Vector3d(0.1, 0.8, -1.5));
  nan_jacobian(1, 2) = NAN;
  // A Jacobian whose determinant sits between the two thresholds: refused by the larger one.
  const Matrix3d scaled = 0.01 * foot_jacobian(Leg::RR, Vector3d(0.0, 0.8, -1.5));  // det ~ 1e-8
  const Vector3d b(1.0, 2.0, 3.0);
  const Matrix3d* refused[] = {&stretched, &nan_jacobian, &scaled};
  for (const Matrix3d* J : refused) {
    Vector3d out(7.0, 8.0, 9.0);
    CHECK_FALSE(foot_force_from_joint_torque(*J, b, 1e-6, out));
    CHECK_FALSE(joint_rates_from_foot_velocity(*J, b, 1e-6, out));
    CHECK_TRUE(out == Vector3d(7.0, 8.0, 9.0));
  }
  Vector3d out;
  CHECK_TRUE(foot_force_from_joint_torque(scaled, b, 1e-12, out));
  CHECK_TRUE((scaled.transpose() * out - b).norm() < 1e-9);
}

// ---- Symmetry ------------------------------------------------------------------------------

TEST_GROUP(LegSymmetry){};

TEST(LegSymmetry, LeftLegsMirrorTheRightLegsWithTheHipAngleNegated) {
  const Matrix3d mirror_task = Vector3d(1.0, -1.0, 1.0).asDiagonal();   // y -> -y
  const Matrix3d mirror_joint = Vector3d(-1.0, 1.0, 1.0).asDiagonal();  // hip -> -hip
  const Leg pairs[2][2] = {{Leg::FR, Leg::FL}, {Leg::RR, Leg::RL}};
  for (const auto& pair : pairs) {
    const Leg right = pair[0];
    const Leg left = pair[1];
    for_each_grid_pose(11, [&](const Vector3d& q) {
      const Vector3d q_mirrored = mirror_joint * q;
      check_near(mirror_y(foot_position_body(right, q)), foot_position_body(left, q_mirrored),
                 1e-15, describe(right, q));
      // Velocities mirror too: J_left(q') = M_task J_right(q) M_joint.
      const Matrix3d expected = mirror_task * foot_jacobian(right, q) * mirror_joint;
      CHECK_TEXT((expected - foot_jacobian(left, q_mirrored)).cwiseAbs().maxCoeff() < 1e-15,
                 describe(right, q).asCharString());
    });
  }
}

TEST(LegSymmetry, RearLegsDifferFromFrontLegsByTheHipXOffsetOnly) {
  const Vector3d front_to_rear(-2.0 * a1::kHipOffsetX_m, 0.0, 0.0);
  const Leg pairs[2][2] = {{Leg::FR, Leg::RR}, {Leg::FL, Leg::RL}};
  for (const auto& pair : pairs) {
    const Leg front = pair[0];
    const Leg rear = pair[1];
    for_each_grid_pose(11, [&](const Vector3d& q) {
      check_near(foot_position_body(front, q) + front_to_rear, foot_position_body(rear, q), 1e-15,
                 describe(front, q));
      check_near(foot_position_hip(front, q), foot_position_hip(rear, q), 0.0, describe(front, q));
      CHECK_TEXT(foot_jacobian(front, q) == foot_jacobian(rear, q),
                 describe(front, q).asCharString());
    });
  }
}

// ---- Joint limits --------------------------------------------------------------------------

TEST_GROUP(LegJointLimits){};

TEST(LegJointLimits, WithinLimitsIncludesTheEndsAndNothingBeyond) {
  const Vector3d lower(a1::kHipLimits.min_rad, a1::kThighLimits.min_rad, a1::kCalfLimits.min_rad);
  const Vector3d upper(a1::kHipLimits.max_rad, a1::kThighLimits.max_rad, a1::kCalfLimits.max_rad);
  CHECK(within_limits(lower));
  CHECK(within_limits(upper));
  for (int j = 0; j < 3; ++j) {
    CHECK_FALSE(within_limits(lower - Vector3d::Unit(j) * 1e-12));
    CHECK_FALSE(within_limits(upper + Vector3d::Unit(j) * 1e-12));
  }
  CHECK_FALSE(within_limits(Vector3d::Zero()));  // straight knee: calf 0 > -52.5 deg
}

TEST(LegJointLimits, WithinLimitsRejectsNonFiniteAngles) {
  const double bad_values[] = {kNaN, kInf, -kInf};
  for (int j = 0; j < 3; ++j) {
    for (const double bad : bad_values) {
      Vector3d q(0.0, 0.8, -1.6);
      q(j) = bad;
      CHECK_FALSE(within_limits(q));
    }
  }
}

TEST(LegJointLimits, ClampMovesEachAngleToItsNearestLimit) {
  check_near(Vector3d(a1::kHipLimits.max_rad, a1::kThighLimits.min_rad, a1::kCalfLimits.max_rad),
             clamp_to_limits(Vector3d(1.0, -2.0, 0.3)), 0.0, "beyond");
  check_near(Vector3d(a1::kHipLimits.min_rad, a1::kThighLimits.max_rad, a1::kCalfLimits.min_rad),
             clamp_to_limits(Vector3d(-kInf, kInf, -kInf)), 0.0, "infinite");
  check_near(Vector3d(0.1, 2.0, -1.2), clamp_to_limits(Vector3d(0.1, 2.0, -1.2)), 0.0, "inside");
}

TEST(LegJointLimits, ClampTurnsNaNIntoTheAdmissibleAngleNearestZero) {
  const Vector3d clamped = clamp_to_limits(Vector3d(kNaN, kNaN, kNaN));
  check_near(Vector3d(0.0, 0.0, a1::kCalfLimits.max_rad), clamped, 0.0, "NaN");
  CHECK(within_limits(clamped));
}

// ---- Standing ------------------------------------------------------------------------------

TEST_GROUP(StandPose){};

TEST(StandPose, NominalFeetSitBelowTheThighJointsOnTheGround) {
  // Trunk origin 0.30 m up, foot sphere (radius 0.02 m) touching the ground: centre at z = -0.28.
  check_near(Vector3d(0.1805, -0.1308, -0.28), stand_foot_position_body(Leg::FR, 0.30), 1e-15,
             "FR");
  check_near(Vector3d(-0.1805, 0.1308, -0.28), stand_foot_position_body(Leg::RL, 0.30), 1e-15,
             "RL");
}

TEST(StandPose, NominalStandIsAnIsoscelesKneeTriangleOnEveryLeg) {
  // Foot 0.28 m straight below the thigh joint, two 0.2 m links: the thigh leans back by
  // acos(0.14 / 0.2) = acos(0.7), the calf folds by twice that, the hip stays at zero.
  const Vector3d expected(0.0, 0.7953988301841436, -2.0 * 0.7953988301841436);
  for (const Leg leg : kAllLegs) {
    Vector3d q = Vector3d::Zero();
    CHECK(inverse_kinematics(leg, stand_foot_position_body(leg, 0.30), q) == IkStatus::Ok);
    check_near(expected, q, 1e-12, to_string(leg));
  }
}

TEST(StandPose, GravityLoadNeedsTorquesOfTheRightSignAndSizeFromTheLeverArms) {
  // Each foot carries m g / 4 upward. The motor torque about a joint axis cancels the moment of
  // that force about the axis, so it is the load times the horizontal lever arm:
  //   hip:   the foot is 0.0838 m outward of the hip x axis. On a right leg (foot at -y) the load
  //          rolls the leg towards -hip; the motor answers with +0.0838 W. Left legs: -0.0838 W.
  //   thigh: the foot is straight below the thigh axis: no lever arm, no torque.
  //   calf:  the knee sits sqrt(0.2^2 - 0.14^2) = 0.142829 m behind the foot. The load folds
  //          the knee further (towards more negative calf); the motor pushes back: +0.142829 W.
  const double load_N = foot_load_N();
  const Vector3d f_grf(0.0, 0.0, load_N);
  for (const Leg leg : kAllLegs) {
    Vector3d q = Vector3d::Zero();
    CHECK(inverse_kinematics(leg, stand_foot_position_body(leg, 0.30), q) == IkStatus::Ok);
    const Vector3d tau = stance_torque_from_grf(leg, q, f_grf);
    const Vector3d expected(-side_sign(leg) * 0.0838 * load_N, 0.0, 0.142828568570857 * load_N);
    check_near(expected, tau, 1e-9, to_string(leg));
    CHECK(tau.cwiseAbs().maxCoeff() < a1::kMaxJointTorque_Nm);
  }
  // Magnitudes as a person would quote them: 13.74 kg robot, 33.7 N per foot.
  DOUBLES_EQUAL(33.697, load_N, 1e-3);
  DOUBLES_EQUAL(4.813, 0.142828568570857 * load_N, 1e-3);
}

TEST(StandPose, FeetAheadOfTheThighJointsNeedPositiveThighTorque) {
  // Foot 0.05 m ahead of the thigh joint and 0.28 m below it. Thigh lever arm +0.05 m. The knee
  // lies behind the hip-foot line at the apex of the isosceles triangle over it.
  constexpr double kAhead_m = 0.05;
  constexpr double kBelow_m = 0.28;
  const double load_N = foot_load_N();
  const double reach_m = std::hypot(kAhead_m, kBelow_m);
  const double apex_m = std::sqrt(0.2 * 0.2 - 0.25 * reach_m * reach_m);
  // Unit vector thigh joint -> foot is u = (ahead, -below) / reach; the perpendicular
  // (u_z, -u_x) points back and up, so the knee's x is the midpoint's plus apex * u_z.
  const double knee_x_m = 0.5 * kAhead_m + apex_m * (-kBelow_m / reach_m);
  for (const Leg leg : kAllLegs) {
    const Vector3d target = thigh_joint_at_zero_hip(leg) + Vector3d(kAhead_m, 0.0, -kBelow_m);
    Vector3d q = Vector3d::Zero();
    CHECK(inverse_kinematics(leg, target, q) == IkStatus::Ok);
    DOUBLES_EQUAL(0.0, q(0), 1e-12);
    const Vector3d tau = stance_torque_from_grf(leg, q, Vector3d(0.0, 0.0, load_N));
    DOUBLES_EQUAL(kAhead_m * load_N, tau(1), 1e-9);
    DOUBLES_EQUAL((kAhead_m - knee_x_m) * load_N, tau(2), 1e-9);
    CHECK(tau(1) > 0.0);
  }
}

TEST(StandPose, EveryStandHeightInTheRangeIsReachableWithinTheTorqueLimit) {
  const Vector3d f_grf(0.0, 0.0, foot_load_N());
  for (double height_m = a1::kStandHeightMin_m; height_m <= a1::kStandHeightMax_m + 1e-12;
       height_m += 0.005) {
    for (const Leg leg : kAllLegs) {
      Vector3d q = Vector3d::Zero();
      CHECK(inverse_kinematics(leg, stand_foot_position_body(leg, height_m), q) == IkStatus::Ok);
      CHECK(stance_torque_from_grf(leg, q, f_grf).cwiseAbs().maxCoeff() < a1::kMaxJointTorque_Nm);
    }
  }
}

// ---- Embedded rules ------------------------------------------------------------------------

TEST_GROUP(LegModelMemory){};

TEST(LegModelMemory, NoFunctionTouchesTheHeap) {
  locopush::testing::HeapCounts counts;
  double sink = 0.0;
  {
    locopush::testing::HeapWindow window;
    for (const Leg leg : kAllLegs) {
      const Vector3d q(0.1, 0.8, -1.6);
      const Vector3d p = foot_position_body(leg, q);
      Vector3d q_ik = Vector3d::Zero();
      sink += static_cast<int>(inverse_kinematics(leg, p, q_ik));
      sink += foot_jacobian(leg, q).sum() + foot_position_hip(leg, q).sum();
      sink += stance_torque_from_grf(leg, q, Vector3d(0.0, 0.0, 30.0)).sum();
      sink += clamp_to_limits(q_ik).sum() + (within_limits(q_ik) ? 1.0 : 0.0);
      sink += stand_foot_position_body(leg, 0.3).sum();
    }
    counts = window.counts();
  }
  CHECK(std::isfinite(sink));
  UNSIGNED_LONGS_EQUAL(0, counts.allocations());
}

// ---- the legs' mass ------------------------------------------------------------------------------
// leg_motion's inertia is checked against MuJoCo's (test_mujoco_plant); here its momentum and
// energy must be one quadratic form, and the links' masses must add up to the leg's.

TEST_GROUP(LegMass){};

TEST(LegMass, TheMotionsMomentumAndEnergyAreOneSymmetricPositiveInertia) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> hip(-0.8, 0.8), thigh(-1.0, 4.1), calf(-2.69, -0.92), rate(-8.0, 8.0);
  for (int n = 0; n < 50; ++n) {
    const Leg leg = static_cast<Leg>(n % 4);
    const Vector3d q(hip(rng), thigh(rng), calf(rng)), dq(rate(rng), rate(rng), rate(rng));
    const LegLinks L = leg_links(leg, q);
    Matrix3d M;  // column k: the momentum of a unit rate of joint k
    for (int k = 0; k < 3; ++k) M.col(k) = leg_motion(leg, L, Vector3d::Unit(k)).momentum;
    const LegMotion m = leg_motion(leg, L, dq);
    CHECK_TRUE((m.momentum - M * dq).norm() < 1e-12 * (1.0 + (M * dq).norm()));
    DOUBLES_EQUAL(0.5 * dq.dot(M * dq), m.kinetic_energy_J, 1e-12);
    CHECK_TRUE(M.isApprox(M.transpose(), 1e-12));
    CHECK_TRUE(M.llt().info() == Eigen::Success);  // positive definite
  }
}

TEST(LegMass, TheLinksFirstMomentAndMomentumAreTheirMassesAtTheirPlaces) {
  // A leg at rest: no relative momentum, and its first moment is the leg's mass at the mean
  // of its links' centres (the foot's is the foot itself).
  const Vector3d q(0.1, 0.7, -1.5);
  const LegLinks L = leg_links(Leg::RL, q);
  const LegMotion rest = leg_motion(Leg::RL, L, Vector3d::Zero());
  DOUBLES_EQUAL(0.0, rest.linear_momentum_kgmps.norm(), 0.0);
  Vector3d moment = Vector3d::Zero();
  for (int i = 0; i < LegLinks::kLinks; ++i) moment += a1::kLinkMass_kg[i] * (hip_position_body(Leg::RL) + L.com[i]);
  CHECK_TRUE((rest.first_moment_kgm - moment).norm() < 1e-12);
  CHECK_TRUE((L.com[3] - foot_position_hip(Leg::RL, q)).norm() < 1e-12);
  DOUBLES_EQUAL(a1::kLegMass_kg, a1::kLinkMass_kg[0] + a1::kLinkMass_kg[1] + a1::kLinkMass_kg[2] + a1::kLinkMass_kg[3], 1e-12);
  // Turning only the knee moves only the calf and the foot: their momentum is the foot's
  // velocity J e_calf times the foot's mass plus the calf's share.
  const LegMotion knee = leg_motion(Leg::RL, L, Vector3d(0.0, 0.0, 1.0));
  const Vector3d foot_v = foot_jacobian(Leg::RL, q).col(2);
  const Vector3d calf_v = L.axis[2].cross(L.com[2] - L.origin[2]);
  CHECK_TRUE((knee.linear_momentum_kgmps - (a1::kFootMass_kg * foot_v + a1::kCalfMass_kg * calf_v)).norm() < 1e-12);
}
