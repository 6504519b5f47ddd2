#include "test/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace locopush::sim {

namespace {

constexpr TimeUs kMaxStepUs = 500;          ///< SPEC section 7: fixed step of at most 0.5 ms
constexpr double kUsPerS = 1.0e6;
/// A stance leg whose Jacobian determinant falls below this is treated as out of reach.
constexpr double kSingularJacobianDet_m3 = 1.0e-7;
/// A stance foot lifts off when the leg pulls up on the ground harder than this; between it
/// and zero the foot stays pinned and carries nothing (rounding at an unloaded contact).
constexpr double kLiftoffTension_N = 1.0e-3;
/// A swing foot found this far inside the ground is pinned even if it is not moving down.
constexpr double kTouchdownSlop_m = 1.0e-3;
/// Mocap ring slots beyond latency / period per body (the sample in flight, one being taken).
constexpr int kMocapQueueSpareSamples = 3;

double clamp(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

bool finite_command(const hal::JointCommand& c) {
  return std::isfinite(c.q) && std::isfinite(c.dq) && std::isfinite(c.kp) &&
         std::isfinite(c.kd) && std::isfinite(c.tau_ff);
}

bool in_window(TimeUs t, TimeUs from, TimeUs until) { return from >= 0 && t >= from && t < until; }

/// Unit quaternion of a body-frame rotation vector (axis * angle).
Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& rv) {
  const double angle = rv.norm();
  // sin(angle / 2) / angle -> 1/2 as angle -> 0 (second-order series below 1e-6 rad).
  const double half_sinc = angle > 1.0e-6 ? std::sin(0.5 * angle) / angle : 0.5 - angle * angle / 48.0;
  const Eigen::Vector3d v = half_sinc * rv;
  return Eigen::Quaterniond(std::cos(0.5 * angle), v.x(), v.y(), v.z());
}

constexpr int kSlipSolveMaxIterations = 60;
constexpr double kSlipSolveTolerance = 1e-12;  ///< on the relative change of the slip speed

/// The tangential velocity v of a sliding foot: solves  M v + lambda v / |v| = g  for a
/// symmetric positive definite M (the resistance to sliding), lambda = mu N >= 0 and a demand
/// |g| > lambda. Writing v = s u with |u| = 1: u = (s M + lambda I)^-1 g, and the speed s is
/// the root of |u(s)| = 1, decreasing in s, bracketed by (0, (|g| - lambda) / m_min] with
/// m_min <= the smallest eigenvalue of M. Safeguarded Newton.
Eigen::Vector2d quasi_static_slip_velocity(const Eigen::Matrix2d& M, double lambda,
                                          const Eigen::Vector2d& g) {
  const double trace = M.trace();
  const double det = M.determinant();
  const double m_min = 0.5 * trace - std::sqrt(std::max(0.0, 0.25 * trace * trace - det));
  if (lambda <= 0.0) return M.inverse() * g;  // M is positive definite
  double lo = 0.0;
  double hi = (g.norm() - lambda) / m_min;
  double sp = 0.5 * hi;
  Eigen::Vector2d u = g / lambda;
  for (int it = 0; it < kSlipSolveMaxIterations; ++it) {
    const Eigen::Matrix2d a_inv = (sp * M + lambda * Eigen::Matrix2d::Identity()).inverse();
    u = a_inv * g;
    const double excess = u.squaredNorm() - 1.0;    // > 0: sp too small
    const double slope = -2.0 * u.dot(a_inv * (M * u));  // d|u|^2/ds < 0
    if (excess > 0.0) lo = sp; else hi = sp;
    double next = slope < 0.0 ? sp - excess / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool converged = std::abs(next - sp) <= kSlipSolveTolerance * hi;
    sp = next;
    if (converged) break;
  }
  return sp * u / u.norm();
}

Eigen::Quaterniond yaw_quaternion(double yaw) {
  return Eigen::Quaterniond(std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw));
}

}  // namespace

const char* config_error(const PlantConfig& c) {
  if (c.step_us <= 0 || c.step_us > kMaxStepUs) return "step_us must be in (0, 500]";
  if (c.joints.period_us <= 0 || c.joints.period_us % c.step_us != 0)
    return "joints.period_us must be a positive multiple of step_us";
  if (c.imu.period_us <= 0 || c.imu.period_us % c.step_us != 0)
    return "imu.period_us must be a positive multiple of step_us";
  if (c.mocap.period_us <= 0 || c.mocap.period_us % c.step_us != 0)
    return "mocap.period_us must be a positive multiple of step_us";
  if (c.mocap.latency_us < 0) return "mocap.latency_us must be >= 0";
  if (!(c.gravity_mps2 >= 0.0)) return "gravity_mps2 must be >= 0";
  if (!(c.trunk.mass_kg > 0.0) || !(c.trunk.inertia_kgm2.minCoeff() > 0.0))
    return "trunk mass and inertia must be > 0";
  if (!(c.box.mass_kg > 0.0) || !(c.box.depth_a_m > 0.0) || !(c.box.width_b_m > 0.0) ||
      !(c.box.height_m > 0.0))
    return "box mass and size must be > 0";
  if (!(c.box.mu >= 0.0) || !(c.ground.mu >= 0.0) || !(c.head.mu >= 0.0))
    return "friction coefficients must be >= 0";
  if (!(c.head.radius_m > 0.0) || !(c.head.stiffness_Npm >= 0.0) ||
      !(c.head.damping_Nspm >= 0.0) || !(c.head.stick_speed_mps > 0.0))
    return "head radius and stick speed must be > 0, stiffness and damping >= 0";
  if (!(c.ground.slip_damping_Nspm > 0.0)) return "ground.slip_damping_Nspm must be > 0";
  if (!(c.motors.swing_inertia_kgm2 > 0.0) || !(c.motors.swing_damping_Nms >= 0.0) ||
      !(c.motors.tau_max_Nm > 0.0) || !(c.motors.dq_max_radps > 0.0))
    return "motor parameters must be > 0";
  if (!(c.legs.thigh_m > 0.0) || !(c.legs.calf_m > 0.0) || !(c.legs.abduction_m >= 0.0))
    return "leg lengths must be > 0";
  const double reach = c.legs.thigh_m + c.legs.calf_m;
  const double foot_drop = c.initial.stand_height_m - c.legs.foot_radius_m;
  if (!(foot_drop > 0.0) || !(foot_drop < reach * std::cos(0.5 * c.ground.min_knee_bend_rad)))
    return "initial.stand_height_m is out of the legs' reach";
  for (const Obstacle& o : c.obstacles) {
    if (!(o.half_x_m >= 0.0) || !(o.half_y_m >= 0.0)) return "obstacle half sizes must be >= 0";
  }
  if (c.imu.stall_from_us >= 0 && c.imu.stall_until_us < c.imu.stall_from_us)
    return "imu stall window ends before it starts";
  if (c.mocap.blackout_from_us >= 0 && c.mocap.blackout_until_us < c.mocap.blackout_from_us)
    return "mocap blackout window ends before it starts";
  return nullptr;
}

Plant::Plant(const PlantConfig& config)
    : config_(config), knee_limit_(config.ground.min_knee_bend_rad) {
  if (const char* why = config_error(config_)) throw std::invalid_argument(why);
  dt_s_ = static_cast<double>(config_.step_us) / kUsPerS;
  inertia_ = config_.trunk.inertia_kgm2;
  inertia_inv_ = inertia_.cwiseInverse();
  const int per_body = static_cast<int>(config_.mocap.latency_us / config_.mocap.period_us) +
                       kMocapQueueSpareSamples;
  mocap_queue_.resize(static_cast<std::size_t>(hal::kNumMocapBodies * per_body));
  reset();
}

// ---------------------------------------------------------------------------------------
// State setup

void Plant::reset() {
  const InitialState& init = config_.initial;
  now_us_ = 0;
  rng_.seed(config_.noise_seed);
  unit_normal_.reset();

  trunk_ = TrunkState{};
  trunk_.position_w = Eigen::Vector3d(init.x_m, init.y_m, init.stand_height_m);
  trunk_.orientation = yaw_quaternion(init.yaw_rad);
  const Eigen::Matrix3d R = trunk_.orientation.toRotationMatrix();

  // Feet under the hips (hip angle 0), sphere resting on the ground.
  const double foot_drop = init.stand_height_m - config_.legs.foot_radius_m;
  for (int leg = 0; leg < kLegs; ++leg) {
    LegState& L = legs_[leg];
    L = LegState{};
    const Eigen::Vector3d foot_b =
        hip_position_body(config_.legs, leg) +
        Eigen::Vector3d(0.0, leg_side_sign(leg) * config_.legs.abduction_m, -foot_drop);
    L.foot_w = trunk_.position_w + R * foot_b;
    L.foot_w.z() = config_.legs.foot_radius_m;
    L.mode = FootMode::Stick;
    pin_leg_kinematics(leg, R);  // reachable: config_error() checked the stand height
    for (int j = 0; j < kLegJoints; ++j) stand_q_[kLegJoints * leg + j] = L.q(j);
  }

  box_ = BoxState{};
  const Eigen::Vector2d e1(std::cos(init.yaw_rad), std::sin(init.yaw_rad));
  const Eigen::Vector2d e2(-e1.y(), e1.x());
  const Eigen::Vector3d& head = config_.head.offset_body_m;
  const double ahead = head.x() + config_.head.radius_m + init.box_gap_m +
                       0.5 * config_.box.depth_a_m;
  const Eigen::Vector2d box_xy = trunk_.position_w.head<2>() + ahead * e1 + head.y() * e2;
  box_.x_m = box_xy.x();
  box_.y_m = box_xy.y();
  box_.yaw_rad = init.yaw_rad;

  commands_ = stand_hold_commands(init.hold_kp, init.hold_kd);
  trunk_ext_force_w_.setZero();
  trunk_ext_torque_w_.setZero();
  box_ext_force_w_.setZero();
  box_ext_torque_Nm_ = 0.0;
  yank_done_ = false;
  truth_ = PlantTruth{};
  truth_.specific_force_b = Eigen::Vector3d(0.0, 0.0, config_.gravity_mps2);

  joint_sample_ = hal::MotorStates{};
  joint_sample_new_ = false;
  imu_sample_ = hal::ImuSample{};
  imu_sample_new_ = false;
  imu_nan_done_ = false;
  next_mocap_us_ = 0;
  mocap_head_ = 0;
  mocap_count_ = 0;

  update_reports();
  sample_sensors();
}

void Plant::stand_pose(double q_rad[hal::kNumJoints]) const {
  for (int j = 0; j < hal::kNumJoints; ++j) q_rad[j] = stand_q_[j];
}

hal::MotorCommands Plant::stand_hold_commands(double kp, double kd) const {
  hal::MotorCommands c;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    c.joint[j].q = stand_q_[j];
    c.joint[j].dq = 0.0;
    c.joint[j].kp = kp;
    c.joint[j].kd = kd;
    c.joint[j].tau_ff = 0.0;
  }
  return c;
}

void Plant::set_motor_commands(const hal::MotorCommands& commands) {
  for (int j = 0; j < hal::kNumJoints; ++j) {
    if (finite_command(commands.joint[j])) {
      commands_.joint[j] = commands.joint[j];
    } else {
      commands_.joint[j] = hal::JointCommand{};  // limp: zero gains, zero torque
      ++truth_.rejected_commands;
    }
  }
}

void Plant::set_trunk_state(const TrunkState& s) {
  trunk_ = s;
  const double n = trunk_.orientation.norm();
  trunk_.orientation = n > 0.0 ? Eigen::Quaterniond(trunk_.orientation.coeffs() / n)
                               : Eigen::Quaterniond::Identity();
  const Eigen::Matrix3d R = trunk_.orientation.toRotationMatrix();
  for (int leg = 0; leg < kLegs; ++leg) {
    LegState& L = legs_[leg];
    L.mode = FootMode::Swing;
    L.slip_velocity_w.setZero();
    L.dq.setZero();
    foot_kinematics_body(config_.legs, leg, L.q, L.foot_b, L.jacobian);
    L.jacobian_inverse_valid = false;
    L.foot_w = trunk_.position_w + R * L.foot_b;
  }
  update_reports();
}

void Plant::set_box_state(const BoxState& s) {
  box_ = s;
  update_reports();
}

void Plant::set_trunk_external_wrench(const Eigen::Vector3d& force_w,
                                      const Eigen::Vector3d& torque_w) {
  trunk_ext_force_w_ = force_w;
  trunk_ext_torque_w_ = torque_w;
}

void Plant::set_box_external_wrench(const Eigen::Vector2d& force_w, double torque_Nm) {
  box_ext_force_w_ = force_w;
  box_ext_torque_Nm_ = torque_Nm;
}

void Plant::yank_box(double dx_m, double dy_m) {
  box_.x_m += dx_m;
  box_.y_m += dy_m;
  update_reports();
}

// ---------------------------------------------------------------------------------------
// The step

void Plant::run_until(TimeUs t_us) {
  while (now_us_ < t_us) step();
}

void Plant::step() {
  if (!yank_done_ && config_.yank.at_us >= 0 && now_us_ >= config_.yank.at_us) {
    yank_done_ = true;
    yank_box(config_.yank.dx_m, config_.yank.dy_m);
  }

  const Eigen::Matrix3d R = trunk_.orientation.toRotationMatrix();
  const Eigen::Vector3d weight_w(0.0, 0.0, -config_.trunk.mass_kg * config_.gravity_mps2);
  Eigen::Vector3d force_w = trunk_ext_force_w_;             // all but gravity
  Eigen::Vector3d torque_b = R.transpose() * trunk_ext_torque_w_;

  for (int leg = 0; leg < kLegs; ++leg) leg_forces(leg, R, force_w, torque_b);

  Eigen::Vector2d box_force_w = box_ext_force_w_;
  double box_torque_Nm = box_ext_torque_Nm_;
  head_contact(R, force_w, torque_b, box_force_w, box_torque_Nm);

  // Ground under the trunk: only reached after a fall; keeps the state finite and bounded.
  const double belly_depth = config_.trunk.belly_height_m - trunk_.position_w.z();
  if (belly_depth > 0.0) {
    const GroundParams& g = config_.ground;
    const Eigen::Vector3d& v = trunk_.velocity_w;
    force_w.z() += std::max(0.0, g.belly_stiffness_Npm * belly_depth - g.belly_damping_Nspm * v.z());
    force_w.x() -= g.belly_drag_Nspm * v.x();
    force_w.y() -= g.belly_drag_Nspm * v.y();
  }

  integrate_trunk(force_w + weight_w, torque_b);
  const Eigen::Matrix3d R_next = trunk_.orientation.toRotationMatrix();
  truth_.specific_force_b = R_next.transpose() * (force_w / config_.trunk.mass_kg);
  truth_.box_friction =
      step_box(config_.box, config_.gravity_mps2, box_force_w, box_torque_Nm, dt_s_, box_);

  now_us_ += config_.step_us;
  update_leg_kinematics(R_next);
  bool over_speed = false;
  for (const LegState& L : legs_) {
    over_speed = over_speed || L.dq.cwiseAbs().maxCoeff() > config_.motors.dq_max_radps;
  }
  if (over_speed) ++truth_.speed_over_limit_steps;
  update_reports(R_next);
  sample_sensors();
}

double Plant::motor_torque(int joint, double q, double dq) const {
  const hal::JointCommand& c = commands_.joint[joint];
  const double tau = c.kp * (c.q - q) + c.kd * (c.dq - dq) + c.tau_ff;
  const double limit = config_.motors.tau_max_Nm;
  return clamp(tau, -limit, limit);
}

void Plant::count_saturation(double tau) {
  if (std::abs(tau) >= config_.motors.tau_max_Nm) ++truth_.torque_saturations;
}

double Plant::held_normal_force(int leg, const Eigen::Matrix3d& R) const {
  const LegState& L = legs_[leg];
  Eigen::Vector3d tau;
  for (int j = 0; j < kLegJoints; ++j) tau(j) = motor_torque(kLegJoints * leg + j, L.q(j), L.dq_held(j));
  Eigen::Matrix3d jt_inv;
  return jacobian_inverse_t(L, jt_inv) ? -(R * (jt_inv * tau)).z() : 0.0;
}

bool Plant::jacobian_inverse_t(const LegState& L, Eigen::Matrix3d& jt_inv) const {
  if (L.jacobian_inverse_valid) {
    jt_inv = L.jacobian_inverse_t;
    return true;
  }
  bool invertible = false;
  L.jacobian.transpose().computeInverseWithCheck(jt_inv, invertible, kSingularJacobianDet_m3);
  return invertible;
}

// A stance leg is massless and quasi-static: the motor torques tau balance the ground force,
// tau = J^T G with G the force the foot applies on the ground (body frame), so the ground
// pushes the robot with -G, at the foot.
void Plant::leg_forces(int leg, const Eigen::Matrix3d& R, Eigen::Vector3d& force_w,
                       Eigen::Vector3d& torque_b) {
  LegState& L = legs_[leg];
  FootTruth& foot = truth_.feet[leg];
  foot.force_w.setZero();
  L.slip_velocity_w.setZero();

  if (L.mode == FootMode::Swing) {
    // Joints as stiff virtual rotors following the commands; nothing reaches the trunk.
    const MotorParams& m = config_.motors;
    for (int j = 0; j < kLegJoints; ++j) {
      L.tau(j) = motor_torque(kLegJoints * leg + j, L.q(j), L.dq(j));
      count_saturation(L.tau(j));
      const double ddq = (L.tau(j) - m.swing_damping_Nms * L.dq(j)) / m.swing_inertia_kgm2;
      L.dq(j) = clamp(L.dq(j) + dt_s_ * ddq, -m.dq_max_radps, m.dq_max_radps);
      L.q(j) += dt_s_ * L.dq(j);
      if (L.q(j) < m.q_min_rad[j]) {
        L.q(j) = m.q_min_rad[j];
        L.dq(j) = std::max(0.0, L.dq(j));
      } else if (L.q(j) > m.q_max_rad[j]) {
        L.q(j) = m.q_max_rad[j];
        L.dq(j) = std::min(0.0, L.dq(j));
      }
    }
    return;
  }

  // Torques with the foot held still (joint rates from the trunk's twist alone).
  double kd_active[kLegJoints];  // kd of the joints whose torque is not saturated
  for (int j = 0; j < kLegJoints; ++j) {
    const int k = kLegJoints * leg + j;
    L.tau(j) = motor_torque(k, L.q(j), L.dq_held(j));
    count_saturation(L.tau(j));
    const bool saturated = std::abs(L.tau(j)) >= config_.motors.tau_max_Nm;
    kd_active[j] = saturated ? 0.0 : std::max(0.0, commands_.joint[k].kd);
  }
  Eigen::Matrix3d jt_inv;
  const bool invertible = jacobian_inverse_t(L, jt_inv);
  Eigen::Vector3d push_w = Eigen::Vector3d::Zero();  // G in the world frame
  if (invertible) push_w = R * (jt_inv * L.tau);
  const double normal = -push_w.z();  // the ground's normal reaction on the robot

  if (!invertible || normal < -kLiftoffTension_N) {
    // The leg would pull on the ground: the foot lifts off and swings from where it is.
    L.mode = FootMode::Swing;
    for (int j = 0; j < kLegJoints; ++j) {
      L.dq(j) = clamp(L.dq(j), -config_.motors.dq_max_radps, config_.motors.dq_max_radps);
    }
    foot.out_of_reach = !invertible;
    ++foot.liftoffs;
    return;
  }
  if (normal <= 0.0) {  // unloaded: stays pinned, carries nothing
    L.mode = FootMode::Stick;
    return;
  }

  Eigen::Vector3d reaction_w = -push_w;
  const Eigen::Vector2d demand = push_w.head<2>();  // tangential push on the ground
  const double limit = config_.ground.mu * normal;
  if (demand.norm() <= limit) {
    L.mode = FootMode::Stick;
  } else {
    // Slip. The massless foot slides at the velocity v at which the leg's own damping (the
    // unsaturated joints' kd seen at the foot, D = R J^-T Kd J^-1 R^T) plus a small slip
    // viscosity c takes up the excess: demand - (D_tt + c) v = mu N v / |v|. The ground's
    // tangential reaction is then on the cone's edge, -mu N v / |v|.
    Eigen::Matrix3d kd_j_inv = jt_inv.transpose();  // J^-1
    for (int j = 0; j < kLegJoints; ++j) kd_j_inv.row(j) *= kd_active[j];
    const Eigen::Matrix3d damping_w = R * jt_inv * kd_j_inv * R.transpose();
    const Eigen::Matrix2d resistance =
        damping_w.topLeftCorner<2, 2>() +
        config_.ground.slip_damping_Nspm * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d v = quasi_static_slip_velocity(resistance, limit, demand);
    const double speed = v.norm();
    const Eigen::Vector2d dir = speed > 0.0 ? Eigen::Vector2d(v / speed) : demand.normalized();
    L.slip_velocity_w = Eigen::Vector3d(v.x(), v.y(), 0.0);
    reaction_w.x() = -limit * dir.x();
    reaction_w.y() = -limit * dir.y();
    // The torques the motors actually give while the foot slides (their kd sees it).
    L.tau -= kd_j_inv * (R.transpose() * L.slip_velocity_w);
    const double tau_max = config_.motors.tau_max_Nm;
    for (int j = 0; j < kLegJoints; ++j) L.tau(j) = clamp(L.tau(j), -tau_max, tau_max);
    L.mode = FootMode::Slip;
    ++foot.slip_steps;
  }
  foot.force_w = reaction_w;
  force_w += reaction_w;
  torque_b += L.foot_b.cross(R.transpose() * reaction_w);
}

// Head sphere against the box, in the horizontal plane at the head's height: a spring-damper
// along the contact normal that only pushes, and regularised Coulomb friction along the face.
void Plant::head_contact(const Eigen::Matrix3d& R, Eigen::Vector3d& force_w,
                         Eigen::Vector3d& torque_b, Eigen::Vector2d& box_force_w,
                         double& box_torque_Nm) {
  const HeadParams& hp = config_.head;
  HeadContactTruth& H = truth_.head;
  H = HeadContactTruth{};
  const Eigen::Vector3d head_arm_w = R * hp.offset_body_m;
  const Eigen::Vector3d head_w = trunk_.position_w + head_arm_w;
  H.head_position_w = head_w;
  if (head_w.z() < 0.0 || head_w.z() > config_.box.height_m + hp.radius_m) return;

  const OrientedRect rect{box_.x_m, box_.y_m, box_.yaw_rad, 0.5 * config_.box.depth_a_m,
                          0.5 * config_.box.width_b_m};
  const DiscContact c = disc_rectangle_contact(rect, head_w.head<2>(), hp.radius_m);
  H.face = c.face;
  H.point_box_m = c.point_local;
  H.d_m = (c.face == BoxFace::Rear || c.face == BoxFace::Front) ? c.point_local.y()
                                                                 : c.point_local.x();
  H.penetration_m = c.penetration_m;
  if (!c.touching) return;
  H.active = true;

  // Relative velocity of the head against the box's material point at the contact.
  const Eigen::Vector3d head_vel_w = trunk_.velocity_w + R * trunk_.omega_b.cross(hp.offset_body_m);
  const Eigen::Vector2d arm_box = c.point_w - Eigen::Vector2d(box_.x_m, box_.y_m);
  const Eigen::Vector2d box_point_vel(box_.vx_mps - box_.yaw_rate_radps * arm_box.y(),
                                      box_.vy_mps + box_.yaw_rate_radps * arm_box.x());
  const Eigen::Vector2d rel_vel = head_vel_w.head<2>() - box_point_vel;

  const Eigen::Vector2d& n = c.normal_w;  // out of the box, toward the head
  const Eigen::Vector2d t(-n.y(), n.x());
  const double penetration_rate = -rel_vel.dot(n);
  const double normal =
      std::max(0.0, hp.stiffness_Npm * c.penetration_m + hp.damping_Nspm * penetration_rate);
  const double slide = rel_vel.dot(t);
  const double tangential = -hp.mu * normal * slide / std::max(std::abs(slide), hp.stick_speed_mps);

  const Eigen::Vector2d on_head = normal * n + tangential * t;
  H.normal_force_N = normal;
  H.tangential_force_N = tangential;
  H.force_on_robot_w = Eigen::Vector3d(on_head.x(), on_head.y(), 0.0);

  box_force_w -= on_head;
  box_torque_Nm -= arm_box.x() * on_head.y() - arm_box.y() * on_head.x();

  const Eigen::Vector3d contact_w(c.point_w.x(), c.point_w.y(), head_w.z());
  force_w += H.force_on_robot_w;
  torque_b += (R.transpose() * (contact_w - trunk_.position_w)).cross(R.transpose() * H.force_on_robot_w);
}

// Translation: semi-implicit (symplectic) Euler. Rotation: Euler's equations
// I w' = tau - w x I w in the body frame by one RK4 step with the torque held over the step
// (the rotational energy and |angular momentum| of free motion then drift only at RK4 order).
void Plant::integrate_trunk(const Eigen::Vector3d& force_w, const Eigen::Vector3d& torque_b) {
  trunk_.velocity_w += dt_s_ * force_w / config_.trunk.mass_kg;
  trunk_.position_w += dt_s_ * trunk_.velocity_w;

  const auto omega_dot = [&](const Eigen::Vector3d& w) -> Eigen::Vector3d {
    return inertia_inv_.cwiseProduct(torque_b - w.cross(inertia_.cwiseProduct(w)));
  };
  const Eigen::Vector3d w0 = trunk_.omega_b;
  const Eigen::Vector3d k1 = omega_dot(w0);
  const Eigen::Vector3d k2 = omega_dot(w0 + 0.5 * dt_s_ * k1);
  const Eigen::Vector3d k3 = omega_dot(w0 + 0.5 * dt_s_ * k2);
  const Eigen::Vector3d k4 = omega_dot(w0 + dt_s_ * k3);
  trunk_.omega_b = w0 + (dt_s_ / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);

  // Attitude: the torque's kick counts in full (symplectic Euler, stable for stiff stance
  // legs), the gyroscopic change of the rate at its midpoint (second order for free tumbling):
  // rate used = (w0 + w1) / 2 + (dt / 2) I^-1 tau.
  const Eigen::Vector3d turn_rate =
      0.5 * (w0 + trunk_.omega_b) + 0.5 * dt_s_ * inertia_inv_.cwiseProduct(torque_b);
  const Eigen::Quaterniond turn = rotation_vector_to_quaternion(dt_s_ * turn_rate);
  Eigen::Quaterniond q = trunk_.orientation * turn;
  trunk_.orientation = Eigen::Quaterniond(q.coeffs() / q.norm());  // |q| ~ 1
}

// Stance legs: joint angles from the pinned foot (IK), rates from the trunk twist (Jacobian).
// Returns false when the foot is out of the leg's reach (the state is then left unchanged
// apart from q, which holds the nearest reachable angles).
bool Plant::pin_leg_kinematics(int leg, const Eigen::Matrix3d& R) {
  LegState& L = legs_[leg];
  const Eigen::Vector3d foot_b = R.transpose() * (L.foot_w - trunk_.position_w);
  Eigen::Vector3d q;
  Eigen::Matrix3d J;
  if (leg_inverse_kinematics(config_.legs, leg, foot_b, knee_limit_, q, &J) !=
      IkResult::Ok) {
    L.q = q;
    return false;
  }
  Eigen::Matrix3d j_inv;
  bool invertible = false;
  J.computeInverseWithCheck(j_inv, invertible, kSingularJacobianDet_m3);
  if (!invertible) {
    L.q = q;
    return false;
  }
  // The foot's velocity relative to the trunk, in the body frame: the trunk's twist, plus
  // the foot's own sliding.
  const Eigen::Vector3d held_vel_b =
      -R.transpose() * trunk_.velocity_w - trunk_.omega_b.cross(foot_b);
  L.q = q;
  L.dq_held = j_inv * held_vel_b;
  L.dq = L.dq_held + j_inv * (R.transpose() * L.slip_velocity_w);
  L.foot_b = foot_b;
  L.jacobian = J;
  L.jacobian_inverse_t = j_inv.transpose();
  L.jacobian_inverse_valid = true;
  return true;
}

void Plant::update_leg_kinematics(const Eigen::Matrix3d& R) {
  const double radius = config_.legs.foot_radius_m;
  for (int leg = 0; leg < kLegs; ++leg) {
    LegState& L = legs_[leg];
    FootTruth& foot = truth_.feet[leg];
    if (L.mode != FootMode::Swing) {
      const double slid = dt_s_ * L.slip_velocity_w.norm();
      L.foot_w += dt_s_ * L.slip_velocity_w;
      foot.slip_distance_m += slid;
      if (!pin_leg_kinematics(leg, R)) {
        L.mode = FootMode::Swing;
        L.dq.setZero();
        L.slip_velocity_w.setZero();
        foot_kinematics_body(config_.legs, leg, L.q, L.foot_b, L.jacobian);
        L.jacobian_inverse_valid = false;
        L.foot_w = trunk_.position_w + R * L.foot_b;
        foot.out_of_reach = true;
        ++foot.liftoffs;
      }
      continue;
    }
    foot_kinematics_body(config_.legs, leg, L.q, L.foot_b, L.jacobian);
    L.jacobian_inverse_valid = false;
    L.foot_w = trunk_.position_w + R * L.foot_b;
    const Eigen::Vector3d foot_vel_w =
        trunk_.velocity_w + R * (trunk_.omega_b.cross(L.foot_b) + L.jacobian * L.dq);
    const bool below = L.foot_w.z() <= radius;
    if (below && (foot_vel_w.z() < 0.0 || L.foot_w.z() < radius - kTouchdownSlop_m)) {
      const LegState swing = L;
      L.foot_w.z() = radius;
      L.slip_velocity_w.setZero();
      // Contact closes only if the leg, pinned there, would push on the ground (or carry
      // nothing): a leg retracting while the trunk sinks onto it stays in the air.
      if (pin_leg_kinematics(leg, R) && held_normal_force(leg, R) >= -kLiftoffTension_N) {
        L.mode = FootMode::Stick;
        foot.out_of_reach = false;
        ++foot.touchdowns;
      } else {
        L = swing;
      }
    }
  }
}

void Plant::update_reports() { update_reports(trunk_.orientation.toRotationMatrix()); }

void Plant::update_reports(const Eigen::Matrix3d& R) {
  PlantTruth& t = truth_;
  t.time_us = now_us_;
  t.trunk = trunk_;
  for (int leg = 0; leg < kLegs; ++leg) {
    const LegState& L = legs_[leg];
    t.feet[leg].mode = L.mode;
    t.feet[leg].position_w = L.foot_w;
    for (int j = 0; j < kLegJoints; ++j) {
      const int k = kLegJoints * leg + j;
      t.q_rad[k] = L.q(j);
      t.dq_radps[k] = L.dq(j);
      t.tau_Nm[k] = L.tau(j);
    }
  }
  t.box = box_;

  const OrientedRect footprint{box_.x_m, box_.y_m, box_.yaw_rad, 0.5 * config_.box.depth_a_m,
                               0.5 * config_.box.width_b_m};
  t.collision = false;
  t.colliding_obstacle = -1;
  for (std::size_t i = 0; i < config_.obstacles.size(); ++i) {
    if (rectangles_overlap(footprint, config_.obstacles[i])) {
      t.collision = true;
      t.colliding_obstacle = static_cast<int>(i);
      break;
    }
  }
  t.collided = t.collided || t.collision;

  const double up_z = R(2, 2);  // cos(tilt)
  if (!t.fell && (trunk_.position_w.z() < config_.fall_height_m ||
                  up_z < std::cos(config_.fall_tilt_rad))) {
    t.fell = true;
    t.fell_at_us = now_us_;
  }
}

// ---------------------------------------------------------------------------------------
// Sensors

void Plant::sample_sensors() {
  if (now_us_ % config_.joints.period_us == 0) {
    for (int k = 0; k < hal::kNumJoints; ++k) {
      hal::JointState& s = joint_sample_.joint[k];
      s.q = truth_.q_rad[k];
      s.dq = truth_.dq_radps[k];
      s.tau = truth_.tau_Nm[k];
      s.stamp_us = now_us_;
      s.fault = false;
    }
    joint_sample_new_ = true;
  }

  if (now_us_ % config_.imu.period_us == 0) {
    const ImuConfig& ic = config_.imu;
    if (in_window(now_us_, ic.stall_from_us, ic.stall_until_us)) {
      ++truth_.imu_samples_stalled;
    } else {
      hal::ImuSample& s = imu_sample_;
      const Eigen::Quaterniond& q = trunk_.orientation;
      s.quat_wxyz[0] = q.w();
      s.quat_wxyz[1] = q.x();
      s.quat_wxyz[2] = q.y();
      s.quat_wxyz[3] = q.z();
      for (int i = 0; i < 3; ++i) {
        s.gyro[i] = trunk_.omega_b(i);
        s.accel[i] = truth_.specific_force_b(i);
        if (ic.gyro_noise_std_radps > 0.0) s.gyro[i] += ic.gyro_noise_std_radps * unit_normal_(rng_);
        if (ic.accel_noise_std_mps2 > 0.0) s.accel[i] += ic.accel_noise_std_mps2 * unit_normal_(rng_);
      }
      if (!imu_nan_done_ && ic.nan_at_us >= 0 && now_us_ >= ic.nan_at_us) {
        s.gyro[0] = std::numeric_limits<double>::quiet_NaN();
        imu_nan_done_ = true;
      }
      s.stamp_us = now_us_;
      imu_sample_new_ = true;
    }
  }

  if (now_us_ >= next_mocap_us_) {
    sample_mocap();
    next_mocap_us_ += config_.mocap.period_us;
  }
}

void Plant::sample_mocap() {
  const MocapConfig& mc = config_.mocap;
  if (in_window(now_us_, mc.blackout_from_us, mc.blackout_until_us)) {
    truth_.mocap_samples_lost += hal::kNumMocapBodies;
    return;
  }
  const double noise = mc.position_noise_std_m;
  hal::MocapPose pose;
  pose.sample_time_us = now_us_;
  pose.arrival_us = now_us_ + mc.latency_us;

  pose.body = hal::MocapBody::Robot;
  const Eigen::Quaterniond& q = trunk_.orientation;
  const double robot_q[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 4; ++i) pose.quat_wxyz[i] = robot_q[i];
  for (int i = 0; i < 3; ++i) {
    pose.position[i] = trunk_.position_w(i) + (noise > 0.0 ? noise * unit_normal_(rng_) : 0.0);
  }
  push_mocap(pose);

  pose.body = hal::MocapBody::Box;
  const Eigen::Quaterniond box_q = yaw_quaternion(box_.yaw_rad);
  const double box_q_wxyz[4] = {box_q.w(), box_q.x(), box_q.y(), box_q.z()};
  for (int i = 0; i < 4; ++i) pose.quat_wxyz[i] = box_q_wxyz[i];
  const double box_p[3] = {box_.x_m, box_.y_m, 0.5 * config_.box.height_m};
  for (int i = 0; i < 3; ++i) {
    pose.position[i] = box_p[i] + (noise > 0.0 ? noise * unit_normal_(rng_) : 0.0);
  }
  push_mocap(pose);
}

void Plant::push_mocap(const hal::MocapPose& pose) {
  const int capacity = static_cast<int>(mocap_queue_.size());
  if (mocap_count_ == capacity) {  // the reader fell behind: drop the oldest
    mocap_head_ = (mocap_head_ + 1) % capacity;
    --mocap_count_;
    ++truth_.mocap_samples_lost;
  }
  mocap_queue_[static_cast<std::size_t>((mocap_head_ + mocap_count_) % capacity)] = pose;
  ++mocap_count_;
}

bool Plant::joint_states(hal::MotorStates& out) {
  if (!joint_sample_new_) return false;
  out = joint_sample_;
  joint_sample_new_ = false;
  return true;
}

bool Plant::imu(hal::ImuSample& out) {
  if (!imu_sample_new_) return false;
  out = imu_sample_;
  imu_sample_new_ = false;
  return true;
}

int Plant::mocap(hal::MocapPose out[], int max) {
  const int capacity = static_cast<int>(mocap_queue_.size());
  int n = 0;
  while (n < max && mocap_count_ > 0 &&
         mocap_queue_[static_cast<std::size_t>(mocap_head_)].arrival_us <= now_us_) {
    out[n++] = mocap_queue_[static_cast<std::size_t>(mocap_head_)];
    mocap_head_ = (mocap_head_ + 1) % capacity;
    --mocap_count_;
  }
  return n;
}

}  // namespace locopush::sim
