#include "firmware/control/swing.hpp"

#include <algorithm>
#include <cmath>

namespace locopush::control {

namespace {

/// Cubic Bezier with control points (0, 0, 1, 1): smooth step with zero end slopes.
double smooth_step(double u) { return u * u * (3.0 - 2.0 * u); }
double smooth_step_slope(double u) { return 6.0 * u * (1.0 - u); }

}  // namespace

Eigen::Vector3d raibert_foothold(const Eigen::Vector3d& hip_world_m, const Eigen::Vector3d& base_world_m,
                                 double yaw_rad, const Eigen::Vector3d& v_world_mps,
                                 const Eigen::Vector3d& v_des_world_mps, double yaw_rate_radps,
                                 double time_to_touchdown_s, double stance_time_s,
                                 double ground_z_m, const FootholdParams& params) {
  // The hip at touch-down: carried by the trunk's velocity and turned by its yaw rate.
  const double turn = yaw_rate_radps * time_to_touchdown_s;
  const double c = std::cos(turn), s = std::sin(turn);
  const Eigen::Vector3d arm = hip_world_m - base_world_m;
  const Eigen::Vector3d hip_td(base_world_m.x() + v_world_mps.x() * time_to_touchdown_s + c * arm.x() - s * arm.y(),
                               base_world_m.y() + v_world_mps.y() * time_to_touchdown_s + s * arm.x() + c * arm.y(),
                               0.0);

  const double height = std::max(base_world_m.z() - ground_z_m, 0.0);
  const double centripetal = 0.5 * height / params.gravity_mps2;
  const double ox = 0.5 * stance_time_s * v_world_mps.x() +
                    params.k_velocity * (v_world_mps.x() - v_des_world_mps.x()) +
                    centripetal * v_world_mps.y() * yaw_rate_radps;
  const double oy = 0.5 * stance_time_s * v_world_mps.y() +
                    params.k_velocity * (v_world_mps.y() - v_des_world_mps.y()) -
                    centripetal * v_world_mps.x() * yaw_rate_radps;

  // Clamp in the trunk's yaw frame, where the leg's workspace is a box around the hip.
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  const double fx = std::clamp(cy * ox + sy * oy, -params.max_offset_x_m, params.max_offset_x_m);
  const double fy = std::clamp(-sy * ox + cy * oy, -params.max_offset_y_m, params.max_offset_y_m);
  return {hip_td.x() + cy * fx - sy * fy, hip_td.y() + sy * fx + cy * fy, ground_z_m};
}

void SwingTrajectory::sample(double s, Eigen::Vector3d& p_m, Eigen::Vector3d& v_mps) const {
  s = std::clamp(s, 0.0, 1.0);
  const double rate = duration_s > 0.0 ? 1.0 / duration_s : 0.0;  // ds/dt

  const Eigen::Vector3d delta = end_m - start_m;
  p_m.head<2>() = start_m.head<2>() + smooth_step(s) * delta.head<2>();
  v_mps.head<2>() = smooth_step_slope(s) * rate * delta.head<2>();

  const double apex_z = std::max(start_m.z(), end_m.z()) + apex_m;
  if (s < 0.5) {
    const double u = 2.0 * s;
    p_m.z() = start_m.z() + smooth_step(u) * (apex_z - start_m.z());
    v_mps.z() = smooth_step_slope(u) * 2.0 * rate * (apex_z - start_m.z());
  } else {
    const double u = 2.0 * s - 1.0;
    p_m.z() = apex_z + smooth_step(u) * (end_m.z() - apex_z);
    v_mps.z() = smooth_step_slope(u) * 2.0 * rate * (end_m.z() - apex_z);
  }
}

}  // namespace locopush::control
