#include "firmware/loop/box_learning.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "firmware/model/leg_kinematics.hpp"

namespace locopush::loop {

bool BoxLearning::configure(const BoxLearningParams& p, const control::BoxParams& told, double mocap_pos_sigma_m) {
  const BalanceModel& b = p.balance;
  // The observer checks its own gain, friction and rate.
  if (!(std::isfinite(b.robot_mass_kg) && std::isfinite(b.observer_gain_per_s) && b.robot_mass_kg >= 0.0 &&
        b.observer_gain_per_s >= 0.0) ||
      (b.observer_gain_per_s > 0.0 && !(b.robot_mass_kg > 0.0))) {
    return false;
  }
  estimation::BoxParamsEstimatorParams e = p.estimator;
  e.prior_mass_kg = told.mass_kg;
  e.prior_mu = told.mu;
  e.prior_mass_sigma_kg = p.prior_rel_sigma * told.mass_kg;
  e.prior_mu_sigma = p.prior_rel_sigma * told.mu;
  // The central difference's noise (BoxVelocityDifference), 10 ms between mocap samples.
  const double span_s = estimation::kBoxVelocitySpan * 0.01;
  e.velocity_sigma_mps = std::max(e.velocity_sigma_mps, std::sqrt(2.0) * mocap_pos_sigma_m / span_s);
  if (!estimator_.configure(e)) return false;
  if (b.observer_gain_per_s > 0.0) {
    estimation::LegForceObserverParams o;
    o.gain_per_s = b.observer_gain_per_s;
    o.joint_friction_Nm = b.joint_friction_Nm;
    o.friction_rate_radps = b.friction_rate_radps;
    if (!observer_.configure(o)) return false;
  }
  params_ = p;
  observer_.reset();
  last_tick_us_ = -1;
  legs_momentum_valid_ = false;
  velocity_.reset();
  force_N_ = Eigen::Vector2d::Zero();
  return true;
}

void BoxLearning::on_box_sample(const hal::MocapPose& pose, bool jumped) {
  hal::TimeUs t = 0;
  double vx = 0.0, vy = 0.0;
  bool restarted = false;
  if (velocity_.on_position(pose.sample_time_us, pose.position[0], pose.position[1], jumped, t, vx, vy, restarted)) {
    estimator_.on_box_motion(t, vx, vy, restarted, velocity_.span_us());
  }
}

void BoxLearning::on_tick(hal::TimeUs now_us, bool pushing, const hal::MotorStates& joints,
                          const control::GaitScheduler& gait, const estimation::RobotEstimate& robot,
                          const estimation::BoxEstimate& box, const control::HeadOnFace& head, double d_max_m,
                          double robot_mass_kg) {
  // Not held across stance changes: on legs with mass the torques of a leg the gait has just
  // put in stance move that leg, and the trunk takes the reaction (docs/model-notes.md).
  bool valid = false;
  force_N_ = params_.balance.observer_gain_per_s > 0.0
                 ? observed_push_force(now_us, joints, robot, valid)
                 : push_force_on_box(joints, gait, robot, robot_mass_kg, valid);
  // The model is the box's translation: a push near the face's edge spins the box (on a
  // recovery after a yank, 0.8 rad/s at the edge read as a 38 kg box for a 4.5 kg one).
  const bool central = head.known && std::fabs(head.across_m) <= params_.max_offset * d_max_m;
  const bool slow_turn = std::fabs(box.yaw_rate_radps) <= params_.max_yaw_rate_radps;
  const bool fits = pushing && head.on_face && central && slow_turn;
  if (valid) {
    estimator_.on_force(now_us, force_N_.x(), force_N_.y(), fits);
  } else {
    estimator_.on_no_force(now_us, fits);  // a hole: no window reaches across it
  }
}

Eigen::Vector2d BoxLearning::observed_push_force(hal::TimeUs now_us, const hal::MotorStates& joints,
                                                 const estimation::RobotEstimate& robot, bool& valid) {
  const double dt_s = last_tick_us_ >= 0 && now_us > last_tick_us_ ? static_cast<double>(now_us - last_tick_us_) * 1e-6 : 0.0;
  last_tick_us_ = now_us;
  const Eigen::Matrix3d& R = robot.R_world_body;
  const Eigen::Vector3d a_world = robot.accel_world_mps2;
  // The legs ride on an accelerating trunk: in its frame gravity less that acceleration.
  const Eigen::Vector3d g_eff_body = R.transpose() * (Eigen::Vector3d(0.0, 0.0, -model::kGravity_mps2) - a_world);
  const bool was_running = observer_.started();
  valid = robot.imu_valid && observer_.update(joints, g_eff_body, dt_s);
  if (!valid) {
    observer_.reset();  // without the trunk's acceleration the legs' dynamics are unknown
    legs_momentum_valid_ = false;
    return Eigen::Vector2d::Zero();
  }
  // The whole robot's momentum is m v_o + R (omega x S + sum m_i v_i): the trunk origin's
  // velocity, the first mass moment S about it, the links' velocities relative to the trunk.
  Eigen::Vector3d S = model::a1::kTrunkMass_kg *
                      Eigen::Vector3d(model::a1::kTrunkCom.x_m, model::a1::kTrunkCom.y_m, model::a1::kTrunkCom.z_m);
  Eigen::Vector3d relative = Eigen::Vector3d::Zero();
  Eigen::Vector3d ground_body = Eigen::Vector3d::Zero();
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    S += observer_.motion(leg).first_moment_kgm;
    relative += observer_.motion(leg).linear_momentum_kgmps;
    ground_body += observer_.foot_force_body(leg);
  }
  const Eigen::Vector2d legs = (R * (robot.omega_body_radps.cross(S) + relative)).head<2>();
  // The first tick after a (re)start has no force yet, nor a momentum to difference.
  const bool rate_known = was_running && legs_momentum_valid_;
  const Eigen::Vector2d legs_rate = rate_known ? Eigen::Vector2d((legs - legs_momentum_) / dt_s) : Eigen::Vector2d::Zero();
  legs_momentum_ = legs;
  legs_momentum_valid_ = std::isfinite(legs.x()) && std::isfinite(legs.y());
  const Eigen::Vector2d f = (R * ground_body - params_.balance.robot_mass_kg * a_world).head<2>() - legs_rate;
  valid = rate_known && std::isfinite(f.x()) && std::isfinite(f.y());
  return valid ? f : Eigen::Vector2d::Zero();
}

Eigen::Vector2d push_force_on_box(const hal::MotorStates& joints, const control::GaitScheduler& gait,
                                  const estimation::RobotEstimate& robot, double robot_mass_kg, bool& valid) {
  Eigen::Vector3d grf_body = Eigen::Vector3d::Zero();
  valid = robot.imu_valid;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (!gait.in_stance(leg)) continue;
    const hal::JointState* j = &joints.joint[hal::kJointsPerLeg * leg];
    const Eigen::Vector3d q(j[0].q, j[1].q, j[2].q);
    const Eigen::Vector3d tau(j[0].tau, j[1].tau, j[2].tau);
    const Eigen::Matrix3d J = model::foot_jacobian(static_cast<model::Leg>(leg), q);
    // tau = J^T f_foot with f_foot the force the foot exerts on the ground = -grf.
    Eigen::Vector3d f_foot;
    if (!model::foot_force_from_joint_torque(J, tau, 1e-6, f_foot)) {
      valid = false;
      continue;
    }
    grf_body -= f_foot;
  }
  const Eigen::Vector3d f = robot.R_world_body * grf_body - robot_mass_kg * robot.accel_world_mps2;
  if (!valid || !std::isfinite(f.x()) || !std::isfinite(f.y())) {
    valid = false;
    return Eigen::Vector2d::Zero();
  }
  return f.head<2>();
}

}  // namespace locopush::loop
