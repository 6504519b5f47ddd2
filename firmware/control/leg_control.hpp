// Leg control: turns the MPC's ground reaction forces and the gait's swing phases into the
// twelve A1 motor commands (q, dq, kp, kd, tau_ff), at the 1 kHz tick.
//
// Stance leg:  tau_ff = J^T R^T (-f_world)  (f_world: ground reaction force the MPC wants on
//              that foot), plus a small joint damping in the motor driver (kd, dq = 0).
// Swing leg:   the foot follows a SwingTrajectory from where it lifted off to the Raibert
//              foothold (recomputed every tick, so it reacts to velocity changes), with a
//              Cartesian PD on the foot in the body frame: tau_ff = J^T (Kp e_p + Kd e_v),
//              and the joint-space target q = IK(desired foot), dq = J^-1 v_desired for the
//              driver's damping.
// Every output is finite, within the joint ranges and the torque limit; a non-finite input
// gives BadInput and a damping command set instead (kp = 0, kd > 0, tau_ff = 0).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "firmware/control/gait.hpp"
#include "firmware/control/swing.hpp"
#include "hal/types.hpp"

namespace locopush::control {

struct LegControlParams {
  Eigen::Vector3d swing_kp_Npm{600.0, 600.0, 600.0};  ///< Cartesian stiffness, body frame
  Eigen::Vector3d swing_kd_Nspm{12.0, 12.0, 12.0};    ///< Cartesian damping, body frame
  double swing_joint_kd = 0.6;   ///< driver damping on swing joints [N·m·s/rad]
  double stance_joint_kd = 0.3;  ///< driver damping on stance joints [N·m·s/rad]
  double damping_kd = 2.0;       ///< the safe command set's damping [N·m·s/rad]
  double apex_m = 0.07;          ///< swing height above the higher end point
  double ground_z_m = 0.02;      ///< foot-sphere centre height on flat ground (foot radius)
  double tau_max_Nm = 33.5;
  FootholdParams foothold{};
};

/// Everything the leg controller reads in one tick.
struct LegControlInput {
  Eigen::Matrix3d R_world_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();       ///< trunk, world
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();     ///< trunk, world
  Eigen::Vector3d omega_world_radps = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  hal::MotorStates joints{};
  LegPhase phase[kNumLegs]{};
  Eigen::Vector3d grf_world_N[kNumLegs];                      ///< wanted on stance feet
  Eigen::Vector3d v_des_world_mps = Eigen::Vector3d::Zero();
  double yaw_rate_des_radps = 0.0;
};

enum class LegControlStatus : std::uint8_t { Ok, BadInput, IkClamped };

const char* to_string(LegControlStatus s);

/// What the controller decided for one leg, for logs and tests.
struct LegDebug {
  Eigen::Vector3d foot_des_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d foot_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d foothold_world_m = Eigen::Vector3d::Zero();
};

class LegController {
 public:
  void configure(const LegControlParams& p) { params_ = p; }
  const LegControlParams& params() const { return params_; }
  void reset();

  LegControlStatus compute(const LegControlInput& in, hal::MotorCommands& out);

  /// Safe command set: every joint damped, no stiffness, no torque. Always valid.
  void damping(const hal::MotorStates& joints, hal::MotorCommands& out) const;

  const LegDebug& debug(int leg) const { return debug_[leg]; }

 private:
  LegControlParams params_{};
  bool was_stance_[kNumLegs] = {true, true, true, true};
  SwingTrajectory swing_[kNumLegs]{};
  LegDebug debug_[kNumLegs]{};
};

/// Clamps every command field into the A1's ranges and replaces non-finite fields by safe
/// values (q: the clamped measured angle, others 0). The last line of defence before the bus.
void make_command_safe(hal::JointCommand& c, int joint, double q_measured, double tau_max_Nm);

}  // namespace locopush::control
