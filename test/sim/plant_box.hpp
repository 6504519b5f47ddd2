// The box: a planar rigid body (x, y, yaw and their rates) sliding on the ground with
// Coulomb friction, stick and slip, translation and rotation coupled through an ellipsoidal
// limit surface.
//
// Friction model. For a uniform pressure p = m g / (a b) over the footprint, pure translation
// meets the friction force mu m g and pure rotation about the centre meets the torque
// mu m g c, where c = (1/A) * integral |r| dA is the mean distance of the footprint from its
// centre (rotational_friction_arm). For combined motion we use the ellipsoidal limit surface
// (Lee and Cutkosky 1991; Lynch 1992) in the scaled twist u = (vx, vy, c w):
//     friction (Fx, Fy, tau / c) = -mu m g * u / |u|,
// i.e. maximum dissipation with the friction wrench on a sphere of radius mu m g. It is exact
// for pure translation and pure rotation and close to the true (integrated) limit surface in
// between.
//
// Time stepping is implicit in the friction (the velocity after the step must satisfy the law
// above, or be zero: stick). A box is at rest exactly (sticking) while the applied wrench
// stays inside the limit surface, |(Fx, Fy, tau / c)| <= mu m g; it starts sliding as soon as
// the wrench leaves it, and stops exactly when friction can stop it within one step.
// Positions then advance with the new velocity (semi-implicit Euler).
#pragma once

#include <Eigen/Core>

namespace locopush::sim {

struct BoxParams {
  double mass_kg = 5.0;
  double depth_a_m = 0.4;   ///< along the box's own x (the pushing direction e1)
  double width_b_m = 0.4;   ///< along the box's own y (e2)
  double height_m = 0.4;    ///< only used to decide whether the head can reach the box
  double mu = 0.5;          ///< box-ground friction coefficient
};

struct BoxState {
  double x_m = 0.0;             ///< centre, world frame
  double y_m = 0.0;
  double yaw_rad = 0.0;         ///< angle of e1 from world x
  double vx_mps = 0.0;          ///< centre velocity, world frame
  double vy_mps = 0.0;
  double yaw_rate_radps = 0.0;
  bool sticking = true;         ///< at rest held by static friction during the last step
};

/// Mean distance of an a x b rectangle's points from its centre [m]: the lever arm of the
/// friction torque under uniform pressure. For a square of side a, 0.3826 a.
double rotational_friction_arm(double a_m, double b_m);

/// Yaw inertia of a uniform box about its vertical axis, m (a^2 + b^2) / 12 [kg m^2].
double box_yaw_inertia(const BoxParams& p);

/// The friction the ground applied during the last step (world frame), for reports.
struct BoxFriction {
  double fx_N = 0.0;
  double fy_N = 0.0;
  double torque_Nm = 0.0;
};

/// One step of length dt_s. `force_w` [N] is the sum of applied horizontal forces (world
/// frame, acting through the centre), `torque_Nm` their moment about the centre (+z).
BoxFriction step_box(const BoxParams& p, double gravity_mps2, const Eigen::Vector2d& force_w,
                     double torque_Nm, double dt_s, BoxState& s);

}  // namespace locopush::sim
