#include "firmware/control/loco_mpc.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "firmware/model/angles.hpp"

namespace locopush::control {

namespace {

using VecX = Eigen::Matrix<double, Stage2Qp::nx, 1>;
using MatXX = Eigen::Matrix<double, Stage2Qp::nx, Stage2Qp::nx>;
using MatXU = Eigen::Matrix<double, Stage2Qp::nx, Stage2Qp::nu>;
using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d rot_z(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Matrix3d r;
  r << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return r;
}

Matrix3d rot_y(double pitch) {
  const double c = std::cos(pitch), s = std::sin(pitch);
  Matrix3d r;
  r << c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c;
  return r;
}

Matrix3d rot_x(double roll) {
  const double c = std::cos(roll), s = std::sin(roll);
  Matrix3d r;
  r << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return r;
}

Matrix3d skew(const Vector3d& v) {
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

bool finite(const Vector3d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

bool finite(const BoxPlanarState& s) {
  return std::isfinite(s.yaw_rad) && std::isfinite(s.x_m) && std::isfinite(s.y_m) &&
         std::isfinite(s.yaw_rate_radps) && std::isfinite(s.vx_mps) && std::isfinite(s.vy_mps);
}

template <int N>
bool input_finite(const LocoMpcInput<N>& in) {
  if (!finite(in.x0.rpy_rad) || !finite(in.x0.position_m) || !finite(in.x0.omega_world_radps) ||
      !finite(in.x0.velocity_mps)) {
    return false;
  }
  for (int i = 0; i < kNumLegs; ++i) {
    if (!finite(in.foot_world_m[i]) || !finite(in.hip_offset_body_m[i])) return false;
  }
  for (int k = 0; k <= N; ++k) {
    if (!finite(in.plan.box[k])) return false;
  }
  for (int k = 0; k < N; ++k) {
    if (!std::isfinite(in.plan.f_c_N[k]) || !std::isfinite(in.plan.d_m[k])) return false;
  }
  return true;
}

// The friction rows' entries of D_k, per foot i: rows 4i .. 4i + 3 ("fx - mu fz <= 0",
// "fx + mu fz >= 0", the same for fy), each with its tangential force and fz, in the order of
// build()'s friction_values. Their positions in Problem::D come from the generated d_index,
// a search over the declared pattern, so they are looked up once, at compile time.
struct FrictionEntries {
  int at[kNumLegs][8];
};

template <class Qp>
constexpr FrictionEntries friction_entries() {
  FrictionEntries e{};
  for (int i = 0; i < kNumLegs; ++i) {
    const int row = 4 * i;
    const int fx = 3 * i, fy = 3 * i + 1, fz = 3 * i + 2;
    const int rows[8] = {row, row, row + 1, row + 1, row + 2, row + 2, row + 3, row + 3};
    const int cols[8] = {fx, fz, fx, fz, fy, fz, fy, fz};
    for (int n = 0; n < 8; ++n) e.at[i][n] = Qp::d_index(rows[n], cols[n]);
  }
  return e;
}

constexpr bool all_declared(const FrictionEntries& e) {
  for (int i = 0; i < kNumLegs; ++i) {
    for (int n = 0; n < 8; ++n) {
      if (e.at[i][n] < 0) return false;
    }
  }
  return true;
}

}  // namespace

Vector3d trunk_reference_position(const BoxPlanarState& box, double d_m, double box_depth_m,
                                  const RobotParams& robot) {
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const double back = 0.5 * box_depth_m + robot.head_reach_m;
  return {box.x_m - back * c - d_m * s, box.y_m - back * s + d_m * c, robot.stand_height_m};
}

template <class Qp>
void LocoMpc<Qp>::configure(const RobotParams& robot, const BoxParams& box, const LocoMpcParams& params) {
  robot_ = robot;
  box_ = box;
  params_ = params;
  have_solution_ = false;
}

template <class Qp>
void LocoMpc<Qp>::build(const Input& in, Output& out) {
  static_assert(Qp::nx == 12 && Qp::nu == 12, "stage 2 is the 12-state SRBD with four feet");
  auto& p = problem_;
  const double dt = params_.dt_s;
  const double m = robot_.mass_kg;
  const double g = params_.gravity_mps2;
  const double mu = params_.mu_foot;
  const Matrix3d I_body = robot_.inertia_diag_kgm2.asDiagonal();
  static constexpr FrictionEntries kFriction = friction_entries<Qp>();
  static_assert(all_declared(kFriction), "the friction rows' entries are in D's declared pattern");
  const double friction_values[8] = {1.0, -mu, 1.0, mu, 1.0, -mu, 1.0, mu};

  p.x0 << in.x0.rpy_rad, in.x0.position_m, in.x0.omega_world_radps, in.x0.velocity_mps;

  VecX q_diag;
  q_diag << params_.q_roll_pitch, params_.q_roll_pitch, params_.q_yaw, params_.q_pxy, params_.q_pxy,
      params_.q_pz, params_.q_omega, params_.q_omega, params_.q_omega_z, params_.q_vxy,
      params_.q_vxy, params_.q_vz;

  // References: the trunk behind the planned contact point, yaw along the box.
  double yaw_prev = in.x0.rpy_rad.z();
  for (int k = 0; k <= N; ++k) {
    const BoxPlanarState& b = in.plan.box[k];
    const double d = in.plan.d_m[k < N ? k : N - 1];
    const double reach = params_.max_yaw_ref_rate_radps * (k + 1) * dt;
    const double yaw0 = in.x0.rpy_rad.z();
    const double yaw = std::clamp(model::unwrap_near(b.yaw_rad, yaw_prev), yaw0 - reach, yaw0 + reach);
    yaw_prev = yaw;
    BoxPlanarState b_unwrapped = b;
    b_unwrapped.yaw_rad = yaw;
    VecX& r = out.reference[k];
    r << 0.0, 0.0, yaw, trunk_reference_position(b_unwrapped, d, box_.depth_m, robot_), 0.0, 0.0,
        b.yaw_rate_radps, b.vx_mps, b.vy_mps, 0.0;
  }

  // Velocities consistent with the reference positions (the box's motion plus the change of
  // the contact offset), by differences along the horizon.
  using S = typename Qp::State;
  for (int k = 0; k < N; ++k) {
    VecX& r = out.reference[k];
    r.template segment<3>(S::vx) = (out.reference[k + 1].template segment<3>(S::px) - r.template segment<3>(S::px)) / dt;
    r(S::vz) = 0.0;  // stand height is constant
    r(S::wz) = (out.reference[k + 1](S::yaw) - r(S::yaw)) / dt;
  }
  out.reference[N].template segment<4>(S::wz) = out.reference[N - 1].template segment<4>(S::wz);
  static_assert(S::wz + 4 == Qp::nx, "wz, vx, vy, vz end the state");

  // The centre of mass to the contact point on the head, and from the trunk origin to the
  // centre of mass, world axes, at the attitude measured now.
  const Matrix3d R0 = rot_z(in.x0.rpy_rad.z()) * rot_y(in.x0.rpy_rad.y()) * rot_x(in.x0.rpy_rad.x());
  const Vector3d com_lever = R0 * robot_.com_offset_body_m;
  const Vector3d head_lever = R0 * Vector3d(robot_.head_reach_m, 0.0, 0.0) - com_lever;

  bool lifted[kNumLegs] = {false, false, false, false};
  for (int k = 0; k < N; ++k) {
    const VecX& ref = out.reference[k];
    const double yaw = ref(S::yaw);
    const Vector3d p_ref = ref.template segment<3>(S::px);
    // Lever arms about where the trunk will be: its measured position now, carried along with
    // the reference's motion. (About the reference itself, a centimetre of tracking error
    // times the weight on a foot is a roll torque error the trunk's small inertia amplifies.)
    const Vector3d p_lin = in.x0.position_m + (p_ref - out.reference[0].template segment<3>(S::px));
    const Matrix3d Rz = rot_z(yaw);
    const Matrix3d I_world_inv = (Rz * I_body * Rz.transpose()).inverse();

    MatXU Bc = MatXU::Zero();
    VecX cc = VecX::Zero();
    const double box_yaw = in.plan.box[k].yaw_rad;
    const Vector3d reaction(-in.plan.f_c_N[k] * std::cos(box_yaw), -in.plan.f_c_N[k] * std::sin(box_yaw),
                            0.0);
    cc.template segment<3>(9) = reaction / m - Vector3d(0.0, 0.0, g);
    // The reaction acts at the head, not at the centre of mass: its moment about the trunk,
    // with the head where the present attitude puts it (a nose-down trunk lowers the head, and
    // the push then pitches it further down: left out, that moment tipped the trunk 0.5 rad).
    cc.template segment<3>(6) = I_world_inv * head_lever.cross(reaction);

    for (int i = 0; i < kNumLegs; ++i) {
      const bool stance = in.contact[k][i];
      if (!stance) lifted[i] = true;
      for (int j = 0; j < 3; ++j) {
        p.lbu[k][3 * i + j] = 0.0;
        p.ubu[k][3 * i + j] = 0.0;
      }
      // Friction rows (row order per foot: fx - mu fz <= 0, fx + mu fz >= 0, same for fy).
      for (int n = 0; n < 8; ++n) p.D[k][kFriction.at[i][n]] = friction_values[n];
      for (int row = 4 * i; row < 4 * i + 4; ++row) {
        const bool upper = (row % 2) == 0;
        p.lb[k][row] = upper ? -mpc::kNoBound : 0.0;
        p.ub[k][row] = upper ? 0.0 : mpc::kNoBound;
      }
      if (!stance) continue;

      p.lbu[k][3 * i + 0] = -mpc::kNoBound;
      p.ubu[k][3 * i + 0] = mpc::kNoBound;
      p.lbu[k][3 * i + 1] = -mpc::kNoBound;
      p.ubu[k][3 * i + 1] = mpc::kNoBound;
      p.lbu[k][3 * i + 2] = params_.fz_min_N;
      p.ubu[k][3 * i + 2] = params_.fz_max_N;
      // Where this foot stands at step k: still where it is, or where it lands after a swing.
      Vector3d foot = in.foot_world_m[i];
      if (lifted[i]) {
        foot = p_lin + Rz * in.hip_offset_body_m[i];
        foot.z() = robot_.foot_ground_z_m;
      }
      Bc.block<3, 3>(6, 3 * i) = I_world_inv * skew(foot - p_lin - com_lever);
      Bc.block<3, 3>(9, 3 * i) = Matrix3d::Identity() / m;
    }

    // Exact zero-order-hold discretisation, A = e^{Ac dt}, Gamma = int_0^dt e^{Ac s} ds, from
    // Ac's structure: its only nonzero blocks are Rz^T (attitude from angular velocity) and I
    // (position from velocity), so Ac^2 = 0. Bc and cc (gravity included) are zero outside
    // rows 6..11, which Ac maps to rows 0..5, so
    //   B = Gamma Bc: rows 0..2 = dt^2/2 Rz^T Bc(6..8), rows 3..5 = dt^2/2 Bc(9..11),
    //                 rows 6..11 = dt Bc(6..11); and the same for c.
    // (General products of the full matrices here cost a sixth of stage 2's time, with 13 states.)
    const double h2 = 0.5 * dt * dt;
    MatXX& A = p.A[k];
    A.setIdentity();
    A.template block<3, 3>(0, 6) = Rz.transpose() * dt;
    A.template block<3, 3>(3, 9) = Matrix3d::Identity() * dt;
    auto& B = p.B[k];
    B.template block<3, 12>(0, 0).noalias() = (h2 * Rz.transpose()).lazyProduct(Bc.template block<3, 12>(6, 0));
    B.template block<3, 12>(3, 0) = h2 * Bc.template block<3, 12>(9, 0);
    B.template block<6, 12>(6, 0) = dt * Bc.template block<6, 12>(6, 0);
    VecX& c = p.c[k];
    c.template segment<3>(0).noalias() = (h2 * Rz.transpose()).lazyProduct(cc.template segment<3>(6));
    c.template segment<3>(3) = h2 * cc.template segment<3>(9);
    c.template segment<6>(6) = dt * cc.template segment<6>(6);

    p.Q[k] = q_diag;
    p.q[k] = -q_diag.cwiseProduct(ref);
    p.R[k].setConstant(params_.r_force);
    p.r[k].setZero();
  }
  p.Q[N] = params_.terminal_factor * q_diag;
  p.q[N] = -p.Q[N].cwiseProduct(out.reference[N]);
}

template <class Qp>
LocoStatus LocoMpc<Qp>::solve(const Input& in, Output& out) {
  const LocoStatus st = begin(in, out);
  return st == LocoStatus::InProgress ? resume(Qp::Workspace::kMaxIterations, out) : st;
}

template <class Qp>
LocoStatus LocoMpc<Qp>::begin(const Input& in, Output& out) {
  out.valid = false;
  if (!std::isfinite(params_.dt_s) || params_.dt_s <= 0.0 || params_.dt_s > 1.0) return LocoStatus::BadInput;
  if (!input_finite(in)) return LocoStatus::BadInput;
  build(in, out);
  mpc::QpOptions options;
  options.warm_start = have_solution_ ? mpc::WarmStart::Warm : mpc::WarmStart::Cold;
  options.shift_steps = params_.solve_period_s / params_.dt_s < 1.0 ? params_.solve_period_s / params_.dt_s : 1.0;
  if (!workspace_.begin(problem_, options)) return finish(out);
  return LocoStatus::InProgress;
}

template <class Qp>
LocoStatus LocoMpc<Qp>::resume(int max_iterations, Output& out) {
  if (!workspace_.in_progress()) return out.valid ? LocoStatus::Ok : LocoStatus::SolverFailed;
  if (!workspace_.iterate(problem_, max_iterations)) return LocoStatus::InProgress;
  return finish(out);
}

template <class Qp>
LocoStatus LocoMpc<Qp>::finish(Output& out) {
  out.qp = workspace_.result();
  if (out.qp.status != mpc::QpStatus::Solved) {
    have_solution_ = false;
    return out.qp.status == mpc::QpStatus::BadInput ? LocoStatus::BadInput : LocoStatus::SolverFailed;
  }
  for (int k = 0; k <= N; ++k) out.predicted[k] = workspace_.state(k);
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < kNumLegs; ++i) out.grf_world_N[k][i] = workspace_.input(k).template segment<3>(3 * i);
  }
  out.valid = true;
  have_solution_ = true;
  return LocoStatus::Ok;
}

template class LocoMpc<Stage2Qp>;

}  // namespace locopush::control
