// The legs' momentum observer: a leg held against the ground reads the ground's force after a
// first-order lag; a leg that swings as its own dynamics say reads none (which needs the
// velocity terms dT/dq: without them the swinging leg reads a force); bad readings restart it.
// Its model's masses and inertias are checked against MuJoCo's in test_mujoco_plant, and its
// forces against MuJoCo's contacts in test_mujoco_closed_loop.
#include "firmware/estimation/leg_force_observer.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "firmware/model/leg_kinematics.hpp"

using namespace locopush;

namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

Eigen::Vector3d stand_q(int leg) { return {0.05 * (leg % 2 == 0 ? 1.0 : -1.0), 0.8, -1.6}; }

/// The leg's joint-space inertia, column k the momentum of a unit rate of joint k.
Eigen::Matrix3d mass_matrix(model::Leg l, const Eigen::Vector3d& q) {
  Eigen::Matrix3d M;
  for (int k = 0; k < 3; ++k) M.col(k) = model::leg_motion(l, model::leg_links(l, q), Eigen::Vector3d::Unit(k)).momentum;
  return M;
}

}  // namespace

TEST_GROUP(LegForceObserver) {
  estimation::LegForceObserver observer;
  hal::MotorStates joints{};
  void setup() override {
    estimation::LegForceObserverParams p;
    p.gain_per_s = 200.0;
    CHECK_TRUE(observer.configure(p));
  }
  void set_leg(int leg, const Eigen::Vector3d& q, const Eigen::Vector3d& dq, const Eigen::Vector3d& tau) {
    for (int k = 0; k < 3; ++k) {
      joints.joint[3 * leg + k].q = q(k);
      joints.joint[3 * leg + k].dq = dq(k);
      joints.joint[3 * leg + k].tau = tau(k);
    }
  }
};

TEST(LegForceObserver, ALegHeldAgainstTheGroundReadsItsForceAfterAFirstOrderLag) {
  // At rest the motors hold the links up and balance the ground's force: tau = -Q - J^T f.
  const Eigen::Vector3d f[4] = {{10.0, -3.0, 40.0}, {-4.0, 2.0, 35.0}, {6.0, 1.0, 30.0}, {0.0, 0.0, 0.0}};
  for (int leg = 0; leg < 4; ++leg) {
    const model::Leg l = static_cast<model::Leg>(leg);
    const Eigen::Vector3d q = stand_q(leg);
    set_leg(leg, q, Eigen::Vector3d::Zero(),
            -model::leg_gravity_torque(l, q, kGravity) - model::foot_jacobian(l, q).transpose() * f[leg]);
  }
  CHECK_TRUE(observer.update(joints, kGravity, 1e-3));  // the start: its momentum, no force yet
  DOUBLES_EQUAL(0.0, observer.foot_force_body(0).norm(), 0.0);
  for (int n = 1; n <= 5; ++n) CHECK_TRUE(observer.update(joints, kGravity, 1e-3));
  // After n ticks of K dt = 0.2 the residual has 1 - 0.8^n of its way.
  const double share = 1.0 - std::pow(0.8, 5);
  for (int leg = 0; leg < 4; ++leg) CHECK_TRUE((observer.foot_force_body(leg) - share * f[leg]).norm() < 1e-9);
  for (int n = 0; n < 200; ++n) observer.update(joints, kGravity, 1e-3);
  for (int leg = 0; leg < 4; ++leg) CHECK_TRUE((observer.foot_force_body(leg) - f[leg]).norm() < 1e-6);
}

TEST(LegForceObserver, ALegSwingingAsItsDynamicsSayReadsNoGroundForce) {
  // One leg in the air tracking a swing with joint PD (the leg controller's gains), integrated
  // from its Lagrangian, d(M dq)/dt = tau + Q + dT/dq, in 0.1 ms steps; the observer sees it
  // every millisecond, the torque held over each.
  const model::Leg l = model::Leg::FL;
  Eigen::Vector3d q = stand_q(1), dq = Eigen::Vector3d::Zero();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  const auto energy_slope = [&](const Eigen::Vector3d& qq, const Eigen::Vector3d& v) {
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d a = qq, b = qq;
      a(k) += 1e-6;
      b(k) -= 1e-6;
      g(k) = 0.5 * (v.dot(mass_matrix(l, a) * v) - v.dot(mass_matrix(l, b) * v)) / 2e-6;
    }
    return g;
  };
  double largest_speed = 0.0, largest_force = 0.0, largest_static = 0.0;
  for (int tick = 0; tick < 600; ++tick) {
    const double t = 1e-3 * tick;
    const Eigen::Vector3d q_ref = stand_q(1) + Eigen::Vector3d(0.1 * std::sin(9.0 * t), 0.5 * std::sin(12.0 * t),
                                                               0.6 * std::sin(12.0 * t + 1.0));
    const Eigen::Vector3d tau = 40.0 * (q_ref - q) - 1.0 * dq;
    set_leg(1, q, dq, tau);
    CHECK_TRUE(observer.update(joints, kGravity, 1e-3));
    if (tick > 50) largest_force = std::max(largest_force, observer.foot_force_body(1).norm());
    const Eigen::Vector3d statics = model::foot_jacobian(l, q).transpose().partialPivLu().solve(
        tau + model::leg_gravity_torque(l, q, kGravity));
    largest_static = std::max(largest_static, statics.norm());
    for (int s = 0; s < 10; ++s) {
      p += 1e-4 * (tau + model::leg_gravity_torque(l, q, kGravity) + energy_slope(q, dq));
      q += 1e-4 * dq;
      dq = mass_matrix(l, q).partialPivLu().solve(p);
    }
    largest_speed = std::max(largest_speed, dq.norm());
  }
  CHECK_TRUE(largest_speed > 10.0);  // the leg really swings (rad/s)
  // By statics (the balance for massless legs) the PD's torques would read as a ground force:
  CHECK_TRUE(largest_static > 20.0);
  // the observer reads 1.2 N at worst, the millisecond sampling of a leg at 14 rad/s; without
  // the velocity terms dT/dq it read 3.7 N.
  CHECK_TRUE(largest_force < 2.0);
}

TEST(LegForceObserver, ANonFiniteReadingZeroesTheForcesAndRestartsIt) {
  const Eigen::Vector3d q = stand_q(0);
  set_leg(0, q, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, -5.0, 3.0));
  for (int leg = 1; leg < 4; ++leg) set_leg(leg, stand_q(leg), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  for (int n = 0; n < 50; ++n) observer.update(joints, kGravity, 1e-3);
  CHECK_TRUE(observer.foot_force_body(0).norm() > 1.0);
  joints.joint[1].tau = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(observer.update(joints, kGravity, 1e-3));
  CHECK_FALSE(observer.started());
  DOUBLES_EQUAL(0.0, observer.foot_force_body(0).norm(), 0.0);
  joints.joint[1].tau = -5.0;
  CHECK_TRUE(observer.update(joints, kGravity, 1e-3));  // starts again: no force on its first tick
  DOUBLES_EQUAL(0.0, observer.foot_force_body(0).norm(), 0.0);
  CHECK_FALSE(observer.update(joints, Eigen::Vector3d(0.0, std::numeric_limits<double>::infinity(), 0.0), 1e-3));
  CHECK_FALSE(observer.update(joints, kGravity, 0.0));    // no time passed
  CHECK_FALSE(observer.update(joints, kGravity, 0.005));  // K dt = 1: a late tick restarts it
  CHECK_FALSE(observer.started());
}

TEST(LegForceObserver, ParametersThatAreNotAnObserverAreRefused) {
  estimation::LegForceObserverParams p;
  p.gain_per_s = 0.0;
  CHECK_FALSE(observer.configure(p));
  p.gain_per_s = 1000.0;  // K dt = 1 at 1 ms
  CHECK_FALSE(observer.configure(p));
  p.gain_per_s = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(observer.configure(p));
  p.gain_per_s = 200.0;
  p.joint_friction_Nm = -0.1;
  CHECK_FALSE(observer.configure(p));
  p.joint_friction_Nm = 0.2;
  p.friction_rate_radps = 0.0;
  CHECK_FALSE(observer.configure(p));
}
