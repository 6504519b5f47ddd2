#include "firmware/control/leg_control.hpp"
#include "firmware/control/swing.hpp"
#include "firmware/model/leg_kinematics.hpp"
#include "hal/interfaces.hpp"

#include <CppUTest/TestHarness.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

using namespace locopush::control;
using Eigen::Matrix3d;
using Eigen::Vector3d;
namespace model = locopush::model;
namespace hal = locopush::hal;

TEST_GROUP(SwingTrajectory) {
  SwingTrajectory sw;
  void setup() override {
    sw.start_m = Vector3d(0.1, -0.2, 0.02);
    sw.end_m = Vector3d(0.25, -0.15, 0.04);
    sw.apex_m = 0.07;
    sw.duration_s = 0.15;
  }
};

TEST(SwingTrajectory, StartsAndEndsAtRestOnItsEndPoints) {
  Vector3d p, v;
  sw.sample(0.0, p, v);
  DOUBLES_EQUAL(0.0, (p - sw.start_m).norm(), 1e-12);
  DOUBLES_EQUAL(0.0, v.norm(), 1e-12);
  sw.sample(1.0, p, v);
  DOUBLES_EQUAL(0.0, (p - sw.end_m).norm(), 1e-12);
  DOUBLES_EQUAL(0.0, v.norm(), 1e-12);
}

TEST(SwingTrajectory, ReachesTheApexAboveTheHigherEndAtMidSwing) {
  Vector3d p, v;
  sw.sample(0.5, p, v);
  DOUBLES_EQUAL(0.04 + 0.07, p.z(), 1e-12);
  DOUBLES_EQUAL(0.0, v.z(), 1e-12);
  double highest = 0.0;
  for (int i = 0; i <= 100; ++i) {
    sw.sample(i / 100.0, p, v);
    highest = std::max(highest, p.z());
  }
  DOUBLES_EQUAL(0.11, highest, 1e-12);
}

TEST(SwingTrajectory, VelocityIsTheTimeDerivativeOfPosition) {
  const double h = 1e-6;
  for (double s = 0.05; s < 1.0; s += 0.1) {
    Vector3d p0, p1, v, unused;
    sw.sample(s - h, p0, unused);
    sw.sample(s + h, p1, unused);
    sw.sample(s, unused, v);
    const Vector3d fd = (p1 - p0) / (2 * h * sw.duration_s);
    CHECK_TRUE((fd - v).norm() < 1e-5);
  }
}

TEST_GROUP(Foothold) {
  FootholdParams params;
  Vector3d base{1.0, 2.0, 0.3};
  Vector3d hip{1.1805, 1.953, 0.3};  // FR hip of an unrotated trunk
};

TEST(Foothold, LandsUnderTheHipWhenStandingStill) {
  const Vector3d f = raibert_foothold(hip, base, 0.0, Vector3d::Zero(), Vector3d::Zero(), 0.0,
                                      0.1, 0.15, 0.02, params);
  DOUBLES_EQUAL(hip.x(), f.x(), 1e-12);
  DOUBLES_EQUAL(hip.y(), f.y(), 1e-12);
  DOUBLES_EQUAL(0.02, f.z(), 1e-12);
}

TEST(Foothold, StepsAheadOfTheMovingHipByHalfAStance) {
  const Vector3d v(0.4, 0.0, 0.0);
  const Vector3d f = raibert_foothold(hip, base, 0.0, v, v, 0.0, 0.1, 0.15, 0.02, params);
  // hip travels 0.04 m before touch-down, then half a stance ahead: 0.4 * 0.075 = 0.03 m.
  DOUBLES_EQUAL(hip.x() + 0.04 + 0.03, f.x(), 1e-12);
  DOUBLES_EQUAL(hip.y(), f.y(), 1e-12);
}

TEST(Foothold, StepsFurtherWhenFasterThanWanted) {
  const Vector3d v(0.4, 0.0, 0.0);
  const Vector3d on = raibert_foothold(hip, base, 0.0, v, v, 0.0, 0.1, 0.15, 0.02, params);
  const Vector3d fast = raibert_foothold(hip, base, 0.0, v, Vector3d(0.2, 0, 0), 0.0, 0.1, 0.15, 0.02, params);
  DOUBLES_EQUAL(params.k_velocity * 0.2, fast.x() - on.x(), 1e-12);
}

TEST(Foothold, ClampsTheOffsetInTheTrunkYawFrame) {
  const double yaw = 0.7;
  const Vector3d v(30.0 * std::cos(yaw), 30.0 * std::sin(yaw), 0.0);  // absurdly fast
  const Vector3d f = raibert_foothold(hip, base, yaw, v, v, 0.0, 0.0, 0.15, 0.02, params);
  const Vector3d off = f - hip;
  const double along = std::cos(yaw) * off.x() + std::sin(yaw) * off.y();
  const double across = -std::sin(yaw) * off.x() + std::cos(yaw) * off.y();
  DOUBLES_EQUAL(params.max_offset_x_m, along, 1e-9);
  DOUBLES_EQUAL(0.0, across, 1e-9);
}

namespace {

// A trunk pitched and yawed, joints at a stand pose, a trot phase with FR/RL in stance.
struct Scene {
  LegControlInput in;
  Scene() {
    in.R_world_body = (Eigen::AngleAxisd(0.4, Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(0.05, Vector3d::UnitY()))
                          .toRotationMatrix();
    in.yaw_rad = 0.4;
    in.position_m = Vector3d(0.5, 0.2, 0.3);
    for (int leg = 0; leg < 4; ++leg) {
      const model::Leg l = static_cast<model::Leg>(leg);
      Vector3d q(0.0, 0.8, -1.6);
      CHECK(model::inverse_kinematics(l, model::stand_foot_position_body(l, 0.3), q) ==
            model::IkStatus::Ok);
      for (int j = 0; j < 3; ++j) in.joints.joint[3 * leg + j].q = q(j);
      const bool stance = (leg == 0 || leg == 3);
      in.phase[leg].stance = stance;
      in.phase[leg].progress = 0.3;
      in.phase[leg].swing_time_s = 0.15;
      in.phase[leg].stance_time_s = 0.15;
      in.phase[leg].remaining_s = 0.105;
      in.grf_world_N[leg] = stance ? Vector3d(8.0, -3.0, 60.0) : Vector3d::Zero();
    }
  }
  Vector3d q(int leg) const {
    return {in.joints.joint[3 * leg].q, in.joints.joint[3 * leg + 1].q, in.joints.joint[3 * leg + 2].q};
  }
};

Vector3d tau_of(const hal::MotorCommands& c, int leg) {
  return {c.joint[3 * leg].tau_ff, c.joint[3 * leg + 1].tau_ff, c.joint[3 * leg + 2].tau_ff};
}

}  // namespace

TEST_GROUP(LegController) {
  LegController ctl;
  Scene scene;
  hal::MotorCommands out;
};

TEST(LegController, StanceTorquesDeliverTheWantedGroundForceByVirtualWork) {
  CHECK(ctl.compute(scene.in, out) == LegControlStatus::Ok);
  for (int leg : {0, 3}) {
    const model::Leg l = static_cast<model::Leg>(leg);
    const Vector3d tau = tau_of(out, leg);
    // For any joint motion dq the motors' work equals the work of the foot pushing on the
    // ground with -f (body frame): tau . dq == (-R^T f) . (J dq).
    const Vector3d f_push_body = -scene.in.R_world_body.transpose() * scene.in.grf_world_N[leg];
    for (const Vector3d& dq : {Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0.3, -0.2, 0.7)}) {
      const Vector3d dp = model::foot_jacobian(l, scene.q(leg)) * dq;
      DOUBLES_EQUAL(f_push_body.dot(dp), tau.dot(dq), 1e-9);
    }
    CHECK_TRUE(tau.norm() > 1.0);  // 60 N of support needs real torque
  }
}

TEST(LegController, SwingFootLiftsTowardsItsPathAndStartsWhereItLeftTheGround) {
  // Lift-off this tick: the path starts at the foot, progress 0.3 is already above it.
  CHECK(ctl.compute(scene.in, out) == LegControlStatus::Ok);
  const LegDebug& d = ctl.debug(1);
  CHECK_TRUE(d.foot_des_world_m.z() > d.foot_world_m.z() + 0.01);
  // The swing torque pushes the foot up: its virtual work along +z (body) is positive.
  const model::Leg l = model::Leg::FL;
  const Matrix3d J = model::foot_jacobian(l, scene.q(1));
  const Vector3d up_body = scene.in.R_world_body.transpose() * Vector3d::UnitZ();
  const Vector3d dq_up = J.lu().solve(up_body);
  CHECK_TRUE(tau_of(out, 1).dot(dq_up) > 0.0);
  // Joint-space target is the IK of the desired foot (finite, inside the limits).
  Vector3d q_cmd(out.joint[3].q, out.joint[4].q, out.joint[5].q);
  CHECK_TRUE(model::within_limits(q_cmd));
}

TEST(LegController, SwingTorqueVanishesOnThePath) {
  ctl.compute(scene.in, out);  // records lift-off
  // Put the FL foot exactly where the path wants it by IK, moving with the path.
  const LegDebug d = ctl.debug(1);
  const Vector3d p_des_b = scene.in.R_world_body.transpose() * (d.foot_des_world_m - scene.in.position_m);
  Vector3d q(0, 0.8, -1.6);
  CHECK(model::inverse_kinematics(model::Leg::FL, p_des_b, q) == model::IkStatus::Ok);
  for (int j = 0; j < 3; ++j) scene.in.joints.joint[3 + j].q = q(j);
  ctl.compute(scene.in, out);  // its dq target is J(q)^-1 of the path's relative velocity
  CHECK_TRUE(tau_of(out, 1).norm() > 1e-3);  // the foot is on the path but not moving with it
  for (int j = 0; j < 3; ++j) scene.in.joints.joint[3 + j].dq = out.joint[3 + j].dq;
  ctl.compute(scene.in, out);
  CHECK_TRUE(tau_of(out, 1).norm() < 1e-6);
}

TEST(LegController, EveryCommandIsValidForTheBus) {
  const hal::JointLimits limits = hal::a1_joint_limits();
  scene.in.grf_world_N[0] = Vector3d(500.0, 500.0, 5000.0);  // demands beyond the motors
  ctl.compute(scene.in, out);
  CHECK_TRUE(hal::commands_are_valid(out, limits));
  for (int j = 0; j < 12; ++j) CHECK_TRUE(std::fabs(out.joint[j].tau_ff) <= 33.5);
}

TEST(LegController, NaNInputGivesBadInputAndADampingSet) {
  scene.in.grf_world_N[3].y() = std::numeric_limits<double>::quiet_NaN();
  CHECK(ctl.compute(scene.in, out) == LegControlStatus::BadInput);
  CHECK_TRUE(hal::commands_are_valid(out, hal::a1_joint_limits()));
  for (int j = 0; j < 12; ++j) {
    DOUBLES_EQUAL(0.0, out.joint[j].tau_ff, 0.0);
    DOUBLES_EQUAL(0.0, out.joint[j].kp, 0.0);
    CHECK_TRUE(out.joint[j].kd > 0.0);
  }
}

TEST(LegController, SafeCommandReplacesNonFiniteFieldsAndClamps) {
  hal::JointCommand c;
  c.q = std::numeric_limits<double>::quiet_NaN();
  c.dq = 100.0;
  c.kp = -3.0;
  c.kd = std::numeric_limits<double>::infinity();
  c.tau_ff = -80.0;
  make_command_safe(c, 2, -1.2, 33.5);
  DOUBLES_EQUAL(-1.2, c.q, 0.0);
  DOUBLES_EQUAL(21.0, c.dq, 0.0);
  DOUBLES_EQUAL(0.0, c.kp, 0.0);
  DOUBLES_EQUAL(0.0, c.kd, 0.0);
  DOUBLES_EQUAL(-33.5, c.tau_ff, 0.0);
  CHECK_TRUE(hal::command_is_valid(c, hal::a1_joint_limits(), 2));
}
