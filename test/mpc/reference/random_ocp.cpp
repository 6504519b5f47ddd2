// Random OcpProblem generators (see random_ocp.hpp). Models follow SPEC section 2:
//   stage 1:  psi' = omega, p' = v, omega' = -(fbar_c/I_z) d, v' = e1(psibar) f_c/m_b - mu h g, g' = 0
//   stage 2:  Theta' = Rz(yaw)' omega, p' = v, omega' = I_W^-1 sum (r_i - p) x f_i,
//             v' = sum f_i/m + g e_z - (f_c/m) e1(psi_box), g' = 0
// both discretised exactly (zero-order hold, nilpotent A_c) per horizon step.
#include "test/mpc/reference/random_ocp.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace locopush::test {

namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : eng_(splitmix64(seed)) {}
  /// Uniform in [0, 1).
  double unit() { return static_cast<double>(eng_() >> 11) * (1.0 / 9007199254740992.0); }
  double uni(double a, double b) { return a + (b - a) * unit(); }
  bool coin(double p_true) { return unit() < p_true; }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(eng_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  double sign() { return coin(0.5) ? 1.0 : -1.0; }

 private:
  std::mt19937_64 eng_;
};

Matrix3d rot_z(double yaw) {
  Matrix3d R;
  const double c = std::cos(yaw), s = std::sin(yaw);
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return R;
}

Matrix3d skew(const Vector3d& v) {
  Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Vector2d e1(double psi) { return Vector2d(std::cos(psi), std::sin(psi)); }

// ---------------------------------------------------------------------------------------------
// A smooth planar path: yaw(t) = yaw0 + Om t + Ay sin(wy t + phy), speed(t) = s0 + As sin(ws t + phs)
// along the heading plus a small lateral speed; position integrated on a 1 ms grid.

class Path {
 public:
  Path(Rng& rng, double t_end, double max_speed, double max_turn) {
    yaw0_ = rng.uni(-kPi, kPi);
    om_ = rng.uni(-max_turn, max_turn);
    ay_ = rng.uni(0.0, 0.3);
    wy_ = rng.uni(0.5, 2.0);
    phy_ = rng.uni(0.0, 2.0 * kPi);
    s0_ = rng.uni(0.3, 0.7) * max_speed;
    as_ = rng.uni(0.0, 0.3) * max_speed;
    ws_ = rng.uni(0.5, 2.0);
    phs_ = rng.uni(0.0, 2.0 * kPi);
    lat_ = rng.uni(-0.1, 0.1) * max_speed;
    p0_ = Vector2d(rng.uni(-1.0, 1.0), rng.uni(-1.0, 1.0));
    const int n = static_cast<int>(std::ceil(t_end / kGrid)) + 2;
    pos_.resize(static_cast<size_t>(n));
    pos_[0] = p0_;
    for (int i = 0; i + 1 < n; ++i) pos_[static_cast<size_t>(i + 1)] = pos_[static_cast<size_t>(i)] + kGrid * velocity((i + 0.5) * kGrid);
  }
  double yaw(double t) const { return yaw0_ + om_ * t + ay_ * std::sin(wy_ * t + phy_); }
  double yaw_rate(double t) const { return om_ + ay_ * wy_ * std::cos(wy_ * t + phy_); }
  double speed(double t) const { return s0_ + as_ * std::sin(ws_ * t + phs_); }
  Vector2d velocity(double t) const {
    const double y = yaw(t);
    return speed(t) * e1(y) + lat_ * Vector2d(-std::sin(y), std::cos(y));
  }
  Vector2d position(double t) const {
    const double x = std::max(0.0, t / kGrid);
    const size_t i = std::min(static_cast<size_t>(x), pos_.size() - 2);
    const double f = std::min(1.0, x - static_cast<double>(i));
    return (1.0 - f) * pos_[i] + f * pos_[i + 1];
  }

 private:
  static constexpr double kGrid = 1e-3;
  double yaw0_, om_, ay_, wy_, phy_, s0_, as_, ws_, phs_, lat_;
  Vector2d p0_;
  std::vector<Vector2d> pos_;
};

// ---------------------------------------------------------------------------------------------
// Stage 1

struct Stage1Params {
  double m = 5.0, a = 0.4, b = 0.4, Iz = 0.0, mu = 0.3, f_max = 60.0, d_max = 0.15;
  VectorXd qdiag, qNdiag, rdiag;
};

struct Stage1Step {
  double psibar = 0.0, fbar = 0.0;
  Vector2d vbar = Vector2d::Zero();
  VectorXd c = VectorXd::Zero(kStage1Nx);  ///< extra discrete affine term
};

Stage1Params random_stage1_params(Rng& rng, bool active) {
  Stage1Params s;
  s.m = rng.uni(4.5, 5.5);
  s.a = 0.4;
  s.b = 0.4;
  s.Iz = s.m * (s.a * s.a + s.b * s.b) / 12.0;
  s.mu = rng.uni(0.2, 0.5);
  s.f_max = rng.uni(55.0, 65.0);
  s.d_max = 0.15;
  s.qdiag = VectorXd::Zero(kStage1Nx);
  s.qdiag << rng.uni(10.0, 100.0), rng.uni(100.0, 1000.0), rng.uni(100.0, 1000.0),
      rng.coin(0.3) ? 0.0 : rng.uni(0.1, 1.0), rng.uni(1.0, 10.0), rng.uni(1.0, 10.0), 0.0;
  s.qNdiag = rng.uni(1.0, 5.0) * s.qdiag;
  s.rdiag = VectorXd::Zero(kStage1Nu);
  s.rdiag << rng.uni(1e-4, 1e-3), active ? rng.uni(10.0, 50.0) : rng.uni(1.0, 10.0);
  return s;
}

OcpProblem build_stage1(const Stage1Params& prm, const std::vector<Stage1Step>& steps,
                        const std::vector<VectorXd>& x_ref, const std::vector<VectorXd>& u_ref,
                        const std::vector<VectorXd>& r_noise, const VectorXd& x0) {
  OcpProblem p;
  p.resize(kStageHorizon, kStage1Nx, kStage1Nu, 0, 0);
  p.x0 = x0;
  for (int k = 0; k < p.N; ++k) {
    const Stage1Step& st = steps[static_cast<size_t>(k)];
    const double vn = st.vbar.norm();
    const Vector2d h = vn >= 1e-3 ? Vector2d(st.vbar / vn) : e1(st.psibar);
    MatrixXd Ac = MatrixXd::Zero(kStage1Nx, kStage1Nx);
    Ac(0, 3) = 1.0;
    Ac(1, 4) = 1.0;
    Ac(2, 5) = 1.0;
    Ac(4, 6) = -prm.mu * h.x();
    Ac(5, 6) = -prm.mu * h.y();
    MatrixXd Bc = MatrixXd::Zero(kStage1Nx, kStage1Nu);
    Bc(3, 1) = -st.fbar / prm.Iz;
    Bc(4, 0) = std::cos(st.psibar) / prm.m;
    Bc(5, 0) = std::sin(st.psibar) / prm.m;
    VectorXd c;
    zoh_nilpotent(Ac, Bc, VectorXd::Zero(kStage1Nx), kStageDt, p.A[k], p.B[k], c);
    p.c[k] = c + st.c;
    p.Q[k] = prm.qdiag.asDiagonal();
    p.R[k] = prm.rdiag.asDiagonal();
    p.q[k] = -(p.Q[k] * x_ref[static_cast<size_t>(k)]);
    p.r[k] = -(p.R[k] * u_ref[static_cast<size_t>(k)]) + r_noise[static_cast<size_t>(k)];
    p.lbu[k] << 0.0, -prm.d_max;
    p.ubu[k] << prm.f_max, prm.d_max;
  }
  p.Q[p.N] = prm.qNdiag.asDiagonal();
  p.q[p.N] = -(p.Q[p.N] * x_ref[static_cast<size_t>(p.N)]);
  return p;
}

VectorXd box_state(double psi, const Vector2d& pos, double omega, const Vector2d& vel) {
  VectorXd x(kStage1Nx);
  x << psi, pos.x(), pos.y(), omega, vel.x(), vel.y(), kGravity;
  return x;
}

// ---------------------------------------------------------------------------------------------
// Stage 2

struct Stage2Params {
  double m = 12.0;
  Vector3d inertia = Vector3d(0.0168, 0.0565, 0.064);
  double mu = 0.6, f_min = 5.0, f_max = 200.0;
  VectorXd qdiag, qNdiag, rdiag;
};

struct Stage2Step {
  double yaw = 0.0;                     ///< linearisation yaw (previous plan)
  std::array<bool, 4> stance{};         ///< FR, FL, RR, RL
  std::array<Vector3d, 4> lever{};      ///< r_i - p at this step (world frame)
  double f_c = 0.0, psi_box = 0.0;      ///< predicted pushing force and box heading
};

// Hip positions in the body frame (+-0.18, +-0.13), order FR, FL, RR, RL.
const std::array<Vector2d, 4> kHips = {Vector2d(0.18, -0.13), Vector2d(0.18, 0.13),
                                       Vector2d(-0.18, -0.13), Vector2d(-0.18, 0.13)};
// Trot pairs: pair 0 = {FR, RL}, pair 1 = {FL, RR}.
constexpr std::array<int, 4> kPairOfFoot = {0, 1, 1, 0};

Stage2Params random_stage2_params(Rng& rng, bool aggressive) {
  Stage2Params s;
  s.m = rng.uni(11.5, 12.5);
  s.mu = aggressive ? rng.uni(0.25, 0.35) : rng.uni(0.4, 0.8);
  s.f_min = aggressive ? rng.uni(5.0, 10.0) : rng.uni(0.0, 10.0);
  s.f_max = aggressive ? rng.uni(150.0, 170.0) : rng.uni(150.0, 250.0);
  s.qdiag = VectorXd::Zero(kStage2Nx);
  for (int i = 0; i < 3; ++i) s.qdiag(i) = rng.uni(10.0, 50.0);
  s.qdiag(3) = rng.uni(50.0, 500.0);
  s.qdiag(4) = rng.uni(50.0, 500.0);
  s.qdiag(5) = rng.uni(40.0, 60.0);
  for (int i = 6; i < 9; ++i) s.qdiag(i) = rng.uni(0.1, 1.0);
  for (int i = 9; i < 12; ++i) s.qdiag(i) = rng.uni(1.0, 10.0);
  s.qNdiag = rng.uni(1.0, 5.0) * s.qdiag;
  s.rdiag = VectorXd::Zero(kStage2Nu);
  for (int i = 0; i < kStage2Nu; ++i) s.rdiag(i) = rng.uni(1e-5, 1e-4);
  return s;
}

OcpProblem build_stage2(const Stage2Params& prm, const std::vector<Stage2Step>& steps,
                        const std::vector<VectorXd>& x_ref, const VectorXd& x0) {
  OcpProblem p;
  p.resize(kStageHorizon, kStage2Nx, kStage2Nu, kStage2Nc, 0);
  p.x0 = x0;
  const Matrix3d inv_body = prm.inertia.cwiseInverse().asDiagonal();
  for (int k = 0; k < p.N; ++k) {
    const Stage2Step& st = steps[static_cast<size_t>(k)];
    const Matrix3d Rz = rot_z(st.yaw);
    const Matrix3d inv_world = Rz * inv_body * Rz.transpose();
    MatrixXd Ac = MatrixXd::Zero(kStage2Nx, kStage2Nx);
    Ac.block<3, 3>(0, 6) = Rz.transpose();
    Ac.block<3, 3>(3, 9) = Matrix3d::Identity();
    MatrixXd Bc = MatrixXd::Zero(kStage2Nx, kStage2Nu);
    for (int i = 0; i < 4; ++i) {
      Bc.block<3, 3>(6, 3 * i) = inv_world * skew(st.lever[static_cast<size_t>(i)]);
      Bc.block<3, 3>(9, 3 * i) = Matrix3d::Identity() / prm.m;
    }
    VectorXd cc = VectorXd::Zero(kStage2Nx);
    cc.segment<2>(9) = -(st.f_c / prm.m) * e1(st.psi_box);
    cc(11) = -kGravity;
    zoh_nilpotent(Ac, Bc, cc, kStageDt, p.A[k], p.B[k], p.c[k]);

    p.Q[k] = prm.qdiag.asDiagonal();
    p.R[k] = prm.rdiag.asDiagonal();
    p.q[k] = -(p.Q[k] * x_ref[static_cast<size_t>(k)]);
    int n_stance = 0;
    for (bool s : st.stance) n_stance += s ? 1 : 0;
    VectorXd u_ref = VectorXd::Zero(kStage2Nu);
    for (int i = 0; i < 4; ++i) {
      const bool stance = st.stance[static_cast<size_t>(i)];
      if (stance) u_ref(3 * i + 2) = prm.m * kGravity / n_stance;
      // Friction pyramid rows, four per foot.
      p.D[k](4 * i + 0, 3 * i) = 1.0;
      p.D[k](4 * i + 0, 3 * i + 2) = -prm.mu;
      p.lb[k](4 * i + 0) = -kNoBound;
      p.ub[k](4 * i + 0) = 0.0;
      p.D[k](4 * i + 1, 3 * i) = 1.0;
      p.D[k](4 * i + 1, 3 * i + 2) = prm.mu;
      p.lb[k](4 * i + 1) = 0.0;
      p.ub[k](4 * i + 1) = kNoBound;
      p.D[k](4 * i + 2, 3 * i + 1) = 1.0;
      p.D[k](4 * i + 2, 3 * i + 2) = -prm.mu;
      p.lb[k](4 * i + 2) = -kNoBound;
      p.ub[k](4 * i + 2) = 0.0;
      p.D[k](4 * i + 3, 3 * i + 1) = 1.0;
      p.D[k](4 * i + 3, 3 * i + 2) = prm.mu;
      p.lb[k](4 * i + 3) = 0.0;
      p.ub[k](4 * i + 3) = kNoBound;
      if (stance) {
        p.lbu[k].segment<3>(3 * i) << -kNoBound, -kNoBound, prm.f_min;
        p.ubu[k].segment<3>(3 * i) << kNoBound, kNoBound, prm.f_max;
      } else {
        p.lbu[k].segment<3>(3 * i).setZero();
        p.ubu[k].segment<3>(3 * i).setZero();
      }
    }
    p.r[k] = -(p.R[k] * u_ref);
  }
  p.Q[p.N] = prm.qNdiag.asDiagonal();
  p.q[p.N] = -(p.Q[p.N] * x_ref[static_cast<size_t>(p.N)]);
  return p;
}

VectorXd robot_state(const Vector3d& theta, const Vector3d& pos, const Vector3d& omega,
                     const Vector3d& vel) {
  VectorXd x(kStage2Nx);
  x << theta, pos, omega, vel;
  return x;
}

/// Foothold of a stance: under the hip at mid-stance, perturbed, on the ground (z = 0).
Vector3d foothold(const Vector2d& body_mid, double yaw_mid, int foot, const Vector2d& perturb) {
  const Matrix3d Rz = rot_z(yaw_mid);
  const Vector3d off = Rz * Vector3d(kHips[static_cast<size_t>(foot)].x() + perturb.x(),
                                     kHips[static_cast<size_t>(foot)].y() + perturb.y(), 0.0);
  return Vector3d(body_mid.x() + off.x(), body_mid.y() + off.y(), 0.0);
}

/// Lever arm of a swing foot (its force is fixed to zero; any plausible value will do).
Vector3d nominal_lever(double yaw, int foot, double height) {
  return rot_z(yaw) * Vector3d(kHips[static_cast<size_t>(foot)].x(), kHips[static_cast<size_t>(foot)].y(), -height);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

void zoh_nilpotent(const MatrixXd& Ac, const MatrixXd& Bc, const VectorXd& cc, double dt, MatrixXd& A,
                   MatrixXd& B, VectorXd& c) {
  const Eigen::Index n = Ac.rows();
  // Gamma = sum_k Ac^k dt^(k+1)/(k+1)!,  A = I + Ac Gamma.
  MatrixXd power = MatrixXd::Identity(n, n);
  MatrixXd gamma = MatrixXd::Zero(n, n);
  double coeff = dt;  // dt^(k+1)/(k+1)!
  bool terminated = false;
  for (Eigen::Index k = 0; k <= n; ++k) {
    if (power.isZero(0.0)) {
      terminated = true;
      break;
    }
    gamma += coeff * power;
    power = (power * Ac).eval();
    coeff *= dt / static_cast<double>(k + 2);
  }
  if (!terminated) throw std::invalid_argument("zoh_nilpotent: Ac is not nilpotent");
  A = MatrixXd::Identity(n, n) + Ac * gamma;
  B = gamma * Bc;
  c = gamma * cc;
}

std::vector<std::array<bool, 4>> stage2_stance(const OcpProblem& p) {
  std::vector<std::array<bool, 4>> out(static_cast<size_t>(p.N));
  for (int k = 0; k < p.N; ++k) {
    for (int i = 0; i < 4; ++i) {
      bool swing = true;
      for (int j = 0; j < 3; ++j) {
        swing = swing && p.lbu[k](3 * i + j) == 0.0 && p.ubu[k](3 * i + j) == 0.0;
      }
      out[static_cast<size_t>(k)][static_cast<size_t>(i)] = !swing;
    }
  }
  return out;
}

OcpProblem random_stage1(std::uint64_t seed, Stage1Variant variant) {
  Rng rng(seed ^ 0x5151000000000001ull);
  const bool active = variant == Stage1Variant::ActiveBounds;
  const Stage1Params prm = random_stage1_params(rng, active);
  const int N = kStageHorizon;

  // A random previous plan: heading with a constant turn rate plus jitter, speed profile
  // (sometimes starting from rest, where h falls back to e1(psibar)), force profile.
  const double psi0 = rng.uni(-kPi, kPi);
  const double turn = rng.uni(-0.5, 0.5);
  const bool from_rest = rng.coin(0.2);
  const double speed = rng.uni(0.05, 0.4);
  const double f0 = rng.uni(5.0, 50.0), f1 = rng.uni(5.0, 50.0);
  std::vector<Stage1Step> steps(static_cast<size_t>(N));
  for (int k = 0; k < N; ++k) {
    Stage1Step& st = steps[static_cast<size_t>(k)];
    st.psibar = psi0 + turn * k * kStageDt + rng.uni(-0.01, 0.01);
    st.fbar = f0 + (f1 - f0) * k / (N - 1.0) + rng.uni(-2.0, 2.0);
    const double sp = from_rest ? (k == 0 ? 0.0 : speed * k / (N - 1.0)) : speed + rng.uni(-0.02, 0.02);
    st.vbar = sp * e1(st.psibar + rng.uni(-0.1, 0.1));
    if (variant == Stage1Variant::AffineTerm) {
      for (int i = 0; i < kStage1Nx - 1; ++i) st.c(i) = rng.uni(-1e-3, 1e-3);
    }
  }

  const Vector2d p0(rng.uni(-1.0, 1.0), rng.uni(-1.0, 1.0));
  const VectorXd x0 = box_state(steps[0].psibar + rng.uni(-0.02, 0.02), p0, turn + rng.uni(-0.05, 0.05),
                                steps[0].vbar + Vector2d(rng.uni(-0.02, 0.02), rng.uni(-0.02, 0.02)));

  // Reference: along the plan's heading at a reference speed; in the ActiveBounds variant far
  // ahead (f_c -> F_max) or behind (f_c -> 0), with a yaw offset and d references beyond the
  // bounds (d -> +-d_max).
  double ref_speed = speed + rng.uni(-0.05, 0.05);
  double lead = rng.uni(-0.02, 0.05);
  double yaw_offset = rng.uni(-0.05, 0.05);
  double d_ref = rng.uni(-0.05, 0.05);
  if (active) {
    const bool ahead = rng.coin(0.6);
    ref_speed = ahead ? rng.uni(1.0, 2.0) : -rng.uni(0.2, 0.5);
    lead = ahead ? rng.uni(0.3, 0.8) : -rng.uni(0.2, 0.5);
    yaw_offset = rng.sign() * rng.uni(0.3, 0.8);
    d_ref = rng.sign() * rng.uni(0.3, 0.6);
  }
  std::vector<VectorXd> x_ref, u_ref, r_noise;
  for (int k = 0; k <= N; ++k) {
    const double t = k * kStageDt;
    const double psi_r = psi0 + turn * t + yaw_offset;
    const Vector2d pos_r = p0 + (lead + ref_speed * t) * e1(psi0 + turn * t);
    x_ref.push_back(box_state(psi_r, pos_r, turn, ref_speed * e1(psi_r)));
    if (k < N) {
      VectorXd u(kStage1Nu);
      u << (active ? (ref_speed > 0 ? 1.5 * prm.f_max : -20.0) : prm.mu * prm.m * kGravity + rng.uni(-3.0, 3.0)),
          d_ref + rng.uni(-0.01, 0.01);
      u_ref.push_back(u);
      VectorXd rn(kStage1Nu);
      rn << rng.uni(-1e-3, 1e-3), rng.uni(-1e-2, 1e-2);
      r_noise.push_back(rn);
    }
  }
  return build_stage1(prm, steps, x_ref, u_ref, r_noise, x0);
}

OcpProblem random_stage2(std::uint64_t seed, Stage2Variant variant) {
  Rng rng(seed ^ 0x5252000000000002ull);
  const bool aggressive = variant == Stage2Variant::ManyActiveFriction;
  const Stage2Params prm = random_stage2_params(rng, aggressive);
  const int N = kStageHorizon;
  const double height = rng.uni(0.28, 0.30);

  // Previous plan of the body: heading with a turn rate, forward and lateral speed.
  const double yaw0 = rng.uni(-kPi, kPi);
  const double turn = aggressive ? rng.uni(-1.5, 1.5) : rng.uni(-0.5, 0.5);
  const double v_fwd = rng.uni(0.0, 0.5), v_lat = rng.uni(-0.1, 0.1);
  std::vector<double> yaw(static_cast<size_t>(N + 1));
  std::vector<Vector3d> pos(static_cast<size_t>(N + 1)), vel(static_cast<size_t>(N + 1));
  pos[0] = Vector3d(rng.uni(-1.0, 1.0), rng.uni(-1.0, 1.0), height);
  for (int k = 0; k <= N; ++k) {
    yaw[static_cast<size_t>(k)] = yaw0 + turn * k * kStageDt;
    vel[static_cast<size_t>(k)] = rot_z(yaw[static_cast<size_t>(k)]) * Vector3d(v_fwd, v_lat, 0.0);
    if (k > 0) pos[static_cast<size_t>(k)] = pos[static_cast<size_t>(k - 1)] + kStageDt * vel[static_cast<size_t>(k - 1)];
  }

  // Contact schedule.
  std::vector<std::array<bool, 4>> stance(static_cast<size_t>(N));
  if (variant == Stage2Variant::FourStance) {
    for (auto& s : stance) s = {true, true, true, true};
  } else if (variant == Stage2Variant::ChangingContacts) {
    // Segments of random length 1..4 alternating between the pairs, sometimes a four-foot
    // transition segment; the first segment is one step long half of the time, so the
    // pattern switches right after the first step.
    int pair = rng.integer(0, 1);
    int k = 0;
    bool first = true;
    while (k < N) {
      const int len = (first && rng.coin(0.5)) ? 1 : rng.integer(1, 4);
      const bool four = !first && rng.coin(0.15);
      for (int j = 0; j < len && k < N; ++j, ++k) {
        for (int i = 0; i < 4; ++i) stance[static_cast<size_t>(k)][static_cast<size_t>(i)] = four || kPairOfFoot[static_cast<size_t>(i)] == pair;
      }
      if (!four) pair = 1 - pair;
      first = false;
    }
  } else {
    // Trot, duty 0.5 over the 10-step cycle, random phase offset.
    const double phase = rng.unit();
    for (int k = 0; k < N; ++k) {
      const double cyc = phase + (k + 0.5) / N;
      const int pair = (cyc - std::floor(cyc)) < 0.5 ? 0 : 1;
      for (int i = 0; i < 4; ++i) stance[static_cast<size_t>(k)][static_cast<size_t>(i)] = kPairOfFoot[static_cast<size_t>(i)] == pair;
    }
  }

  // Footholds: one per contiguous stance segment of each foot, under the hip at mid-segment.
  std::vector<Stage2Step> steps(static_cast<size_t>(N));
  for (int i = 0; i < 4; ++i) {
    int k = 0;
    while (k < N) {
      if (!stance[static_cast<size_t>(k)][static_cast<size_t>(i)]) {
        steps[static_cast<size_t>(k)].lever[static_cast<size_t>(i)] = nominal_lever(yaw[static_cast<size_t>(k)], i, height);
        ++k;
        continue;
      }
      int k_end = k;
      while (k_end < N && stance[static_cast<size_t>(k_end)][static_cast<size_t>(i)]) ++k_end;
      const int mid = (k + k_end) / 2;
      const Vector2d perturb(rng.uni(-0.04, 0.04), rng.uni(-0.03, 0.03));
      const Vector3d foot = foothold(pos[static_cast<size_t>(mid)].head<2>(), yaw[static_cast<size_t>(mid)], i, perturb);
      for (int j = k; j < k_end; ++j) {
        steps[static_cast<size_t>(j)].lever[static_cast<size_t>(i)] = foot - pos[static_cast<size_t>(j)] + Vector3d(0.0, 0.0, rng.uni(-0.005, 0.005));
      }
      k = k_end;
    }
  }
  const double fc0 = rng.uni(0.0, 60.0), fc1 = rng.uni(0.0, 60.0);
  for (int k = 0; k < N; ++k) {
    Stage2Step& st = steps[static_cast<size_t>(k)];
    st.yaw = yaw[static_cast<size_t>(k)] + rng.uni(-0.01, 0.01);
    st.stance = stance[static_cast<size_t>(k)];
    st.f_c = std::clamp(fc0 + (fc1 - fc0) * k / (N - 1.0) + rng.uni(-2.0, 2.0), 0.0, 60.0);
    st.psi_box = yaw[static_cast<size_t>(k)] + rng.uni(-0.05, 0.05);
  }

  const VectorXd x0 = robot_state(
      Vector3d(rng.uni(-0.05, 0.05), rng.uni(-0.05, 0.05), yaw0 + rng.uni(-0.05, 0.05)),
      pos[0] + Vector3d(rng.uni(-0.02, 0.02), rng.uni(-0.02, 0.02), rng.uni(-0.01, 0.01)),
      Vector3d(rng.uni(-0.2, 0.2), rng.uni(-0.2, 0.2), turn + rng.uni(-0.2, 0.2)),
      vel[0] + Vector3d(rng.uni(-0.1, 0.1), rng.uni(-0.1, 0.1), rng.uni(-0.05, 0.05)));

  // Reference: the plan itself, or for ManyActiveFriction an offset target demanding large
  // horizontal acceleration, a yaw jump and height / attitude changes (fz bounds).
  Vector3d p_off = Vector3d::Zero(), v_off = Vector3d::Zero();
  double yaw_off = 0.0, yaw_rate_ref = turn, roll_ref = 0.0, pitch_ref = 0.0;
  if (aggressive) {
    const double dir = rng.uni(-kPi, kPi);
    const double dist = rng.uni(0.15, 0.4);
    p_off = Vector3d(dist * std::cos(dir), dist * std::sin(dir), rng.sign() * rng.uni(0.03, 0.08));
    v_off = Vector3d(rng.uni(0.5, 1.5) * std::cos(dir), rng.uni(0.5, 1.5) * std::sin(dir), 0.0);
    yaw_off = rng.sign() * rng.uni(0.3, 0.6);
    yaw_rate_ref = turn + rng.sign() * rng.uni(1.0, 2.0);
    roll_ref = rng.uni(-0.15, 0.15);
    pitch_ref = rng.uni(-0.15, 0.15);
  }
  std::vector<VectorXd> x_ref;
  for (int k = 0; k <= N; ++k) {
    const size_t kk = static_cast<size_t>(k);
    x_ref.push_back(robot_state(Vector3d(roll_ref, pitch_ref, yaw[kk] + yaw_off), pos[kk] + p_off,
                                Vector3d(0.0, 0.0, yaw_rate_ref), vel[kk] + v_off));
  }
  return build_stage2(prm, steps, x_ref, x0);
}

OcpProblem random_general(std::uint64_t seed) {
  Rng rng(seed ^ 0x6767000000000003ull);
  OcpProblem p;
  const int N = kGeneralN, nx = kGeneralNx, nu = kGeneralNu, nc = kGeneralNc, ncN = kGeneralNcN;
  p.resize(N, nx, nu, nc, ncN);
  auto rand_mat = [&](int r, int c, double a) {
    MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = rng.uni(-a, a);
    return M;
  };
  for (int i = 0; i < nx; ++i) p.x0(i) = rng.uni(-1.0, 1.0);
  for (int k = 0; k < N; ++k) {
    // Stable-ish A: random, scaled to a spectral norm in [0.8, 1.05].
    MatrixXd A = rand_mat(nx, nx, 1.0);
    const double sn = Eigen::JacobiSVD<MatrixXd>(A).singularValues()(0);
    p.A[k] = A * (rng.uni(0.8, 1.05) / std::max(sn, 1e-3));
    p.B[k] = rand_mat(nx, nu, 1.0);
    p.c[k] = rand_mat(nx, 1, 0.1);
    // Stage Hessian [Q S; S' R] = W W' + diag(0, eps I): PSD, rank-deficient Q, PD R, small S.
    const MatrixXd Wx = rand_mat(nx, 2, 1.0), Wu = rand_mat(nu, 2, 0.3);
    p.Q[k] = Wx * Wx.transpose();
    p.S[k] = Wx * Wu.transpose();
    p.R[k] = Wu * Wu.transpose() + rng.uni(0.1, 1.0) * MatrixXd::Identity(nu, nu);
    p.q[k] = rand_mat(nx, 1, 3.0);
    p.r[k] = rand_mat(nu, 1, 3.0);
    p.C[k] = rand_mat(nc, nx, 1.0);
    p.D[k] = rand_mat(nc, nu, 1.0);
  }
  const MatrixXd WN = rand_mat(nx, nx, 1.0);
  p.Q[N] = WN * WN.transpose();
  p.q[N] = rand_mat(nx, 1, 3.0);
  p.C[N] = rand_mat(ncN, nx, 1.0);

  // A feasible trajectory; every bound is placed around it (some sides absent).
  std::vector<VectorXd> xf(static_cast<size_t>(N + 1)), uf(static_cast<size_t>(N));
  xf[0] = p.x0;
  for (int k = 0; k < N; ++k) {
    uf[static_cast<size_t>(k)] = rand_mat(nu, 1, 0.5);
    xf[static_cast<size_t>(k + 1)] = p.A[k] * xf[static_cast<size_t>(k)] + p.B[k] * uf[static_cast<size_t>(k)] + p.c[k];
  }
  auto place = [&](double v, double& lo, double& hi) {
    lo = v - rng.uni(0.05, 0.5);
    hi = v + rng.uni(0.05, 0.5);
    const double u = rng.unit();
    if (u < 0.15) lo = -kNoBound;
    else if (u < 0.3) hi = kNoBound;
  };
  for (int k = 0; k < N; ++k) {
    const VectorXd row = p.C[k] * xf[static_cast<size_t>(k)] + p.D[k] * uf[static_cast<size_t>(k)];
    for (int i = 0; i < nc; ++i) place(row(i), p.lb[k](i), p.ub[k](i));
    for (int i = 0; i < nu; ++i) place(uf[static_cast<size_t>(k)](i), p.lbu[k](i), p.ubu[k](i));
  }
  const VectorXd rowN = p.C[N] * xf[static_cast<size_t>(N)];
  for (int i = 0; i < ncN; ++i) place(rowN(i), p.lb[N](i), p.ub[N](i));
  return p;
}

OcpProblem make_infeasible(const OcpProblem& feasible, InfeasibleKind kind, std::uint64_t seed) {
  Rng rng(seed ^ 0x1dfe000000000004ull);
  OcpProblem p = feasible;
  // Makes lo > hi, both finite, by a margin relative to the original interval.
  auto contradict = [&](double& lo, double& hi) {
    const bool has_lo = std::abs(lo) < kNoBound, has_hi = std::abs(hi) < kNoBound;
    const double width = (has_lo && has_hi) ? hi - lo : 0.0;
    const double anchor = has_hi ? hi : (has_lo ? lo : 0.0);
    hi = anchor;
    lo = anchor + rng.uni(0.1, 1.0) * (1.0 + std::abs(width));
  };
  switch (kind) {
    case InfeasibleKind::ContradictoryInputBounds: {
      if (p.nu == 0) throw std::invalid_argument("make_infeasible: no inputs");
      const int k = rng.integer(0, p.N - 1), i = rng.integer(0, p.nu - 1);
      contradict(p.lbu[k](i), p.ubu[k](i));
      break;
    }
    case InfeasibleKind::ContradictoryRowBounds: {
      if (p.nc == 0 && p.nc_N == 0) throw std::invalid_argument("make_infeasible: no polytopic rows");
      const int k = p.nc > 0 ? rng.integer(0, p.N - 1 + (p.nc_N > 0 ? 1 : 0)) : p.N;
      const int rows = k < p.N ? p.nc : p.nc_N;
      const int i = rng.integer(0, rows - 1);
      contradict(p.lb[k](i), p.ub[k](i));
      break;
    }
    case InfeasibleKind::UnreachableTerminalState: {
      if (p.nc_N == 0) throw std::invalid_argument("make_infeasible: no terminal rows");
      // Tight input bounds around each interval's midpoint (fixed inputs stay fixed).
      for (int k = 0; k < p.N; ++k) {
        for (int i = 0; i < p.nu; ++i) {
          double& lo = p.lbu[k](i);
          double& hi = p.ubu[k](i);
          if (lo == hi) continue;
          const bool has_lo = std::abs(lo) < kNoBound, has_hi = std::abs(hi) < kNoBound;
          const double mid = (has_lo && has_hi) ? 0.5 * (lo + hi) : (has_lo ? lo : (has_hi ? hi : 0.0));
          const double half = rng.uni(0.01, 0.05);
          lo = mid - half;
          hi = mid + half;
        }
      }
      // Largest reachable value of x_N(j) over the input box: x_N = Phi x0 + sum_k Phi_k (B u + c).
      const int j = rng.integer(0, p.nx - 1);
      Eigen::RowVectorXd sens = Eigen::RowVectorXd::Zero(p.nx);
      sens(j) = 1.0;  // e_j' A_{N-1} ... A_{k+1}, built backwards
      double reach = 0.0;
      for (int k = p.N - 1; k >= 0; --k) {
        const Eigen::RowVectorXd gk = sens * p.B[k];
        reach += sens.dot(p.c[k]);
        for (int i = 0; i < p.nu; ++i) reach += std::max(gk(i) * p.lbu[k](i), gk(i) * p.ubu[k](i));
        sens = (sens * p.A[k]).eval();
      }
      reach += sens.dot(p.x0);
      // Only this row may be violated: every other polytopic row is removed.
      for (int k = 0; k <= p.N; ++k) {
        p.lb[k].setConstant(-kNoBound);
        p.ub[k].setConstant(kNoBound);
      }
      p.C[p.N].row(0).setZero();
      p.C[p.N](0, j) = 1.0;
      p.lb[p.N](0) = reach + 0.1 * (1.0 + std::abs(reach));
      p.ub[p.N](0) = kNoBound;
      break;
    }
  }
  return p;
}

OcpProblem random_general_infeasible(std::uint64_t seed, InfeasibleKind kind) {
  return make_infeasible(random_general(seed), kind, seed);
}

// ---------------------------------------------------------------------------------------------
// Sequences

namespace {

/// A first-order filtered noise per component: e <- a e + sigma * U(-1, 1).
struct DriftingError {
  VectorXd e, sigma;
  double a = 0.97;
  void step(Rng& rng) {
    for (Eigen::Index i = 0; i < e.size(); ++i) e(i) = a * e(i) + sigma(i) * rng.uni(-1.0, 1.0);
  }
};

}  // namespace

std::vector<OcpProblem> stage1_sequence(std::uint64_t seed, int count) {
  Rng rng(seed ^ 0x5131000000000005ull);
  const Stage1Params prm = random_stage1_params(rng, false);
  const int N = kStageHorizon;
  const double t_end = count * kSolvePeriod + (N + 2) * kStageDt + 1.0;
  const Path path(rng, t_end, 0.4, 0.5);
  const double f_amp = rng.uni(2.0, 10.0), f_w = rng.uni(1.0, 4.0), f_ph = rng.uni(0.0, 2.0 * kPi);
  const double plan_amp = rng.uni(0.0, 0.02), plan_w = rng.uni(2.0, 6.0);
  DriftingError err;
  err.e = VectorXd::Zero(kStage1Nx);
  err.sigma = VectorXd::Zero(kStage1Nx);
  err.sigma << 0.002, 0.0005, 0.0005, 0.005, 0.002, 0.002, 0.0;
  const double f_nom = prm.mu * prm.m * kGravity;
  // The box oscillates about the reference (behind it: push hard, up to F_max; ahead of it:
  // f_c drops to 0) and its heading lags (d works against its bounds now and then).
  const double lag_amp = rng.uni(0.05, 0.2), lag_w = rng.uni(1.5, 4.0), lag_ph = rng.uni(0.0, 2.0 * kPi);
  const double yaw_amp = rng.uni(0.05, 0.2), yaw_w = rng.uni(1.5, 4.0), yaw_ph = rng.uni(0.0, 2.0 * kPi);

  std::vector<OcpProblem> out;
  out.reserve(static_cast<size_t>(std::max(count, 0)));
  for (int n = 0; n < count; ++n) {
    const double t0 = n * kSolvePeriod;
    err.step(rng);
    const double lag = lag_amp * std::sin(lag_w * t0 + lag_ph), lag_rate = lag_amp * lag_w * std::cos(lag_w * t0 + lag_ph);
    const double yaw_err = yaw_amp * std::sin(yaw_w * t0 + yaw_ph), yaw_err_rate = yaw_amp * yaw_w * std::cos(yaw_w * t0 + yaw_ph);
    std::vector<Stage1Step> steps(static_cast<size_t>(N));
    std::vector<VectorXd> x_ref, u_ref, r_noise;
    for (int k = 0; k <= N; ++k) {
      const double t = t0 + k * kStageDt;
      x_ref.push_back(box_state(path.yaw(t), path.position(t), path.yaw_rate(t), path.velocity(t)));
      if (k == N) break;
      Stage1Step& st = steps[static_cast<size_t>(k)];
      st.psibar = path.yaw(t) + plan_amp * std::sin(plan_w * t);
      st.vbar = path.velocity(t);
      st.fbar = std::clamp(f_nom + f_amp * std::sin(f_w * t + f_ph), 0.0, prm.f_max);
      VectorXd u(kStage1Nu);
      u << f_nom, 0.0;
      u_ref.push_back(u);
      r_noise.push_back(VectorXd::Zero(kStage1Nu));
    }
    VectorXd x0 = x_ref[0] + err.e;
    const Vector2d heading = e1(path.yaw(t0));
    x0(0) += yaw_err;
    x0.segment<2>(1) -= lag * heading;
    x0(3) += yaw_err_rate;
    x0.segment<2>(4) -= lag_rate * heading;
    out.push_back(build_stage1(prm, steps, x_ref, u_ref, r_noise, x0));
  }
  return out;
}

std::vector<OcpProblem> stage2_sequence(std::uint64_t seed, int count) {
  Rng rng(seed ^ 0x5232000000000006ull);
  const Stage2Params prm = random_stage2_params(rng, false);
  const int N = kStageHorizon;
  const double period = N * kStageDt;  // trot period 0.3 s
  const double height = rng.uni(0.28, 0.30);
  const double t_end = count * kSolvePeriod + (N + 2) * kStageDt + period + 1.0;
  const Path path(rng, t_end, 0.5, 0.5);
  const double phase0 = rng.unit();
  const std::uint64_t foot_seed = splitmix64(seed ^ 0xf007ull);
  const double fc_mean = rng.uni(10.0, 50.0), fc_amp = rng.uni(0.0, 10.0), fc_w = rng.uni(1.0, 4.0);
  const double plan_amp = rng.uni(0.0, 0.02), plan_w = rng.uni(2.0, 6.0);
  DriftingError err;
  err.e = VectorXd::Zero(kStage2Nx);
  err.sigma = VectorXd::Zero(kStage2Nx);
  err.sigma << 0.002, 0.002, 0.002, 0.0005, 0.0005, 0.0005, 0.01, 0.01, 0.01, 0.003, 0.003, 0.003;

  auto body = [&](double t) {
    const Vector2d xy = path.position(t);
    return Vector3d(xy.x(), xy.y(), height);
  };
  // Stance of foot i at time t and the index of its stance interval.
  auto stance_at = [&](int foot, double t, long& interval) {
    const double cyc = phase0 + t / period;
    const double cycle = std::floor(cyc);
    const double frac = cyc - cycle;
    const int pair = frac < 0.5 ? 0 : 1;
    interval = static_cast<long>(cycle);
    return kPairOfFoot[static_cast<size_t>(foot)] == pair;
  };
  // Foothold of stance interval `interval` of a foot: fixed in the world for the whole stance.
  auto foothold_of = [&](int foot, long interval) {
    const double start = (static_cast<double>(interval) + (kPairOfFoot[static_cast<size_t>(foot)] == 0 ? 0.0 : 0.5) - phase0) * period;
    const double t_mid = std::max(0.0, start + 0.25 * period);
    Rng frng(foot_seed ^ splitmix64(static_cast<std::uint64_t>(interval + 1000000) * 4u + static_cast<std::uint64_t>(foot)));
    const Vector2d perturb(frng.uni(-0.04, 0.04), frng.uni(-0.03, 0.03));
    return foothold(path.position(t_mid), path.yaw(t_mid), foot, perturb);
  };

  std::vector<OcpProblem> out;
  out.reserve(static_cast<size_t>(std::max(count, 0)));
  for (int n = 0; n < count; ++n) {
    const double t0 = n * kSolvePeriod;
    err.step(rng);
    std::vector<Stage2Step> steps(static_cast<size_t>(N));
    std::vector<VectorXd> x_ref;
    for (int k = 0; k <= N; ++k) {
      const double t = t0 + k * kStageDt;
      const Vector2d v = path.velocity(t);
      x_ref.push_back(robot_state(Vector3d(0.0, 0.0, path.yaw(t)), body(t), Vector3d(0.0, 0.0, path.yaw_rate(t)),
                                  Vector3d(v.x(), v.y(), 0.0)));
      if (k == N) break;
      Stage2Step& st = steps[static_cast<size_t>(k)];
      st.yaw = path.yaw(t) + plan_amp * std::sin(plan_w * t);
      st.f_c = std::clamp(fc_mean + fc_amp * std::sin(fc_w * t), 0.0, 60.0);
      st.psi_box = path.yaw(t);
      const double t_mid = t + 0.5 * kStageDt;
      for (int i = 0; i < 4; ++i) {
        long interval = 0;
        const bool s = stance_at(i, t_mid, interval);
        st.stance[static_cast<size_t>(i)] = s;
        st.lever[static_cast<size_t>(i)] = s ? Vector3d(foothold_of(i, interval) - body(t)) : nominal_lever(st.yaw, i, height);
      }
    }
    const VectorXd x0 = x_ref[0] + err.e;
    out.push_back(build_stage2(prm, steps, x_ref, x0));
  }
  return out;
}

}  // namespace locopush::test
