// The ground's force on each foot, from the leg's motors, by the leg's generalised momentum.
//
// A leg is a 3-joint chain on the trunk. Its momentum p = M(q) dq obeys
//     dp/dt = tau + Q(q) - tau_f(dq) + dT/dq + J(q)^T f,
// tau the motors' torques, Q the generalised force of gravity and of the trunk's own
// acceleration on the links (model::leg_gravity_torque with the effective gravity
// g - a in the body frame), tau_f the joints' dry friction, dT/dq = 1/2 d(dq' M dq)/dq the
// velocity terms, f the ground's force on the foot. The observer (De Luca and Mattone's
// residual)
//     r = K (p - p0 - integral(tau + Q - tau_f + dT/dq + r) dt)
// follows J^T f as a first-order lag of time constant 1/K, with no joint acceleration and no
// contact schedule: a swinging leg reads zero, a leg that has just touched down reads its
// impact as the ground applies it. Left out: the trunk's rotation in the legs' dynamics (the
// Coriolis and centrifugal terms of its angular velocity on the links).
//
// Fixed memory: four legs of three-vectors. docs/model-notes.md, "The A1's balance", has the
// measurements against the multibody plant's contact forces.
#pragma once

#include <Eigen/Core>

#include "firmware/model/leg_kinematics.hpp"
#include "hal/types.hpp"

namespace locopush::estimation {

struct LegForceObserverParams {
  double gain_per_s = 200.0;         ///< K: the lag's bandwidth [1/s]
  double joint_friction_Nm = 0.0;    ///< each joint's dry friction, against its rate
  double friction_rate_radps = 0.1;  ///< the friction saturates from this rate up
};

class LegForceObserver {
 public:
  /// False, and the observer unchanged, when a parameter is not finite or out of range
  /// (K <= 0 or K dt >= 1 at 1 ms, a negative friction, a rate <= 0).
  bool configure(const LegForceObserverParams& p);
  /// Starts again from the next update: its momentum is the new p0, its forces zero.
  void reset();

  /// One tick of dt_s with the joints' reported state and the effective gravity in the body
  /// frame (gravity less the trunk's acceleration, g_body - a_body) [m/s^2]. False when a
  /// reading is not finite or dt_s is not in (0, 1/K): the forces are then zero and the
  /// observer restarts at the next good tick.
  bool update(const hal::MotorStates& joints, const Eigen::Vector3d& g_eff_body_mps2, double dt_s);

  /// The ground's force on the foot [N, body frame], J^-T r; zero while the leg's Jacobian is
  /// singular (a straight leg) or before the first good update.
  const Eigen::Vector3d& foot_force_body(int leg) const { return force_[leg]; }
  bool started() const { return started_; }
  /// The leg's motion relative to the trunk at the last good update (its momentum, energy,
  /// and its links' first mass moment and linear momentum).
  const model::LegMotion& motion(int leg) const { return motion_[leg]; }

 private:
  LegForceObserverParams params_{};
  Eigen::Vector3d p0_[hal::kNumLegs];
  Eigen::Vector3d integral_[hal::kNumLegs];
  Eigen::Vector3d residual_[hal::kNumLegs];
  Eigen::Vector3d force_[hal::kNumLegs];
  model::LegMotion motion_[hal::kNumLegs];
  bool started_ = false;
};

}  // namespace locopush::estimation
