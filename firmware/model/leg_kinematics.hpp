// Kinematics of one A1 leg: forward and inverse position kinematics, the foot Jacobian, joint
// limits, and the map from foot force to joint torque.
//
// Frames and signs
//   Body frame: origin at the trunk origin, x forward, y left, z up.
//   Hip frame:  origin at the leg's hip (abduction) joint, axes parallel to the body frame, so
//               positions differ from body-frame ones by hip_position_body(leg) and Jacobians
//               are the same in both frames.
//   q = (hip, thigh, calf) [rad]. All zero: the leg hangs straight down, foot at
//               hip + (0, ±kAbductionOffset_m, -(kThighLength_m + kCalfLength_m)).
//   hip   rotates about the body x axis; positive swings the foot towards +y (left) on every leg,
//         i.e. outward on the left legs and inward on the right legs.
//   thigh rotates about the abduction-rotated y axis; positive swings the foot backward (-x).
//   calf  rotates about the same axis at the knee; the A1's knee points backward, so the calf
//         angle is negative in every admissible pose.
//   Foot position is the centre of the foot sphere (a1::kFootRadius_m above the ground contact).
//
// Force convention
//   f_foot is the force the FOOT APPLIES TO THE ENVIRONMENT, in the body frame. tau = J^T f_foot
//   is then the joint torque the motors must produce to push with f_foot. A stance foot that
//   should receive a ground reaction force f_grf pushes on the ground with -f_grf, so its torque
//   is J^T (-f_grf): stance_torque_from_grf does exactly that. Equivalently, f_foot is the
//   Cartesian force the motors produce at the foot, so a swing leg's Cartesian PD force goes
//   straight into joint_torque_from_foot_force.
//
// Preconditions
//   Forward kinematics, the Jacobian and the torque maps take finite inputs; the safety layer
//   rejects non-finite joint readings before they reach the model. inverse_kinematics,
//   within_limits and clamp_to_limits accept anything and never produce NaN.
//
// Nothing here allocates, throws or loops unboundedly.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "firmware/model/a1_params.hpp"

namespace locopush::model {

/// Outcome of inverse_kinematics.
enum class IkStatus : std::uint8_t {
  Ok,                  ///< solved within the joint limits
  OutOfReach,          ///< no leg geometry reaches the target: beyond the fully stretched leg,
                       ///< or closer to the hip x axis than the abduction offset
  OutsideJointLimits,  ///< geometrically reachable, but only with a joint outside its limits
  NonFiniteInput,      ///< target has a NaN or infinite coordinate
};

const char* to_string(IkStatus status);

/// True when every coordinate is finite (raises no floating-point flag, unlike Eigen's allFinite).
bool all_finite(const Eigen::Vector3d& v);

/// Hip (abduction) joint position in the body frame [m].
Eigen::Vector3d hip_position_body(Leg leg);

/// Foot-sphere centre relative to the hip joint, hip frame [m].
Eigen::Vector3d foot_position_hip(Leg leg, const Eigen::Vector3d& q_rad);

/// Foot-sphere centre in the body frame [m].
Eigen::Vector3d foot_position_body(Leg leg, const Eigen::Vector3d& q_rad);

/// J = d(p_foot)/dq [m/rad], identical in the hip and body frames. Column j is the foot velocity
/// for a unit rate of joint j.
Eigen::Matrix3d foot_jacobian(Leg leg, const Eigen::Vector3d& q_rad);

/// The foot's position in the body frame and its Jacobian, from one evaluation of the joints'
/// sines and cosines: the same values as foot_position_body() and foot_jacobian().
struct FootKinematics {
  Eigen::Vector3d position_body_m;
  Eigen::Matrix3d jacobian;
};
FootKinematics foot_kinematics(Leg leg, const Eigen::Vector3d& q_rad);

/// tau = J^T f_foot [N·m], f_foot the force the foot applies to the environment, body frame [N].
Eigen::Vector3d joint_torque_from_foot_force(Leg leg, const Eigen::Vector3d& q_rad,
                                             const Eigen::Vector3d& f_foot_N);

/// tau = J^T (-f_grf) [N·m]: the torque with which a stance foot receives the ground reaction
/// force f_grf (force of the ground on the foot, body frame [N]; upward support is +z).
Eigen::Vector3d stance_torque_from_grf(Leg leg, const Eigen::Vector3d& q_rad,
                                       const Eigen::Vector3d& f_grf_N);

/// The same two maps with the leg's Jacobian already at hand (foot_kinematics()).
Eigen::Vector3d joint_torque_from_foot_force(const Eigen::Matrix3d& jacobian, const Eigen::Vector3d& f_foot_N);
Eigen::Vector3d stance_torque_from_grf(const Eigen::Matrix3d& jacobian, const Eigen::Vector3d& f_grf_N);

/// The inverse maps, by the adjugate of the 3 x 3 Jacobian (a closed form: no pivoting, no
/// loop), for a Jacobian whose determinant's magnitude exceeds min_abs_det [m^3]. They return
/// false and leave the result untouched otherwise (a leg at or near a singular pose, or a NaN
/// in the Jacobian).
///   foot_force_from_joint_torque:    J^T f_foot = tau  for f_foot [N]
///   joint_rates_from_foot_velocity:  J dq = v_foot     for dq [rad/s]
bool foot_force_from_joint_torque(const Eigen::Matrix3d& jacobian, const Eigen::Vector3d& tau_Nm,
                                  double min_abs_det, Eigen::Vector3d& f_foot_N);
bool joint_rates_from_foot_velocity(const Eigen::Matrix3d& jacobian, const Eigen::Vector3d& v_foot_mps,
                                    double min_abs_det, Eigen::Vector3d& dq_radps);

/// A leg's links (hip, thigh, calf, foot) at joint angles q, relative to its hip joint, body frame.
struct LegLinks {
  static constexpr int kLinks = 4;
  Eigen::Vector3d com[kLinks];       ///< centres of mass [m]
  Eigen::Matrix3d rotation[kLinks];  ///< link frame to body
  Eigen::Vector3d origin[kJointsPerLeg];  ///< joint positions [m]
  Eigen::Vector3d axis[kJointsPerLeg];    ///< joint axes (unit)
};
LegLinks leg_links(Leg leg, const Eigen::Vector3d& q_rad);

/// A leg moving at dq relative to the trunk (the trunk held still), from one leg_links: its
/// links (the URDF's masses and inertias) and its rotors (a1::kRotorInertia_kgm2). The
/// joint-space inertia M is never formed; momentum is M dq (column k of M for dq = e_k).
struct LegMotion {
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();  ///< generalised momentum M dq [N m s]
  double kinetic_energy_J = 0.0;                       ///< 1/2 dq' M dq
  /// sum m_i r_i of the links, from the trunk origin, body frame [kg m]
  Eigen::Vector3d first_moment_kgm = Eigen::Vector3d::Zero();
  /// sum m_i v_i, the links' velocities relative to the trunk [kg m/s]
  Eigen::Vector3d linear_momentum_kgmps = Eigen::Vector3d::Zero();
};
LegMotion leg_motion(Leg leg, const LegLinks& links, const Eigen::Vector3d& dq_radps);

/// leg_gravity_torque for links already placed.
Eigen::Vector3d leg_gravity_torque(const LegLinks& links, const Eigen::Vector3d& g_body_mps2);

/// The generalised force gravity exerts on one leg's joints [N m], from its links' masses and
/// centres of mass (a1::kHipMass_kg..kFootMass_kg, a1::kHipCom_FR..): Q = sum_i m_i J_i^T g,
/// J_i the Jacobian of link i's centre of mass, g_body gravity in the body frame [m/s^2] (for a
/// level trunk (0, 0, -9.81)). A leg held still against gravity needs motor torques of -Q.
Eigen::Vector3d leg_gravity_torque(Leg leg, const Eigen::Vector3d& q_rad, const Eigen::Vector3d& g_body_mps2);

/// Joint angles that put the foot-sphere centre at p_foot_body_m, on the knee-backward branch.
/// q_rad is written only when the status is Ok; otherwise it keeps its value.
/// Of the two abduction solutions, the one with the foot below the thigh axis is preferred when
/// both are within the limits. Targets within about 1e-9 rad of a limit are accepted and clamped
/// onto it (a foot error below 1e-9 m).
IkStatus inverse_kinematics(Leg leg, const Eigen::Vector3d& p_foot_body_m, Eigen::Vector3d& q_rad);

/// True when every angle is finite and inside its a1::kJointLimits interval (ends included).
bool within_limits(const Eigen::Vector3d& q_rad);

/// Each angle clamped into its limits. +-Inf goes to the nearer limit; NaN becomes the admissible
/// angle closest to zero (the straight-leg pose), so the result is always finite and in range.
Eigen::Vector3d clamp_to_limits(const Eigen::Vector3d& q_rad);

/// Nominal standing foot position in the body frame [m]: straight below the thigh joint (zero
/// abduction), the foot sphere resting on flat ground with the trunk origin stand_height_m above
/// it, i.e. at z = -(stand_height_m - a1::kFootRadius_m).
Eigen::Vector3d stand_foot_position_body(Leg leg, double stand_height_m);

}  // namespace locopush::model
