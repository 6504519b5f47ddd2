#include "firmware/control/leg_control.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "firmware/model/leg_kinematics.hpp"

namespace locopush::control {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using model::Leg;

constexpr double kMaxJointSpeed_radps = model::a1::kMaxJointSpeed_radps;
constexpr double kMinJacobianDet = 1e-4;  // near a straight-leg singularity: no dq target

bool finite3(const Vector3d& v) { return model::all_finite(v); }

bool input_finite(const LegControlInput& in) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(in.R_world_body.data()[i])) return false;
  }
  if (!finite3(in.position_m) || !finite3(in.velocity_mps) || !finite3(in.omega_world_radps) ||
      !finite3(in.v_des_world_mps) || !std::isfinite(in.yaw_rad) ||
      !std::isfinite(in.yaw_rate_des_radps)) {
    return false;
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!finite3(in.grf_world_N[leg])) return false;
    if (!std::isfinite(in.phase[leg].progress) || !std::isfinite(in.phase[leg].remaining_s)) {
      return false;
    }
  }
  for (const hal::JointState& j : in.joints.joint) {
    if (!std::isfinite(j.q) || !std::isfinite(j.dq)) return false;
  }
  return true;
}

Vector3d leg_q(const hal::MotorStates& s, int leg) {
  return {s.joint[3 * leg].q, s.joint[3 * leg + 1].q, s.joint[3 * leg + 2].q};
}
Vector3d leg_dq(const hal::MotorStates& s, int leg) {
  return {s.joint[3 * leg].dq, s.joint[3 * leg + 1].dq, s.joint[3 * leg + 2].dq};
}

}  // namespace

const char* to_string(LegControlStatus s) {
  switch (s) {
    case LegControlStatus::Ok: return "ok";
    case LegControlStatus::BadInput: return "bad-input";
    case LegControlStatus::IkClamped: return "ik-clamped";
  }
  return "unknown";
}

void make_command_safe(hal::JointCommand& c, int joint, double q_measured, double tau_max_Nm) {
  const model::JointLimits lim = model::a1::kJointLimits[joint % model::kJointsPerLeg];
  const double q_fallback = std::isfinite(q_measured) ? q_measured : 0.5 * (lim.min_rad + lim.max_rad);
  if (!std::isfinite(c.q)) c.q = q_fallback;
  if (!std::isfinite(c.dq)) c.dq = 0.0;
  if (!std::isfinite(c.kp)) c.kp = 0.0;
  if (!std::isfinite(c.kd)) c.kd = 0.0;
  if (!std::isfinite(c.tau_ff)) c.tau_ff = 0.0;
  c.q = std::clamp(c.q, lim.min_rad, lim.max_rad);
  c.dq = std::clamp(c.dq, -kMaxJointSpeed_radps, kMaxJointSpeed_radps);
  c.kp = std::clamp(c.kp, 0.0, 500.0);
  c.kd = std::clamp(c.kd, 0.0, 5.0);
  c.tau_ff = std::clamp(c.tau_ff, -tau_max_Nm, tau_max_Nm);
}

void LegController::reset() {
  for (bool& s : was_stance_) s = true;
}

void LegController::damping(const hal::MotorStates& joints, hal::MotorCommands& out) const {
  for (int j = 0; j < hal::kNumJoints; ++j) {
    hal::JointCommand& c = out.joint[j];
    c = hal::JointCommand{};
    c.q = joints.joint[j].q;
    c.kd = params_.damping_kd;
    make_command_safe(c, j, joints.joint[j].q, params_.tau_max_Nm);
  }
}

LegControlStatus LegController::compute(const LegControlInput& in, hal::MotorCommands& out) {
  if (!input_finite(in)) {
    damping(in.joints, out);
    return LegControlStatus::BadInput;
  }
  LegControlStatus status = LegControlStatus::Ok;
  const Matrix3d& R = in.R_world_body;
  const Matrix3d Rt = R.transpose();
  const Vector3d omega_body = Rt * in.omega_world_radps;

  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Leg l = static_cast<Leg>(leg);
    const Vector3d q = leg_q(in.joints, leg);
    const Vector3d dq = leg_dq(in.joints, leg);
    // One evaluation of the leg's kinematics serves the foot's position, its velocity and both
    // torque maps (tau = J^T f) below.
    const model::FootKinematics kin = model::foot_kinematics(l, q);
    const Matrix3d& J = kin.jacobian;
    const Vector3d& foot_body = kin.position_body_m;
    const Vector3d foot_vel_body = J * dq;
    const Vector3d foot_world = in.position_m + R * foot_body;
    debug_[leg].foot_world_m = foot_world;

    const LegPhase& ph = in.phase[leg];
    Vector3d tau = Vector3d::Zero();
    Vector3d q_cmd = q;
    Vector3d dq_cmd = Vector3d::Zero();
    double kd = params_.stance_joint_kd;

    if (ph.stance) {
      tau = model::stance_torque_from_grf(J, Rt * in.grf_world_N[leg]);
      debug_[leg].foot_des_world_m = foot_world;
      was_stance_[leg] = true;
    } else {
      SwingTrajectory& sw = swing_[leg];
      if (was_stance_[leg]) {
        // Lift-off: the path starts where the foot is now.
        sw.start_m = foot_world;
        was_stance_[leg] = false;
      }
      const Vector3d hip_world = in.position_m + R * model::hip_position_body(l);
      sw.end_m = raibert_foothold(hip_world, in.position_m, in.yaw_rad, in.velocity_mps,
                                  in.v_des_world_mps, in.omega_world_radps.z(), ph.remaining_s,
                                  ph.stance_time_s, params_.ground_z_m, params_.foothold);
      sw.apex_m = params_.apex_m;
      sw.duration_s = ph.swing_time_s;
      debug_[leg].foothold_world_m = sw.end_m;

      Vector3d p_des_w, v_des_w;
      sw.sample(ph.progress, p_des_w, v_des_w);
      debug_[leg].foot_des_world_m = p_des_w;
      // Desired foot motion relative to the moving trunk, in the body frame.
      const Vector3d p_des_b = Rt * (p_des_w - in.position_m);
      const Vector3d v_des_b = Rt * (v_des_w - in.velocity_mps) - omega_body.cross(p_des_b);
      const Vector3d f = params_.swing_kp_Npm.cwiseProduct(p_des_b - foot_body) +
                         params_.swing_kd_Nspm.cwiseProduct(v_des_b - foot_vel_body);
      tau = model::joint_torque_from_foot_force(J, f);

      Vector3d q_ik = q;
      if (model::inverse_kinematics(l, p_des_b, q_ik) == model::IkStatus::Ok) {
        q_cmd = q_ik;
      } else {
        status = LegControlStatus::IkClamped;
      }
      model::joint_rates_from_foot_velocity(J, v_des_b, kMinJacobianDet, dq_cmd);  // else dq_cmd stays
      kd = params_.swing_joint_kd;
    }

    for (int j = 0; j < 3; ++j) {
      const int idx = 3 * leg + j;
      hal::JointCommand& c = out.joint[idx];
      c.q = q_cmd(j);
      c.dq = dq_cmd(j);
      c.kp = 0.0;
      c.kd = kd;
      c.tau_ff = tau(j);
      make_command_safe(c, idx, q(j), params_.tau_max_Nm);
    }
  }
  return status;
}

}  // namespace locopush::control
