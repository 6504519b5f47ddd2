// Reference QP solver for OcpProblem: slow, dense, and simple enough to be checked by eye.
//
// Method
// ------
// 1. Dense QP. Stack z = (x_0..x_N, u_0..u_{N-1}) and write the OCP as
//        min 1/2 z'Hz + g'z   s.t.  E z = e,   G z <= h.
//    H holds the (symmetrised) Q_k, S_k, R_k, Q_N blocks, g the q_k, r_k, q_N.
//    Equalities E z = e: x_0 = x0, the N dynamics blocks, every fixed input (lbu == ubu) and
//    every polytopic row with lb == ub. Inequalities G z <= h: one row per finite side of every
//    other polytopic row and input bound (a side with |bound| >= kNoBound does not exist), so a
//    contradictory pair (lb > ub, lbu > ubu) simply becomes two incompatible rows.
// 2. Null-space elimination. A column-pivoted Householder QR of E' gives rank(E) and an
//    orthonormal basis Z of null(E); z_p is the minimum-norm solution of E z = e (complete
//    orthogonal decomposition). Every z = z_p + Z w satisfies the equalities exactly, and the
//    problem becomes a small dense QP in w: min 1/2 w'(Z'HZ)w + (Z'(Hz_p+g))'w s.t. (GZ)w <= h-Gz_p.
//    If E z_p != e (inconsistent equalities) the problem is infeasible. Inequality rows whose
//    reduced row GZ vanishes are constants: checked, then dropped.
// 3. Phase 2: primal-dual interior point (Mehrotra predictor-corrector) on the reduced QP, with
//    slacks s = h - Gw >= 0, multipliers lambda >= 0 and an infeasible start. Each Newton step
//    solves (H_w + G' diag(lambda/s) G) dw = rhs with a dense LDLT (tiny diagonal
//    regularisation) plus two steps of iterative refinement on the unreduced Newton system.
//    The best iterate by max(primal residual, dual residual, s'lambda), all relative, is kept;
//    the iteration stops at 1e-13 or when rounding stops further progress (~1e-10..1e-12).
// 4. Active-set finish: a primal active-set method (Nocedal & Wright, Alg. 16.3) started at
//    the interior-point point, working set = the interior point's guess {i : lambda_i > s_i}
//    reduced to independent rows. Each step solves the equality-constrained QP on the working
//    set exactly (KKT system, partial-pivot LU with a singularity guard, iterative refinement),
//    adds a blocking row by the ratio test or drops a row with a negative multiplier, until all
//    multipliers are >= 0. Z'HZ is positive definite whenever the stage Hessians are PSD and
//    every R_k is PD (x_0 is fixed, so z'Hz = 0 forces u_0 = 0, then x_1 = 0, ...), so these
//    systems are nonsingular for independent rows. The finish makes the answer exact to
//    rounding (typically 1-3 steps); should it stall, the interior-point answer stands.
// 5. Verification: map back to (x, u), recompute the equality multipliers by least squares
//    (E' nu = -(Hz + g + G'lambda)), and report Solved only if ocp_max_violation <= 1e-9 (relative
//    to 1 + |z|_inf) and the stationarity residual is <= 1e-8 relative. Multipliers are returned in the OCP layout.
// 6. Phase 1 (only when phase 2 did not deliver a verified solution): the LP
//        min t  s.t.  G w - t*1 <= h,  t >= -1,  |w_i| <= 1e6
//    solved by the same interior point. t* is the smallest achievable max-norm violation of the
//    inequalities with the equalities held exact. If a lower bound on t* (t minus the duality
//    gap), or the equality inconsistency, or a constant-row violation exceeds
//    kInfeasibleViolation (1e-7): Infeasible. Otherwise: Failed.
//
// Nothing here ever forms a NaN or Inf: bounds are finite (kNoBound = 1e20), every division is
// by a strictly positive slack or multiplier, and the iteration stops before values blow up.
#include "test/mpc/reference/reference_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace locopush::test {

const char* to_string(RefStatus s) {
  switch (s) {
    case RefStatus::Solved: return "solved";
    case RefStatus::Infeasible: return "infeasible";
    case RefStatus::Failed: return "failed";
  }
  return "failed";
}

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---------------------------------------------------------------------------------------------
// Dense QP assembly

enum class RowKind { Initial, Dynamics, Poly, Input };

struct RowInfo {
  RowKind kind;
  int k;        ///< step (Poly with k == N is a terminal row)
  int i;        ///< index inside the block
  double sign;  ///< inequality: +1 for an upper bound row, -1 for a lower bound row
};

struct DenseQp {
  int n = 0;
  MatrixXd H;
  VectorXd g;
  MatrixXd E;
  VectorXd e;
  std::vector<RowInfo> eq;
  MatrixXd G;
  VectorXd h;
  std::vector<RowInfo> in;
};

bool has_bound(double b) { return std::abs(b) < kNoBound; }

int x_index(const OcpProblem& p, int k) { return k * p.nx; }
int u_index(const OcpProblem& p, int k) { return (p.N + 1) * p.nx + k * p.nu; }

DenseQp build_dense(const OcpProblem& p) {
  DenseQp qp;
  const int n = (p.N + 1) * p.nx + p.N * p.nu;
  qp.n = n;
  qp.H = MatrixXd::Zero(n, n);
  qp.g = VectorXd::Zero(n);
  for (int k = 0; k <= p.N; ++k) {
    const int ix = x_index(p, k);
    qp.H.block(ix, ix, p.nx, p.nx) = 0.5 * (p.Q[k] + p.Q[k].transpose());
    qp.g.segment(ix, p.nx) = p.q[k];
    if (k < p.N) {
      const int iu = u_index(p, k);
      qp.H.block(ix, iu, p.nx, p.nu) = p.S[k];
      qp.H.block(iu, ix, p.nu, p.nx) = p.S[k].transpose();
      qp.H.block(iu, iu, p.nu, p.nu) = 0.5 * (p.R[k] + p.R[k].transpose());
      qp.g.segment(iu, p.nu) = p.r[k];
    }
  }

  std::vector<VectorXd> eq_rows, in_rows;
  std::vector<double> eq_rhs, in_rhs;
  auto add_eq = [&](const VectorXd& a, double rhs, RowInfo info) {
    eq_rows.push_back(a);
    eq_rhs.push_back(rhs);
    qp.eq.push_back(info);
  };
  auto add_in = [&](const VectorXd& a, double rhs, RowInfo info) {
    in_rows.push_back(a);
    in_rhs.push_back(rhs);
    qp.in.push_back(info);
  };
  // lo <= a'z <= hi: an equality if lo == hi, else one inequality per finite side.
  auto add_two_sided = [&](const VectorXd& a, double lo, double hi, RowKind kind, int k, int i) {
    const bool has_lo = has_bound(lo), has_hi = has_bound(hi);
    if (has_lo && has_hi && lo == hi) {
      add_eq(a, lo, RowInfo{kind, k, i, 0.0});
      return;
    }
    if (has_hi) add_in(a, hi, RowInfo{kind, k, i, +1.0});
    if (has_lo) add_in(-a, -lo, RowInfo{kind, k, i, -1.0});
  };

  for (int i = 0; i < p.nx; ++i) {
    VectorXd a = VectorXd::Zero(n);
    a(x_index(p, 0) + i) = 1.0;
    add_eq(a, p.x0(i), RowInfo{RowKind::Initial, 0, i, 0.0});
  }
  for (int k = 0; k < p.N; ++k) {
    for (int i = 0; i < p.nx; ++i) {
      VectorXd a = VectorXd::Zero(n);
      a(x_index(p, k + 1) + i) = 1.0;
      a.segment(x_index(p, k), p.nx) -= p.A[k].row(i).transpose();
      a.segment(u_index(p, k), p.nu) -= p.B[k].row(i).transpose();
      add_eq(a, p.c[k](i), RowInfo{RowKind::Dynamics, k, i, 0.0});
    }
  }
  for (int k = 0; k <= p.N; ++k) {
    const int rows = (k < p.N) ? p.nc : p.nc_N;
    for (int i = 0; i < rows; ++i) {
      VectorXd a = VectorXd::Zero(n);
      a.segment(x_index(p, k), p.nx) = p.C[k].row(i).transpose();
      if (k < p.N) a.segment(u_index(p, k), p.nu) = p.D[k].row(i).transpose();
      add_two_sided(a, p.lb[k](i), p.ub[k](i), RowKind::Poly, k, i);
    }
  }
  for (int k = 0; k < p.N; ++k) {
    for (int i = 0; i < p.nu; ++i) {
      VectorXd a = VectorXd::Zero(n);
      a(u_index(p, k) + i) = 1.0;
      add_two_sided(a, p.lbu[k](i), p.ubu[k](i), RowKind::Input, k, i);
    }
  }

  qp.E.resize(static_cast<Index>(eq_rows.size()), n);
  qp.e.resize(static_cast<Index>(eq_rows.size()));
  for (size_t j = 0; j < eq_rows.size(); ++j) {
    qp.E.row(static_cast<Index>(j)) = eq_rows[j].transpose();
    qp.e(static_cast<Index>(j)) = eq_rhs[j];
  }
  qp.G.resize(static_cast<Index>(in_rows.size()), n);
  qp.h.resize(static_cast<Index>(in_rows.size()));
  for (size_t j = 0; j < in_rows.size(); ++j) {
    qp.G.row(static_cast<Index>(j)) = in_rows[j].transpose();
    qp.h(static_cast<Index>(j)) = in_rhs[j];
  }
  return qp;
}

// ---------------------------------------------------------------------------------------------
// Null-space reduction

struct Reduced {
  MatrixXd Z;
  VectorXd zp;
  double eq_residual = 0.0;      ///< |E z_p - e|_inf
  MatrixXd Hw;
  VectorXd gw;
  double f0 = 0.0;               ///< objective at z_p
  MatrixXd Gw;                   ///< kept inequality rows only
  VectorXd hw;
  std::vector<Index> kept;       ///< kept row -> row of DenseQp::G
  double const_violation = 0.0;  ///< worst violation among dropped (constant) rows
  Eigen::ColPivHouseholderQR<MatrixXd> qr_Et;  ///< of E', for the equality multipliers
};

Reduced reduce(const DenseQp& qp) {
  Reduced red;
  const Index n = qp.n;
  const Index m = qp.E.rows();
  if (m > 0) {
    red.qr_Et.setThreshold(1e-12);
    red.qr_Et.compute(qp.E.transpose());
    const Index rank = red.qr_Et.rank();
    const MatrixXd Qfull = red.qr_Et.householderQ();
    red.Z = Qfull.rightCols(n - rank);
    // E' P = Q R  =>  E = P R' Q'. The minimum-norm solution lies in range(E') = span(Q_1):
    // z_p = Q_1 y with R_11' y = (P' e)_{1..rank}; the other rows of E z = e are the
    // consistency check done by eq_residual below.
    const VectorXd Pte = red.qr_Et.colsPermutation().transpose() * qp.e;
    VectorXd y = Pte.head(rank);
    red.qr_Et.matrixR().topLeftCorner(rank, rank).triangularView<Eigen::Upper>().transpose().solveInPlace(y);
    red.zp = Qfull.leftCols(rank) * y;
    red.eq_residual = (qp.E * red.zp - qp.e).lpNorm<Eigen::Infinity>();
  } else {
    red.Z = MatrixXd::Identity(n, n);
    red.zp = VectorXd::Zero(n);
  }
  const VectorXd Hzp = qp.H * red.zp;
  red.Hw = red.Z.transpose() * qp.H * red.Z;
  red.Hw = 0.5 * (red.Hw + red.Hw.transpose()).eval();
  red.gw = red.Z.transpose() * (Hzp + qp.g);
  red.f0 = 0.5 * red.zp.dot(Hzp) + qp.g.dot(red.zp);

  const MatrixXd GZ = qp.G * red.Z;
  const VectorXd hz = qp.h - qp.G * red.zp;
  for (Index i = 0; i < GZ.rows(); ++i) {
    const double row_scale = qp.G.row(i).lpNorm<Eigen::Infinity>();
    if (GZ.row(i).lpNorm<Eigen::Infinity>() <= 1e-12 * row_scale) {
      red.const_violation = std::max(red.const_violation, -hz(i));
    } else {
      red.kept.push_back(i);
    }
  }
  red.Gw.resize(static_cast<Index>(red.kept.size()), GZ.cols());
  red.hw.resize(static_cast<Index>(red.kept.size()));
  for (size_t j = 0; j < red.kept.size(); ++j) {
    red.Gw.row(static_cast<Index>(j)) = GZ.row(red.kept[j]);
    red.hw(static_cast<Index>(j)) = hz(red.kept[j]);
  }
  return red;
}

// ---------------------------------------------------------------------------------------------
// Primal-dual interior point for  min 1/2 w'Hw + g'w  s.t.  G w <= h

struct IpmSettings {
  int max_iter = 100;
  double tol = 1e-13;        ///< relative tolerance on residuals and s'lambda
  double loose_tol = 1e-8;   ///< "approximately converged" if the tight one is not reached
  double obj_offset = 0.0;   ///< added to the objective for the relative gap test
};

struct IpmResult {
  VectorXd w, s, lam;
  int iterations = 0;
  bool converged = false;        ///< reached tol
  bool approx_converged = false; ///< reached loose_tol
  double gap = 0.0;              ///< s'lambda at the returned point
};

double inf_norm(const VectorXd& v) { return v.size() > 0 ? v.lpNorm<Eigen::Infinity>() : 0.0; }

/// Largest alpha in (0, 1] with v + alpha*dv >= 0 (v > 0).
double max_step(const VectorXd& v, const VectorXd& dv) {
  double alpha = 1.0;
  for (Index i = 0; i < v.size(); ++i) {
    if (dv(i) < 0.0) alpha = std::min(alpha, -v(i) / dv(i));
  }
  return alpha;
}

/// Solve (M + delta I) x = b by the factorisation, then refine against M itself.
VectorXd refined_solve(const Eigen::LDLT<MatrixXd>& ldlt, const MatrixXd& M, const VectorXd& b) {
  VectorXd x = ldlt.solve(b);
  for (int r = 0; r < 2; ++r) x += ldlt.solve(b - M * x);
  return x;
}

IpmResult interior_point(const MatrixXd& H, const VectorXd& g, const MatrixXd& G, const VectorXd& h,
                         const IpmSettings& set) {
  const Index n = H.rows();
  const Index m = G.rows();
  IpmResult res;
  const double h_scale = 1.0 + inf_norm(h);
  const double g_scale = 1.0 + inf_norm(g);
  const double H_scale = 1.0 + (n > 0 ? H.cwiseAbs().maxCoeff() : 0.0);
  const double delta = 1e-14 * H_scale;

  if (m == 0) {
    MatrixXd M = H;
    M.diagonal().array() += delta;
    Eigen::LDLT<MatrixXd> ldlt(M);
    res.w = refined_solve(ldlt, H, -g);
    res.s.resize(0);
    res.lam.resize(0);
    const double rd = inf_norm(H * res.w + g);
    res.converged = rd <= set.tol * (g_scale + inf_norm(H * res.w));
    res.approx_converged = rd <= set.loose_tol * (g_scale + inf_norm(H * res.w));
    return res;
  }
  // Start: minimiser of 1/2 w'Hw + g'w + 1/2 |Gw - h|^2, slacks and multipliers pushed to >= 1.
  {
    MatrixXd M = H + G.transpose() * G;
    M.diagonal().array() += delta;
    Eigen::LDLT<MatrixXd> ldlt(M);
    res.w = ldlt.solve(-g + G.transpose() * h);
  }
  res.s = (h - G * res.w).cwiseMax(1.0);
  res.lam = VectorXd::Ones(m);

  VectorXd w = res.w, s = res.s, lam = res.lam;
  double best_merit = std::numeric_limits<double>::max();
  int since_best = 0;
  for (int it = 0; it <= set.max_iter; ++it) {
    const VectorXd Hw = H * w;
    const VectorXd Gtl = G.transpose() * lam;
    const VectorXd rd = Hw + g + Gtl;
    const VectorXd rp = G * w + s - h;
    const double gap = s.dot(lam);
    const double mu = gap / static_cast<double>(m);
    const double f = 0.5 * w.dot(Hw) + g.dot(w) + set.obj_offset;
    const double d_scale = g_scale + std::max(inf_norm(Hw), inf_norm(Gtl));
    const double f_scale = 1.0 + std::abs(f);
    const double merit = std::max({inf_norm(rp) / h_scale, inf_norm(rd) / d_scale, gap / f_scale});
    if (merit < best_merit) {
      // Keep the best iterate: near the end, rounding can make the dual residual grow again.
      best_merit = merit;
      since_best = 0;
      res.w = w;
      res.s = s;
      res.lam = lam;
      res.gap = gap;
      res.approx_converged = merit <= set.loose_tol;
      res.converged = merit <= set.tol;
    } else {
      ++since_best;
    }
    res.iterations = it;
    // Stop on convergence, on the iteration cap, or when the merit has stopped improving
    // near the end (rounding floor) -- early on the merit need not decrease monotonically.
    if (res.converged || it == set.max_iter || (since_best >= 6 && best_merit <= 1e-6)) break;
    // Guards against breakdown (only reachable on infeasible or broken problems).
    if (inf_norm(w) > 1e40 || inf_norm(lam) > 1e40 || inf_norm(s) > 1e40 || s.minCoeff() < 1e-200 ||
        lam.minCoeff() < 1e-200 || !(mu > 0.0)) {
      break;
    }

    VectorXd W(m);
    for (Index i = 0; i < m; ++i) W(i) = (lam(i) > 1e60 * s(i)) ? 1e60 : lam(i) / s(i);
    MatrixXd M = H + G.transpose() * W.asDiagonal() * G;
    M.diagonal().array() += delta * (1.0 + M.diagonal().cwiseAbs().maxCoeff() / H_scale);
    const Eigen::LDLT<MatrixXd> ldlt(M);

    // Solves  H dw + G'dl = a1,  G dw + ds = a2,  lam.ds + s.dl = a3  by eliminating ds, dl.
    auto solve_core = [&](const VectorXd& a1, const VectorXd& a2, const VectorXd& a3, VectorXd& dw, VectorXd& ds,
                          VectorXd& dl) {
      dw = ldlt.solve(a1 - G.transpose() * (a3 - lam.cwiseProduct(a2)).cwiseQuotient(s));
      ds = a2 - G * dw;
      dl = (a3 - lam.cwiseProduct(ds)).cwiseQuotient(s);
    };
    // Newton step for complementarity target rc, refined twice on the unreduced system.
    auto newton = [&](const VectorXd& rc, VectorXd& dw, VectorXd& ds, VectorXd& dl) {
      const VectorXd a1 = -rd, a2 = -rp, a3 = -rc;
      solve_core(a1, a2, a3, dw, ds, dl);
      for (int r = 0; r < 2; ++r) {
        VectorXd cw, cs, cl;
        solve_core(a1 - H * dw - G.transpose() * dl, a2 - G * dw - ds, a3 - lam.cwiseProduct(ds) - s.cwiseProduct(dl),
                   cw, cs, cl);
        dw += cw;
        ds += cs;
        dl += cl;
      }
    };
    VectorXd dw, ds, dl;
    const VectorXd rc_aff = s.cwiseProduct(lam);
    newton(rc_aff, dw, ds, dl);
    if (inf_norm(dw) > 1e40 || inf_norm(ds) > 1e40 || inf_norm(dl) > 1e40) break;
    const double a_aff = std::min(max_step(s, ds), max_step(lam, dl));
    const double mu_aff = (s + a_aff * ds).dot(lam + a_aff * dl) / static_cast<double>(m);
    const double ratio = std::clamp(mu_aff / mu, 0.0, 1.0);
    const double sigma = ratio * ratio * ratio;
    const VectorXd rc = rc_aff + ds.cwiseProduct(dl) - VectorXd::Constant(m, sigma * mu);
    newton(rc, dw, ds, dl);
    if (inf_norm(dw) > 1e40 || inf_norm(ds) > 1e40 || inf_norm(dl) > 1e40) break;
    const double a_max = std::min(max_step(s, ds), max_step(lam, dl));
    const double alpha = std::min(1.0, 0.995 * a_max);
    if (alpha < 1e-10) break;
    w += alpha * dw;
    s += alpha * ds;
    lam += alpha * dl;
  }
  return res;
}

// ---------------------------------------------------------------------------------------------
// Active-set finish (step 4 above). Any trouble (singular system, too many steps) abandons it.

struct Polished {
  bool ok = false;
  VectorXd w, lam;
  int steps = 0;
};

Polished polish(const MatrixXd& H, const VectorXd& g, const MatrixXd& G, const VectorXd& h,
                const IpmResult& ipm) {
  Polished out;
  const Index n = H.rows(), m = G.rows();
  const double h_scale = 1.0 + inf_norm(h);
  const double lam_tol = 1e-11 * (1.0 + inf_norm(ipm.lam));

  // Initial working set: the interior point's guess, reduced to linearly independent rows
  // (pivoted QR, strongest multipliers first).
  std::vector<Index> guess;
  for (Index i = 0; i < m; ++i)
    if (ipm.lam(i) > ipm.s(i)) guess.push_back(i);
  std::sort(guess.begin(), guess.end(), [&](Index a, Index b) { return ipm.lam(a) > ipm.lam(b); });
  std::vector<Index> work;
  if (!guess.empty()) {
    MatrixXd GAt(n, static_cast<Index>(guess.size()));
    for (size_t j = 0; j < guess.size(); ++j) GAt.col(static_cast<Index>(j)) = G.row(guess[j]).transpose();
    Eigen::ColPivHouseholderQR<MatrixXd> qr;
    qr.setThreshold(1e-10);
    qr.compute(GAt);
    for (Index j = 0; j < qr.rank(); ++j) work.push_back(guess[static_cast<size_t>(qr.colsPermutation().indices()(j))]);
  }

  VectorXd w = ipm.w;
  std::vector<char> in_work(static_cast<size_t>(m), 0);
  for (Index i : work) in_work[static_cast<size_t>(i)] = 1;
  const int max_steps = 2 * static_cast<int>(m) + 20;
  for (int step = 0; step < max_steps; ++step) {
    out.steps = step + 1;
    // EQP: min 1/2 (w+p)'H(w+p) + g'(w+p)  s.t.  G_W (w + p) = h_W.
    const Index a = static_cast<Index>(work.size());
    MatrixXd K = MatrixXd::Zero(n + a, n + a);
    VectorXd rhs(n + a);
    K.topLeftCorner(n, n) = H;
    rhs.head(n) = -(H * w + g);
    for (Index j = 0; j < a; ++j) {
      const Index row = work[static_cast<size_t>(j)];
      K.block(0, n + j, n, 1) = G.row(row).transpose();
      K.block(n + j, 0, 1, n) = G.row(row);
      rhs(n + j) = h(row) - G.row(row).dot(w);
    }
    const Eigen::PartialPivLU<MatrixXd> lu(K);
    const VectorXd diagU = lu.matrixLU().diagonal().cwiseAbs();
    if (diagU.size() == 0 || diagU.minCoeff() <= 1e-13 * diagU.maxCoeff()) return out;  // singular
    VectorXd sol = lu.solve(rhs);
    for (int r = 0; r < 2; ++r) sol += lu.solve(rhs - K * sol);
    if (inf_norm(sol) > 1e30) return out;
    const VectorXd p = sol.head(n);

    // Ratio test against the rows outside the working set.
    double alpha = 1.0;
    Index blocking = -1;
    const VectorXd Gp = G * p;
    for (Index i = 0; i < m; ++i) {
      if (in_work[static_cast<size_t>(i)] || Gp(i) <= 0.0) continue;
      const double slack = std::max(0.0, h(i) - G.row(i).dot(w));
      if (slack < alpha * Gp(i)) {
        alpha = slack / Gp(i);
        blocking = i;
      }
    }
    w += alpha * p;
    if (blocking >= 0) {
      work.push_back(blocking);
      in_work[static_cast<size_t>(blocking)] = 1;
      continue;
    }
    // Full step: w solves the EQP. Optimal if every working multiplier is >= 0.
    Index worst = -1;
    double worst_lam = -lam_tol;
    for (Index j = 0; j < a; ++j) {
      if (sol(n + j) < worst_lam) {
        worst_lam = sol(n + j);
        worst = j;
      }
    }
    if (worst < 0) {
      if (m > 0 && (G * w - h).maxCoeff() > 1e-12 * h_scale) return out;
      out.lam = VectorXd::Zero(m);
      for (Index j = 0; j < a; ++j) out.lam(work[static_cast<size_t>(j)]) = std::max(0.0, sol(n + j));
      out.w = w;
      out.ok = true;
      return out;
    }
    in_work[static_cast<size_t>(work[static_cast<size_t>(worst)])] = 0;
    work.erase(work.begin() + worst);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

OcpSolution unstack(const OcpProblem& p, const VectorXd& z) {
  OcpSolution s;
  for (int k = 0; k <= p.N; ++k) s.x.push_back(z.segment(x_index(p, k), p.nx));
  for (int k = 0; k < p.N; ++k) s.u.push_back(z.segment(u_index(p, k), p.nu));
  return s;
}

struct Phase1 {
  bool converged = false;
  double lower = 0.0;  ///< lower bound on the minimal max-norm violation
};

Phase1 phase1_min_violation(const Reduced& red, int& iterations) {
  const Index n = red.Gw.cols(), m = red.Gw.rows();
  Phase1 out;
  if (m == 0) {
    out.converged = true;
    return out;
  }
  const double box = 1e6;
  // Variables (w, t): rows  G w - t <= h ;  -t <= 1 ;  w <= box ;  -w <= box.
  MatrixXd G1 = MatrixXd::Zero(m + 1 + 2 * n, n + 1);
  VectorXd h1(m + 1 + 2 * n);
  G1.topLeftCorner(m, n) = red.Gw;
  G1.block(0, n, m, 1).setConstant(-1.0);
  h1.head(m) = red.hw;
  G1(m, n) = -1.0;
  h1(m) = 1.0;
  G1.block(m + 1, 0, n, n).setIdentity();
  G1.block(m + 1 + n, 0, n, n) = -MatrixXd::Identity(n, n);
  h1.tail(2 * n).setConstant(box);
  const MatrixXd H1 = MatrixXd::Zero(n + 1, n + 1);
  VectorXd g1 = VectorXd::Zero(n + 1);
  g1(n) = 1.0;
  IpmSettings set;
  set.max_iter = 100;
  set.tol = 1e-12;
  const IpmResult r = interior_point(H1, g1, G1, h1, set);
  iterations += r.iterations;
  // t is an upper bound on the minimal violation; t - gap is a lower bound (weak duality, when
  // the dual residual is small). Return the lower bound: the problem is called infeasible only
  // when even the lower bound exceeds the threshold.
  out.converged = r.approx_converged;
  out.lower = std::max(0.0, r.w(n) - std::abs(r.gap));
  return out;
}

}  // namespace

ReferenceResult solve_reference(const OcpProblem& p) {
  ReferenceResult result;
  const DenseQp qp = build_dense(p);
  const Reduced red = reduce(qp);

  // Phase 2.
  IpmSettings set;
  set.obj_offset = red.f0;
  const bool eq_ok = red.eq_residual <= 1e-10 * (1.0 + inf_norm(qp.e)) && red.const_violation <= 1e-10;
  if (eq_ok) {
    const IpmResult ipm = interior_point(red.Hw, red.gw, red.Gw, red.hw, set);
    result.iterations = ipm.iterations;
    if (ipm.approx_converged) {
      VectorXd w = ipm.w;
      VectorXd lam_kept = ipm.lam;
      const Polished pol = polish(red.Hw, red.gw, red.Gw, red.hw, ipm);
      if (pol.ok) {
        w = pol.w;
        lam_kept = pol.lam;
        result.polished = true;
      }
      const VectorXd z = red.zp + red.Z * w;
      VectorXd lam = VectorXd::Zero(qp.G.rows());
      for (size_t j = 0; j < red.kept.size(); ++j) lam(red.kept[j]) = lam_kept(static_cast<Index>(j));
      const VectorXd grad = qp.H * z + qp.g + qp.G.transpose() * lam;
      const VectorXd nu = qp.E.rows() > 0 ? VectorXd(red.qr_Et.solve(-grad)) : VectorXd(0);
      const VectorXd stat = grad + qp.E.transpose() * nu;
      double compl_res = 0.0;
      const VectorXd slack = qp.h - qp.G * z;
      for (Index i = 0; i < slack.size(); ++i) compl_res = std::max(compl_res, lam(i) * std::abs(slack(i)));

      result.sol = unstack(p, z);
      result.objective = ocp_objective(p, result.sol);
      const double viol = ocp_max_violation(p, result.sol);
      const double stat_res = inf_norm(stat);
      result.kkt_residual = std::max({stat_res, viol, compl_res});

      // Duals in the OCP layout.
      OcpDuals& d = result.duals;
      d.pi.assign(p.N + 1, VectorXd::Zero(p.nx));
      d.y.assign(p.N, VectorXd::Zero(p.nc));
      d.y.push_back(VectorXd::Zero(p.nc_N));
      d.yu.assign(p.N, VectorXd::Zero(p.nu));
      for (size_t j = 0; j < qp.eq.size(); ++j) {
        const RowInfo& ri = qp.eq[j];
        const double v = nu(static_cast<Index>(j));
        switch (ri.kind) {
          case RowKind::Initial: d.pi[0](ri.i) = -v; break;
          case RowKind::Dynamics: d.pi[ri.k + 1](ri.i) = -v; break;
          case RowKind::Poly: d.y[ri.k](ri.i) += v; break;
          case RowKind::Input: d.yu[ri.k](ri.i) += v; break;
        }
      }
      for (size_t j = 0; j < qp.in.size(); ++j) {
        const RowInfo& ri = qp.in[j];
        const double v = ri.sign * lam(static_cast<Index>(j));
        if (ri.kind == RowKind::Poly) d.y[ri.k](ri.i) += v;
        if (ri.kind == RowKind::Input) d.yu[ri.k](ri.i) += v;
      }

      const double d_scale = 1.0 + inf_norm(qp.g) + inf_norm(qp.H * z);
      if (viol <= 1e-9 * (1.0 + inf_norm(z)) && stat_res <= 1e-8 * d_scale) {
        result.status = RefStatus::Solved;
        return result;
      }
    }
  }

  // Phase 1: is there any point at all?
  int it1 = 0;
  const Phase1 ph1 = phase1_min_violation(red, it1);
  result.iterations += it1;
  result.min_violation = std::max({ph1.lower, red.const_violation, red.eq_residual});
  const bool proven = red.eq_residual > kInfeasibleViolation || red.const_violation > kInfeasibleViolation ||
                      (ph1.converged && ph1.lower > kInfeasibleViolation);
  result.status = proven ? RefStatus::Infeasible : RefStatus::Failed;
  result.duals = OcpDuals{};
  if (result.status == RefStatus::Infeasible) {
    result.sol = OcpSolution{};
    result.objective = 0.0;
  }
  return result;
}

// ---------------------------------------------------------------------------------------------

namespace {

bool finite_bound(double b) { return std::abs(b) < kNoBound; }

/// Multiplier y of lo <= v <= hi: sign and complementarity errors.
void check_bound_multiplier(double v, double lo, double hi, double y, OcpKktErrors& e) {
  if (finite_bound(lo) && finite_bound(hi) && lo == hi) return;  // equality: either sign
  if (y > 0.0) {
    if (!finite_bound(hi)) e.dual_sign = std::max(e.dual_sign, y);
    else e.complementarity = std::max(e.complementarity, y * std::abs(hi - v));
  } else if (y < 0.0) {
    if (!finite_bound(lo)) e.dual_sign = std::max(e.dual_sign, -y);
    else e.complementarity = std::max(e.complementarity, -y * std::abs(v - lo));
  }
}

}  // namespace

OcpKktErrors ocp_kkt_errors(const OcpProblem& p, const OcpSolution& s, const OcpDuals& d) {
  if (static_cast<int>(d.pi.size()) != p.N + 1 || static_cast<int>(d.y.size()) != p.N + 1 ||
      static_cast<int>(d.yu.size()) != p.N) {
    throw std::invalid_argument("ocp_kkt_errors: OcpDuals sizes do not match the OcpProblem");
  }
  OcpKktErrors e;
  e.primal = ocp_max_violation(p, s);
  double scale = 1.0;
  auto track = [&](const VectorXd& residual, std::initializer_list<const VectorXd*> terms) {
    e.stationarity_abs = std::max(e.stationarity_abs, inf_norm(residual));
    for (const VectorXd* t : terms) scale = std::max(scale, inf_norm(*t));
  };
  for (int k = 0; k <= p.N; ++k) {
    const MatrixXd Qs = 0.5 * (p.Q[k] + p.Q[k].transpose());
    const VectorXd Cy = p.C[k].transpose() * d.y[k];
    if (k < p.N) {
      const MatrixXd Rs = 0.5 * (p.R[k] + p.R[k].transpose());
      const VectorXd gx = Qs * s.x[k] + p.S[k] * s.u[k] + p.q[k];
      const VectorXd Api = p.A[k].transpose() * d.pi[k + 1];
      track(gx + Api - d.pi[k] + Cy, {&gx, &Api, &d.pi[k], &Cy});
      const VectorXd gu = p.S[k].transpose() * s.x[k] + Rs * s.u[k] + p.r[k];
      const VectorXd Bpi = p.B[k].transpose() * d.pi[k + 1];
      const VectorXd Dy = p.D[k].transpose() * d.y[k];
      track(gu + Bpi + Dy + d.yu[k], {&gu, &Bpi, &Dy, &d.yu[k]});
      const VectorXd row = p.C[k] * s.x[k] + p.D[k] * s.u[k];
      for (int i = 0; i < p.nc; ++i) check_bound_multiplier(row(i), p.lb[k](i), p.ub[k](i), d.y[k](i), e);
      for (int i = 0; i < p.nu; ++i) check_bound_multiplier(s.u[k](i), p.lbu[k](i), p.ubu[k](i), d.yu[k](i), e);
    } else {
      const VectorXd gx = Qs * s.x[k] + p.q[k];
      track(gx - d.pi[k] + Cy, {&gx, &d.pi[k], &Cy});
      const VectorXd row = p.C[k] * s.x[k];
      for (int i = 0; i < p.nc_N; ++i) check_bound_multiplier(row(i), p.lb[k](i), p.ub[k](i), d.y[k](i), e);
    }
  }
  e.stationarity = e.stationarity_abs / scale;
  return e;
}

int ocp_count_active(const OcpProblem& p, const OcpSolution& s, double tol) {
  int n = 0;
  for (int k = 0; k <= p.N; ++k) {
    const int rows = k < p.N ? p.nc : p.nc_N;
    if (rows == 0) continue;
    VectorXd v = p.C[k] * s.x[k];
    if (k < p.N) v += p.D[k] * s.u[k];
    for (int i = 0; i < rows; ++i) {
      bool free_part = p.C[k].row(i).cwiseAbs().maxCoeff() > 0.0;
      if (k < p.N) {
        for (int j = 0; j < p.nu; ++j) free_part = free_part || (p.D[k](i, j) != 0.0 && p.lbu[k](j) != p.ubu[k](j));
      }
      if (!free_part) continue;
      if ((finite_bound(p.lb[k](i)) && v(i) - p.lb[k](i) <= tol) ||
          (finite_bound(p.ub[k](i)) && p.ub[k](i) - v(i) <= tol)) {
        ++n;
      }
    }
  }
  for (int k = 0; k < p.N; ++k) {
    for (int j = 0; j < p.nu; ++j) {
      if (p.lbu[k](j) == p.ubu[k](j)) continue;
      if ((finite_bound(p.lbu[k](j)) && s.u[k](j) - p.lbu[k](j) <= tol) ||
          (finite_bound(p.ubu[k](j)) && p.ubu[k](j) - s.u[k](j) <= tol)) {
        ++n;
      }
    }
  }
  return n;
}

}  // namespace locopush::test
