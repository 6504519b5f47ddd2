#include "test/sim/plant_box.hpp"

#include <cmath>

namespace locopush::sim {

namespace {

/// Integral of |r| over the quarter rectangle [0, al] x [0, be].
double quarter_integral_of_distance(double al, double be) {
  const double r = std::sqrt(al * al + be * be);
  return (2.0 * al * be * r + al * al * al * std::log((be + r) / al) +
          be * be * be * std::log((al + r) / be)) /
         6.0;
}

constexpr int kSlipSolveMaxIterations = 60;
constexpr double kSlipSolveTolerance = 1e-14;  ///< on the relative change of the speed

}  // namespace

double rotational_friction_arm(double a_m, double b_m) {
  const double al = 0.5 * a_m, be = 0.5 * b_m;
  return quarter_integral_of_distance(al, be) / (al * be);
}

double box_yaw_inertia(const BoxParams& p) {
  return p.mass_kg * (p.depth_a_m * p.depth_a_m + p.width_b_m * p.width_b_m) / 12.0;
}

BoxFriction step_box(const BoxParams& p, double gravity_mps2, const Eigen::Vector2d& force_w,
                     double torque_Nm, double dt_s, BoxState& s) {
  if (s.sticking && force_w.x() == 0.0 && force_w.y() == 0.0 && torque_Nm == 0.0) {
    return BoxFriction{};  // at rest and nothing acts on it: stays exactly at rest
  }
  // Scaled coordinates: u = (vx, vy, c w), generalised mass M = diag(m, m, I / c^2),
  // generalised force (Fx, Fy, tau / c). In them the limit surface is a sphere.
  const double c = rotational_friction_arm(p.depth_a_m, p.width_b_m);
  const double mass[3] = {p.mass_kg, p.mass_kg, box_yaw_inertia(p) / (c * c)};
  const double applied[3] = {force_w.x(), force_w.y(), torque_Nm / c};
  const double u_now[3] = {s.vx_mps, s.vy_mps, c * s.yaw_rate_radps};
  const double friction_impulse_max = p.mu * p.mass_kg * gravity_mps2 * dt_s;  // [N s]

  // Velocity after the step without friction, and the impulse that would stop the box.
  double u_free[3], stop_impulse[3];
  double stop_impulse_sq = 0.0;
  for (int j = 0; j < 3; ++j) {
    u_free[j] = u_now[j] + dt_s * applied[j] / mass[j];
    stop_impulse[j] = mass[j] * u_free[j];
    stop_impulse_sq += stop_impulse[j] * stop_impulse[j];
  }

  double u_next[3] = {0.0, 0.0, 0.0};
  const bool sticks = stop_impulse_sq <= friction_impulse_max * friction_impulse_max;
  if (sticks) {
    // Friction can hold (or stop) the box within this step: it is at rest afterwards.
  } else if (friction_impulse_max <= 0.0) {
    for (int j = 0; j < 3; ++j) u_next[j] = u_free[j];
  } else {
    // Sliding: M (u_next - u_free) = -P u_next / |u_next| with P the impulse bound, so
    // u_next_j = M_j u_free_j sp / (M_j sp + P) for the speed sp = |u_next|, the root of
    //   g(sp) = 1 / sqrt(psi(sp)) - 1,  psi(sp) = sum_j (M_j u_free_j / (M_j sp + P))^2,
    // in (0, |u_free|]: g is increasing, g(0) < 0 (sliding) and g(|u_free|) > 0. For equal
    // M_j, g is linear and Newton's method lands on the root at once; bisection guards it.
    double lo = 0.0;
    double hi = std::sqrt(u_free[0] * u_free[0] + u_free[1] * u_free[1] + u_free[2] * u_free[2]);
    double sp = 0.0;
    for (int it = 0; it < kSlipSolveMaxIterations; ++it) {
      double psi = 0.0, dpsi = 0.0;
      for (int j = 0; j < 3; ++j) {
        const double den = mass[j] * sp + friction_impulse_max;
        const double t = stop_impulse[j] / den;
        psi += t * t;
        dpsi -= 2.0 * t * t * mass[j] / den;
      }
      const double inv_sqrt_psi = 1.0 / std::sqrt(psi);  // psi > 0: stop_impulse != 0
      const double g = inv_sqrt_psi - 1.0;
      const double dg = -0.5 * inv_sqrt_psi / psi * dpsi;  // > 0
      if (g < 0.0) lo = sp; else hi = sp;
      double next = dg > 0.0 ? sp - g / dg : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool converged = std::abs(next - sp) <= kSlipSolveTolerance * hi;
      sp = next;
      if (converged) break;
    }
    for (int j = 0; j < 3; ++j) {
      u_next[j] = mass[j] * u_free[j] * sp / (mass[j] * sp + friction_impulse_max);
    }
  }

  BoxFriction friction;
  friction.fx_N = mass[0] * (u_next[0] - u_free[0]) / dt_s;
  friction.fy_N = mass[1] * (u_next[1] - u_free[1]) / dt_s;
  friction.torque_Nm = c * mass[2] * (u_next[2] - u_free[2]) / dt_s;

  s.vx_mps = u_next[0];
  s.vy_mps = u_next[1];
  s.yaw_rate_radps = u_next[2] / c;
  s.sticking = sticks;
  s.x_m += dt_s * s.vx_mps;
  s.y_m += dt_s * s.vy_mps;
  s.yaw_rad += dt_s * s.yaw_rate_radps;
  return friction;
}

}  // namespace locopush::sim
