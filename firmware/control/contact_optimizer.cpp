#include "firmware/control/contact_optimizer.hpp"

#include "firmware/control/push_limits.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/model/angles.hpp"

namespace locopush::control {

namespace {

bool finite_state(const BoxPlanarState& s) {
  return std::isfinite(s.yaw_rad) && std::isfinite(s.x_m) && std::isfinite(s.y_m) &&
         std::isfinite(s.yaw_rate_radps) && std::isfinite(s.vx_mps) && std::isfinite(s.vy_mps);
}

}  // namespace

template <int N>
void box_reference_from_path(const Path& path, double s_ref_m, double dt_s, double yaw_near_rad,
                             BoxReference<N>& ref, double speed_now_mps, double accel_mps2) {
  double s = s_ref_m;
  double yaw_prev = yaw_near_rad;
  for (int k = 0; k <= N; ++k) {
    const PathPoint pt = path.at(s);
    const bool at_end = s >= path.length();
    double speed = at_end ? 0.0 : pt.speed_mps;
    if (speed_now_mps >= 0.0) speed = std::min(speed, speed_now_mps + accel_mps2 * k * dt_s);
    BoxPlanarState& r = ref.at[k];
    r.x_m = pt.x_m;
    r.y_m = pt.y_m;
    r.yaw_rad = model::unwrap_near(pt.heading_rad, yaw_prev);
    r.vx_mps = speed * std::cos(pt.heading_rad);
    r.vy_mps = speed * std::sin(pt.heading_rad);
    yaw_prev = r.yaw_rad;
    s += speed * dt_s;
  }
  for (int k = 0; k < N; ++k) ref.at[k].yaw_rate_radps = (ref.at[k + 1].yaw_rad - ref.at[k].yaw_rad) / dt_s;
  ref.at[N].yaw_rate_radps = ref.at[N - 1].yaw_rate_radps;
}

template <int N>
bool steer_reference_to_path(BoxReference<N>& ref, double lateral_error_m, double lookahead_m,
                             double max_rad) {
  if (!std::isfinite(lateral_error_m) || !std::isfinite(lookahead_m) || !std::isfinite(max_rad) ||
      lookahead_m <= 0.0 || max_rad < 0.0) {
    return false;
  }
  const double delta = std::clamp(-std::atan(lateral_error_m / lookahead_m), -max_rad, max_rad);
  for (int k = 0; k <= N; ++k) ref.at[k].yaw_rad += delta;
  return true;
}

template <class Qp>
void ContactOptimizer<Qp>::configure(const BoxParams& box, const ContactOptimizerParams& params) {
  box_ = box;
  params_ = params;
  update_yaw_damping();
  have_plan_ = false;
}

template <class Qp>
bool ContactOptimizer<Qp>::set_mass_and_friction(double mass_kg, double mu) {
  if (!(std::isfinite(mass_kg) && std::isfinite(mu) && mass_kg > 0.0 && mu >= 0.0)) return false;
  box_.mass_kg = mass_kg;
  box_.mu = mu;
  update_yaw_damping();
  return true;
}

template <class Qp>
void ContactOptimizer<Qp>::update_yaw_damping() {
  // mu m g c^2 / I_z: the friction torque per unit yaw rate at unit speed.
  const double c = friction_moment_arm_m(box_.depth_m, box_.width_m);
  yaw_damping_ = std::isfinite(c) && box_.yaw_inertia_kgm2() > 0.0
                     ? box_.mu * box_.mass_kg * params_.gravity_mps2 * c * c / box_.yaw_inertia_kgm2()
                     : 0.0;
}

template <class Qp>
void ContactOptimizer<Qp>::linearisation_point(const BoxPlanarState& x0, const Reference& ref) {
  const double f_steady = box_.mu * box_.mass_kg * params_.gravity_mps2;
  if (!have_plan_) {
    for (int k = 0; k < N; ++k) {
      yaw_bar_[k] = k == 0 ? x0.yaw_rad : ref.at[k].yaw_rad;
      f_bar_[k] = f_steady;
      vx_bar_[k] = ref.at[k].vx_mps;
      vy_bar_[k] = ref.at[k].vy_mps;
      d_prev_[k] = 0.0;
    }
    return;
  }
  // The previous plan, moved forward by one solve period: value at k + sigma.
  const double sigma = std::clamp(params_.solve_period_s / params_.dt_s, 0.0, 1.0);
  for (int k = 0; k < N; ++k) {
    const int k1 = k + 1 < N ? k + 1 : N - 1;
    const BoxPlanarState& a = last_.predicted[k];
    const BoxPlanarState& b = last_.predicted[k + 1];
    yaw_bar_[k] = (1.0 - sigma) * a.yaw_rad + sigma * b.yaw_rad;
    vx_bar_[k] = (1.0 - sigma) * a.vx_mps + sigma * b.vx_mps;
    vy_bar_[k] = (1.0 - sigma) * a.vy_mps + sigma * b.vy_mps;
    f_bar_[k] = (1.0 - sigma) * last_.f_c_N[k] + sigma * last_.f_c_N[k1];
    d_prev_[k] = (1.0 - sigma) * last_.d_m[k] + sigma * last_.d_m[k1];
  }
  // The plan's yaw lives near the box's: keep the branch of the measured yaw.
  const double offset = model::unwrap_near(yaw_bar_[0], x0.yaw_rad) - yaw_bar_[0];
  for (double& y : yaw_bar_) y += offset;
}

template <class Qp>
void ContactOptimizer<Qp>::build(const BoxPlanarState& x0, const Reference& ref) {
  using VecX = Eigen::Matrix<double, 7, 1>;
  using MatXX = Eigen::Matrix<double, 7, 7>;
  using MatXU = Eigen::Matrix<double, 7, 2>;
  static_assert(Qp::nx == 7 && Qp::nu == 2, "stage 1 is the 7-state, 2-input box model");
  auto& p = problem_;
  const double dt = params_.dt_s;
  const double m = box_.mass_kg;
  const double izz = box_.yaw_inertia_kgm2();
  const double g = params_.gravity_mps2;
  const double f_steady = box_.mu * m * g;
  const double d_max = box_.d_max_m();

  p.x0 << x0.yaw_rad, x0.x_m, x0.y_m, x0.yaw_rate_radps, x0.vx_mps, x0.vy_mps, g;

  VecX q_diag;
  q_diag << params_.q_yaw, params_.q_pos, params_.q_pos, params_.q_yaw_rate, params_.q_vel,
      params_.q_vel, 0.0;
  const double r_change = have_plan_ ? params_.r_offset_change : 0.0;

  for (int k = 0; k < N; ++k) {
    // Friction opposes the planned velocity; a box at rest can only start along the push.
    const double speed = std::hypot(vx_bar_[k], vy_bar_[k]);
    const double hx = speed > params_.v_eps_mps ? vx_bar_[k] / speed : std::cos(yaw_bar_[k]);
    const double hy = speed > params_.v_eps_mps ? vy_bar_[k] / speed : std::sin(yaw_bar_[k]);

    MatXX Ac = MatXX::Zero();
    Ac(0, 3) = 1.0;
    Ac(1, 4) = 1.0;
    Ac(2, 5) = 1.0;
    Ac(4, 6) = -box_.mu * hx;
    Ac(5, 6) = -box_.mu * hy;
    MatXU Bc = MatXU::Zero();
    Bc(3, 1) = -f_bar_[k] / izz;
    Bc(4, 0) = std::cos(yaw_bar_[k]) / m;
    Bc(5, 0) = std::sin(yaw_bar_[k]) / m;
    // Exact zero-order hold: without the yaw friction A^3 = 0, so the series stops after the
    // square. The friction only damps the yaw rate (omega' = -b omega + u), a block of its own
    // (psi, omega), whose exact hold is written out below.
    const MatXX A2 = Ac * Ac;
    p.A[k] = MatXX::Identity() + Ac * dt + A2 * (0.5 * dt * dt);
    const MatXX gamma = MatXX::Identity() * dt + Ac * (0.5 * dt * dt) + A2 * (dt * dt * dt / 6.0);
    p.B[k] = gamma * Bc;
    p.c[k].setZero();
    if (params_.yaw_friction && yaw_damping_ > 0.0) {
      using S = typename Qp::State;
      using I = typename Qp::Input;
      const double b = yaw_damping_ / std::max(speed, params_.yaw_friction_speed_floor_mps);
      const double x = b * dt;
      // e1 = (1 - e^{-b dt}) / b, e2 = (dt - e1) / b, by series where b dt is small.
      const double e1 = x < 1e-4 ? dt * (1.0 - 0.5 * x) : -std::expm1(-x) / b;
      const double e2 = x < 1e-4 ? dt * dt * (0.5 - x / 6.0) : (dt - e1) / b;
      p.A[k](S::omega, S::omega) = 1.0 - b * e1;
      p.A[k](S::psi, S::omega) = e1;
      p.B[k](S::omega, I::d) = e1 * Bc(S::omega, I::d);
      p.B[k](S::psi, I::d) = e2 * Bc(S::omega, I::d);
    }

    const BoxPlanarState& r = ref.at[k];
    VecX x_ref;
    x_ref << r.yaw_rad, r.x_m, r.y_m, r.yaw_rate_radps, r.vx_mps, r.vy_mps, g;
    p.Q[k] = q_diag;
    p.q[k] = -q_diag.cwiseProduct(x_ref);
    p.R[k] << params_.r_force, params_.r_offset + r_change;
    p.r[k] << -params_.r_force * f_steady, -r_change * d_prev_[k];
    p.lbu[k][0] = 0.0;
    p.ubu[k][0] = params_.f_max_N;
    p.lbu[k][1] = -d_max;
    p.ubu[k][1] = d_max;
    if (std::isfinite(d_now_m_) && params_.d_rate_max_mps > 0.0) {
      const double d0 = std::clamp(d_now_m_, -d_max, d_max);
      const double reach = params_.d_rate_max_mps * (k + 1) * dt;
      p.lbu[k][1] = std::max(-d_max, d0 - reach);
      p.ubu[k][1] = std::min(d_max, d0 + reach);
    }
  }
  const BoxPlanarState& r = ref.at[N];
  VecX x_ref;
  x_ref << r.yaw_rad, r.x_m, r.y_m, r.yaw_rate_radps, r.vx_mps, r.vy_mps, g;
  p.Q[N] = params_.terminal_factor * q_diag;
  p.q[N] = -p.Q[N].cwiseProduct(x_ref);
}

template <class Qp>
PlanStatus ContactOptimizer<Qp>::solve(const BoxPlanarState& x0, const Reference& ref, Plan& plan) {
  plan.valid = false;
  if (!std::isfinite(params_.dt_s) || params_.dt_s <= 0.0 || params_.dt_s > 1.0) return PlanStatus::BadInput;
  if (!finite_state(x0)) return PlanStatus::BadInput;
  for (int k = 0; k <= N; ++k) {
    if (!finite_state(ref.at[k])) return PlanStatus::BadInput;
  }
  linearisation_point(x0, ref);
  build(x0, ref);

  mpc::QpOptions options;
  options.warm_start = have_plan_ ? mpc::WarmStart::Warm : mpc::WarmStart::Cold;
  options.shift_steps = std::clamp(params_.solve_period_s / params_.dt_s, 0.0, 1.0);
  plan.qp = Qp::solve(problem_, workspace_, options);
  if (plan.qp.status != mpc::QpStatus::Solved) {
    // Data the solver rejected are bad input; everything else is the solver's failure.
    have_plan_ = false;
    return plan.qp.status == mpc::QpStatus::BadInput ? PlanStatus::BadInput : PlanStatus::SolverFailed;
  }
  for (int k = 0; k <= N; ++k) {
    const auto& x = workspace_.state(k);
    BoxPlanarState& s = plan.predicted[k];
    using S = typename Qp::State;
    s.yaw_rad = x(S::psi);
    s.x_m = x(S::px);
    s.y_m = x(S::py);
    s.yaw_rate_radps = x(S::omega);
    s.vx_mps = x(S::vx);
    s.vy_mps = x(S::vy);
  }
  // The solver meets its bounds to within its primal tolerance (a few 1e-9 after a long
  // warm-started solve); the plan meets them exactly.
  // A solved problem has lbu <= ubu (setup() reports contradictory bounds as infeasible).
  constexpr int f_c = Qp::Input::f_c;
  constexpr int d = Qp::Input::d;
  for (int k = 0; k < N; ++k) {
    plan.f_c_N[k] = std::clamp(workspace_.input(k)(f_c), problem_.lbu[k][f_c], problem_.ubu[k][f_c]);
    plan.d_m[k] = std::clamp(workspace_.input(k)(d), problem_.lbu[k][d], problem_.ubu[k][d]);
  }
  plan.valid = true;
  last_ = plan;
  have_plan_ = true;
  return PlanStatus::Ok;
}

template void box_reference_from_path<Stage1Qp::N>(const Path&, double, double, double,
                                                   BoxReference<Stage1Qp::N>&, double, double);
template bool steer_reference_to_path<Stage1Qp::N>(BoxReference<Stage1Qp::N>&, double, double,
                                                   double);
template class ContactOptimizer<Stage1Qp>;

}  // namespace locopush::control
