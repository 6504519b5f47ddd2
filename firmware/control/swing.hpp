// Swing-foot planning: where a lifted foot should land (Raibert heuristic) and the path it
// takes there (Bezier curves with an apex). Pure functions of their inputs; world frame.
#pragma once

#include <Eigen/Core>

namespace locopush::control {

struct FootholdParams {
  double k_velocity = 0.03;       ///< feedback on velocity error [s] (m per m/s)
  double max_offset_x_m = 0.12;   ///< clamp of the foothold around the hip, along body x
  double max_offset_y_m = 0.08;   ///< ... and along body y
  double gravity_mps2 = 9.81;
};

/// Raibert-style foothold on flat ground (z = foot radius) for a foot that lands in
/// `time_to_touchdown_s` and then stands for `stance_time_s`:
///   p = hip at touchdown + v T_stance / 2 + k_v (v - v_des) + (h / 2g) (v x omega_z)
/// with the offset from the hip clamped in the yaw frame. hip_world_m is the hip position now,
/// yaw_rad the trunk's yaw, v and v_des horizontal world velocities, yaw_rate the trunk's.
Eigen::Vector3d raibert_foothold(const Eigen::Vector3d& hip_world_m, const Eigen::Vector3d& base_world_m,
                                 double yaw_rad, const Eigen::Vector3d& v_world_mps,
                                 const Eigen::Vector3d& v_des_world_mps, double yaw_rate_radps,
                                 double time_to_touchdown_s, double stance_time_s,
                                 double ground_z_m, const FootholdParams& params);

/// A foot's path from lift-off to touch-down: horizontal motion on a cubic Bezier with zero
/// end velocities, height rising to `apex_m` above the higher end point at mid-swing and
/// coming down again, each half a cubic Bezier (zero vertical velocity at lift-off, apex and
/// touch-down).
struct SwingTrajectory {
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_m = Eigen::Vector3d::Zero();
  double apex_m = 0.07;
  double duration_s = 0.15;

  /// Position and velocity at swing progress s in [0, 1] (clamped).
  void sample(double s, Eigen::Vector3d& p_m, Eigen::Vector3d& v_mps) const;
};

}  // namespace locopush::control
