// Primal-dual interior-point method for OCP QPs with a Riccati-recursion Newton step.
//
// This is the hand-written algorithm core behind every generated solver. It is a class
// template over a structure type `St` that the generator writes per stage (codegen/): the
// dimensions, the inequality sides that may exist, tolerances, the problem-data struct and
// small kernels specialised to the declared structure (diagonal weights, zero cross terms,
// the sparsity of the polytopic rows). docs/solver.md explains the method and the reasons.
//
// Memory: everything lives in the object; its size is a compile-time constant. No heap, no
// recursion, every loop bounded by a compile-time size or the iteration cap.
//
// Problem (k = 0..N-1, plus the terminal step N):
//   min  sum_k 1/2 x'Q x + x'S u + 1/2 u'R u + q'x + r'u  +  1/2 x_N'Q_N x_N + q_N'x_N
//   s.t. x_0 = x0,  x_{k+1} = A x_k + B u_k + c_k,
//        lb <= C x_k + D u_k <= ub,  lbu <= u_k <= ubu,  lb_N <= C_N x_N <= ub_N.
// Inputs with lbu == ubu are fixed: they are removed from the Newton step at that stage (the
// Riccati recursion runs on the m_k <= nu free inputs), and rows that only see fixed inputs
// become constants that are checked once and dropped.
#pragma once

#include "mpc/ipm_common.hpp"
#include "mpc/ipm_driver.hpp"
#include "mpc/qp_types.hpp"
#include "mpc/small_blas.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

namespace locopush::mpc::core {

template <class St>
class RiccatiIpm : public IpmDriver<RiccatiIpm<St>, St> {
  using Base = IpmDriver<RiccatiIpm<St>, St>;
  friend Base;

 public:
  using Structure = St;
  static constexpr int N = St::N;
  static constexpr int NX = St::nx;
  static constexpr int NU = St::nu;
  static constexpr int NC = St::nc;
  static constexpr int NCN = St::nc_N;
  static constexpr int kMaxIterations = St::kMaxIterations;  ///< the spec's cap
  static constexpr int NS = St::kNumSides;    ///< inequality sides per step k < N
  static constexpr int NSN = St::kNumSidesN;  ///< inequality sides on the terminal state
  static constexpr int kSideStore = NS > 0 ? NS : 1;
  static constexpr int kSideStoreN = NSN > 0 ? NSN : 1;
  static constexpr int kRowStore = (NC > NCN ? NC : NCN) > 0 ? (NC > NCN ? NC : NCN) : 1;
  static constexpr int kExtRows = NC + NU;  ///< polytopic rows, then one row per input
  static constexpr int kExtStore = (kExtRows > NCN ? kExtRows : NCN) > 0
                                       ? (kExtRows > NCN ? kExtRows : NCN)
                                       : 1;
  static_assert(N >= 1 && NX >= 1 && NU >= 1, "empty dimensions");
  static_assert(NU <= 127, "free-input indices are stored as int8");

  using Problem = typename St::Problem;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using MatUU = Eigen::Matrix<double, NU, NU, (NU == 1 ? Eigen::ColMajor : Eigen::RowMajor)>;
  using MatUUc = Eigen::Matrix<double, NU, NU>;  ///< column-major (L_)

  // solve(), begin() / iterate() (slices), result(), the cap path: IpmDriver's.
  const VecX& state(int k) const { return x_[k]; }  ///< x_k, k = 0..N
  const VecU& input(int k) const { return u_[k]; }  ///< u_k, k = 0..N-1 (fixed inputs included)

 private:
  using typename Base::Measures;
  using typename Base::Rhs;
  using Base::is_free_;
  using Base::m_;
  using Base::n_active_;
  using Base::warm_valid_;

  // ---- sides: one-sided inequalities "value - lower >= 0" or "upper - value >= 0" ----
  static constexpr int side_count(int k) { return k < N ? NS : NSN; }
  static constexpr int side_row(int k, int i) { return k < N ? St::kSideRow[i] : St::kSideRowN[i]; }
  static constexpr bool side_upper(int k, int i) {
    return k < N ? St::kSideUpper[i] : St::kSideUpperN[i];
  }
  static double row_lower(const Problem& p, int k, int j) {
    if (k == N) return St::terminal_lower(p, j);
    return j < NC ? St::row_lower(p, k, j) : St::input_lower(p, k, j - NC);
  }
  static double row_upper(const Problem& p, int k, int j) {
    if (k == N) return St::terminal_upper(p, j);
    return j < NC ? St::row_upper(p, k, j) : St::input_upper(p, k, j - NC);
  }

  // ---- the driver's hooks (mpc/ipm_driver.hpp) ----
  QpStatus setup(const Problem& p);
  void prepare(const Problem&) {}
  void start_cold(const Problem& p);
  void start_warm(const Problem& p, double shift, bool pattern_changed,
                  const bool (&was_free)[N][NU], bool (&newly_free)[N][NU]);
  Measures evaluate(const Problem& p);
  /// The measures after take_step(p, alpha) without evaluating the residuals again: they are
  /// linear in the iterate and the Newton step zeroes their linearisation, so each becomes
  /// (1 - alpha) times itself (docs/solver.md, "Residuals after a step"). `last` holds the
  /// measures before the step.
  static constexpr bool kMeasuresAfterStep = true;
  Measures measures_after_step(double alpha, const Measures& last);
  bool factorise(const Problem& p);
  void direction(const Problem& p, Rhs mode, double sigma_mu) {
    build_rhs(p, mode, sigma_mu);
    back_substitute(p);
    side_directions(p);
  }
  double max_step(double fraction) const;
  double mu_after(double alpha) const;
  void take_step(const Problem& p, double alpha);
  bool infeasibility_certificate(const Problem& p, const Measures& m);
  double objective_at_end(const Problem& p) const { return objective(p); }

  // ---- the pieces ----
  void place_slacks(const Problem& p, double floor, double mu0, bool keep_duals,
                    const bool (*newly_free)[NU] = nullptr);
  void extended_rows(const Problem& p, int k, const VecX& x, const VecU& u, double* v) const;
  template <int M>
  bool factor_step(const Problem& p, int k, const MatXX& Pn, MatXX& Pk, bool need_p);
  template <std::size_t... Ms>
  bool factor_dispatch(const Problem& p, int k, const MatXX& Pn, MatXX& Pk, bool need_p,
                       std::index_sequence<Ms...>);
  void build_rhs(const Problem& p, Rhs mode, double sigma_mu);
  void back_substitute(const Problem& p);
  template <int M>
  void backward_step(const Problem& p, int k, VecX& pn);
  template <int M>
  void forward_step(const Problem& p, int k);
  template <std::size_t... Ms>
  void substitute_dispatch(const Problem& p, int k, VecX* pn, std::index_sequence<Ms...>);
  void side_directions(const Problem& p);
  double objective(const Problem& p) const;

  // One inequality side: slack s >= 0 and multiplier z >= 0 of "value - lower - s = 0" or
  // "upper - value - s = 0", with the Newton direction and the residuals of the current solve.
  // An inactive side holds s = 1, z = 0 (place_slacks); its other fields are never read.
  struct Side {
    double s;
    double z;
    double ds;
    double dz;
    double rs;  ///< slack residual: value - lower - s, or upper - value - s
    double rc;  ///< complementarity right-hand side of the current direction
  };
  Side& side(int k, int i) { return k < N ? side_[k][i] : side_N_[i]; }
  const Side& side(int k, int i) const { return k < N ? side_[k][i] : side_N_[i]; }
  bool active(int k, int i) const { return k < N ? active_[k][i] : active_N_[i]; }
  // The active sides of step k in ascending order (setup() lists them): the loops over the
  // sides visit only these, in the order a loop over every side with a test would.
  int active_count(int k) const { return k < N ? active_count_[k] : (NSN > 0 ? active_count_[N] : 0); }
  int active_side(int k, int n) const { return active_list_[k][n]; }
  void barrier_weights(int k, double* w) const;

  // Column i of B_k on its declared rows (every row for a dense B).
  template <std::size_t... Is, class Dst>
  static void p_times_b_column(const MatXX& P, const MatXU& B, int i, Dst& dst, std::index_sequence<Is...>);
  template <int I, class Dst, std::size_t... Ns>
  static void p_times_b_column_at(const MatXX& P, const MatXU& B, Dst& dst, std::index_sequence<Ns...>);
  static double b_col_dot(const MatXU& B, int i, const VecX& h);
  static void b_col_axpy(const MatXU& B, int i, double t, VecX& y);
  template <int M, std::size_t... As>
  static void solve_yt(Eigen::Matrix<double, NX, M>& Yt, const Eigen::Matrix<double, M, M>& L,
                       const double* inv_pivot, std::index_sequence<As...>);
  template <int A, int M>
  static void solve_yt_column(Eigen::Matrix<double, NX, M>& Yt, const Eigen::Matrix<double, M, M>& L,
                              const double* inv_pivot);
  template <int M, std::size_t... Bs>
  static void solve_lower_columns(const MatUUc& L, VecU& v, std::index_sequence<Bs...>);
  template <int M, std::size_t... As>
  static bool cholesky(Eigen::Matrix<double, M, M>& R, double* inv_pivot, std::index_sequence<As...>);
  template <int A, int M>
  static bool cholesky_column(Eigen::Matrix<double, M, M>& R, double* inv_pivot);

  // ---- iterate (kept between solves for the warm start) ----
  VecX x_[N + 1];
  VecU u_[N];
  VecX lam_[N + 1];  ///< lam_[k+1]: multiplier of the dynamics of step k (lam_[0] unused)
  Side side_[N][kSideStore];
  Side side_N_[kSideStoreN];
  bool active_[N][kSideStore];
  bool active_N_[kSideStoreN];
  static constexpr int kListStore = kSideStore > kSideStoreN ? kSideStore : kSideStoreN;
  static_assert(kListStore <= 127, "side indices are stored as int8");
  std::int8_t active_list_[N + 1][kListStore];
  std::int8_t active_count_[N + 1];

  // ---- Newton step ----
  VecX dx_[N + 1];
  VecU du_[N];

  // ---- residuals and the LQ subproblem's gradient ----
  VecX rdyn_[N];  ///< A x_k + B u_k + c_k - x_{k+1}
  VecX rx_[N + 1];
  VecU ru_[N];
  VecX gx_[N + 1];
  VecU gu_[N];

  // ---- Riccati factors ----
  MatXU Yt_[N];  ///< (L^{-1} (S~' + B'PA))', first m_k columns
  /// Cholesky factor of R + B'PB, leading m_k x m_k block, its diagonal inverted. Column-major:
  /// both triangular solves of the back-substitution run down its columns.
  MatUUc L_[N];
  VecX Pd_[N];  ///< P_{k+1} rdyn_k
  VecU v_[N];   ///< L^{-1} (r + B'h), first m_k entries
  MatXX P_[2];  ///< cost-to-go Hessians, rolling over two steps

  // ---- structure of this solve (is_free_, m_, n_active_: the driver's) ----
  std::int8_t free_[N][NU];
};

// ======================================================================================
// Implementation
// ======================================================================================

// ---- setup: free inputs, dropped rows, bound consistency, side activity ----------------

template <class St>
QpStatus RiccatiIpm<St>::setup(const Problem& p) {
  // Contradictory bounds first: they make the problem infeasible whatever the structure.
  for (int k = 0; k <= N; ++k) {
    const int rows = k < N ? kExtRows : NCN;
    for (int j = 0; j < rows; ++j) {
      const double lo = row_lower(p, k, j);
      const double hi = row_upper(p, k, j);
      if (is_bound(lo) && is_bound(hi) && lo > hi) return QpStatus::PrimalInfeasible;
    }
  }
  // Free and fixed inputs. A group of inputs (a foot's three forces) is fixed or free as a
  // whole: the Riccati step exists only for the free-input counts the groups allow.
  for (int k = 0; k < N; ++k) {
    int m = 0;
    for (int i = 0; i < NU; ++i) {
      const double lo = St::input_lower(p, k, i);
      const bool fixed = is_bound(lo) && lo == St::input_upper(p, k, i);
      is_free_[k][i] = !fixed;
      if (!fixed) free_[k][m++] = static_cast<std::int8_t>(i);
    }
    m_[k] = static_cast<std::int8_t>(m);
    bool group_free[St::kNumInputGroups];
    bool group_seen[St::kNumInputGroups];
    for (int g = 0; g < St::kNumInputGroups; ++g) group_free[g] = group_seen[g] = false;
    for (int i = 0; i < NU; ++i) {
      const int g = St::kInputGroup[i];
      if (group_seen[g] && group_free[g] != is_free_[k][i]) return QpStatus::BadInput;
      group_seen[g] = true;
      group_free[g] = is_free_[k][i];
    }
  }
  // Rows that see no free input (and no state) are constants: check them, then drop them.
  n_active_ = 0;
  for (int k = 0; k <= N; ++k) {
    const int rows = k < N ? kExtRows : NCN;
    bool kept[kExtStore];
    for (int j = 0; j < rows; ++j) {
      if (k == N) {
        kept[j] = true;
      } else if (j >= NC) {
        kept[j] = is_free_[k][j - NC];
      } else {
        kept[j] = St::row_uses_free(p, k, j, is_free_[k]);
      }
    }
    if (k < N && NC > 0) {
      double g[kRowStore];
      const VecX zero_x = VecX::Zero();
      VecU u_fixed = VecU::Zero();
      for (int i = 0; i < NU; ++i) {
        if (!is_free_[k][i]) u_fixed(i) = St::input_lower(p, k, i);
      }
      St::rows(p, k, zero_x, u_fixed, g);
      for (int j = 0; j < NC; ++j) {
        if (kept[j]) continue;
        const double lo = St::row_lower(p, k, j);
        const double hi = St::row_upper(p, k, j);
        const double tol = St::kTolPrimal * (1.0 + std::fabs(g[j]));
        if ((is_bound(lo) && g[j] < lo - tol) || (is_bound(hi) && g[j] > hi + tol)) {
          return QpStatus::PrimalInfeasible;
        }
      }
    }
    // Which declared sides take part; a bound on an undeclared side breaks the structure.
    bool declared_lo[kExtStore];
    bool declared_hi[kExtStore];
    for (int j = 0; j < rows; ++j) declared_lo[j] = declared_hi[j] = false;
    bool* act = k < N ? active_[k] : active_N_;
    int listed = 0;
    for (int i = 0; i < side_count(k); ++i) {
      const int j = side_row(k, i);
      const bool upper = side_upper(k, i);
      (upper ? declared_hi : declared_lo)[j] = true;
      const double b = upper ? row_upper(p, k, j) : row_lower(p, k, j);
      act[i] = kept[j] && is_bound(b);
      if (act[i]) active_list_[k][listed++] = static_cast<std::int8_t>(i);
    }
    active_count_[k] = static_cast<std::int8_t>(listed);
    n_active_ += listed;
    for (int j = 0; j < rows; ++j) {
      if (!kept[j]) continue;
      if ((!declared_lo[j] && is_bound(row_lower(p, k, j))) ||
          (!declared_hi[j] && is_bound(row_upper(p, k, j)))) {
        return QpStatus::BadInput;
      }
    }
  }
  return QpStatus::Solved;
}

// ---- starting points ---------------------------------------------------------------------

template <class St>
void RiccatiIpm<St>::start_cold(const Problem& p) {
  x_[0] = St::x0(p);
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < NU; ++i) {
      u_[k](i) = cold_input(St::input_lower(p, k, i), St::input_upper(p, k, i), !is_free_[k][i]);
    }
    x_[k + 1].setZero();
    St::A_times_add(p, k, x_[k], x_[k + 1]);
    St::B_times_add(p, k, u_[k], x_[k + 1]);
    x_[k + 1] += St::c(p, k);
  }
  for (int k = 0; k <= N; ++k) lam_[k].setZero();
  place_slacks(p, St::kColdSlackFloor, St::kColdMu, false);
}

// A newly free input usually is a foot whose touchdown the sampled pattern now reaches one
// step earlier: the previous solution has it free one step later. It then takes that step's
// value, and the sides of the rows it enters take that step's multipliers (the steps share
// their rows' layout); it is no longer "newly free" for place_slacks. Without such a source
// it keeps the cold value and place_slacks starts its sides cold.
template <class St>
void RiccatiIpm<St>::start_warm(const Problem& p, double shift, bool pattern_changed,
                                const bool (&was_free)[N][NU], bool (&newly_free)[N][NU]) {
  // Move the previous solution `shift` steps earlier: w_k <- (1 - shift) w_k + shift w_{k+1},
  // the last step kept. shift = 1 is the classic shift by one step.
  const double keep = 1.0 - shift;
  for (int k = 0; k + 1 < N; ++k) {
    bool carried[NU];
    bool any = false;
    for (int i = 0; i < NU; ++i) {
      carried[i] = newly_free[k][i] && was_free[k + 1][i];
      any = any || carried[i];
    }
    if (shift > 0.0) u_[k] = keep * u_[k] + shift * u_[k + 1];
    if (!any) {
      if (shift > 0.0) {
        for (int i = 0; i < NS; ++i) side_[k][i].z = keep * side_[k][i].z + shift * side_[k + 1][i].z;
      }
      continue;
    }
    for (int i = 0; i < NS; ++i) {
      const int j = St::kSideRow[i];
      const bool from_next = j >= NC ? carried[j - NC] : St::row_uses_free(p, k, j, carried);
      side_[k][i].z = from_next ? side_[k + 1][i].z : keep * side_[k][i].z + shift * side_[k + 1][i].z;
    }
    for (int i = 0; i < NU; ++i) {
      if (!carried[i]) continue;
      u_[k](i) = u_[k + 1](i);
      newly_free[k][i] = false;
    }
  }
  if (shift > 0.0) {
    for (int k = 0; k < N; ++k) x_[k] = keep * x_[k] + shift * x_[k + 1];
    for (int k = 1; k < N; ++k) lam_[k] = keep * lam_[k] + shift * lam_[k + 1];
  }
  x_[0] = St::x0(p);
  this->place_warm_inputs(p, newly_free, u_);
  // After a change of pattern the solution moves further than between two solves of one
  // pattern (tens of newtons on every step): the start keeps the primal point but stands
  // further from the boundary, at the spec's new_contacts slack floor and mu.
  if (pattern_changed) {
    place_slacks(p, St::kNewContactsSlackFloor, St::kNewContactsMu, true, newly_free);
  } else {
    place_slacks(p, St::kWarmSlackFloor, St::kWarmMu, true, newly_free);
  }
}

// Slacks from the current primal point, pushed to at least `floor`; duals kept (warm) but
// raised so that s*z >= mu0, or set to mu0/s (cold). Inactive sides hold s = 1, z = 0. The
// sides of rows that a newly free input enters (when `newly_free` is given) start cold.
template <class St>
void RiccatiIpm<St>::place_slacks(const Problem& p, double floor, double mu0, bool keep_duals,
                                  const bool (*newly_free)[NU]) {
  for (int k = 0; k <= N; ++k) {
    double v[kExtStore];
    if (k < N) {
      extended_rows(p, k, x_[k], u_[k], v);
    } else {
      St::rows_N(p, x_[N], v);
    }
    bool any_new = false;
    if (newly_free != nullptr && k < N) {
      for (int i = 0; i < NU; ++i) any_new = any_new || newly_free[k][i];
    }
    for (int i = 0; i < side_count(k); ++i) {
      Side& sd = side(k, i);
      if (!active(k, i)) {
        sd.s = 1.0;
        sd.z = 0.0;
        continue;
      }
      const int j = side_row(k, i);
      bool fresh = false;
      if (any_new) {
        fresh = j >= NC ? newly_free[k][j - NC] : St::row_uses_free(p, k, j, newly_free[k]);
      }
      const double fl = fresh ? St::kColdSlackFloor : floor;
      const double m0 = fresh ? St::kColdMu : mu0;
      const double slack = side_upper(k, i) ? row_upper(p, k, j) - v[j] : v[j] - row_lower(p, k, j);
      const double s = slack > fl ? slack : fl;
      const double z_min = m0 / s;
      sd.s = s;
      sd.z = (keep_duals && !fresh && sd.z > z_min) ? sd.z : z_min;
    }
  }
}

// Values of the extended rows: the polytopic rows C x + D u, then the inputs.
template <class St>
void RiccatiIpm<St>::extended_rows(const Problem& p, int k, const VecX& x, const VecU& u,
                                   double* v) const {
  St::rows(p, k, x, u, v);
  for (int i = 0; i < NU; ++i) v[NC + i] = u(i);
}

// ---- residuals ---------------------------------------------------------------------------

template <class St>
typename RiccatiIpm<St>::Measures RiccatiIpm<St>::evaluate(const Problem& p) {
  Measures m;
  double sz = 0.0;
  for (int k = 0; k <= N; ++k) {
    VecX gx;
    VecU gu = VecU::Zero();
    double v[kExtStore];
    // The cost from its gradient: with gx = Q x + S u + q and gu = R u + S'x + r, the stage's
    // 1/2 x'Qx + x'Su + 1/2 u'Ru + q'x + r'u is 1/2 (x'gx + u'gu + q'x + r'u).
    if (k < N) {
      St::cost_gradient(p, k, x_[k], u_[k], gx, gu);
      extended_rows(p, k, x_[k], u_[k], v);
      m.objective += 0.5 * (x_[k].dot(gx) + u_[k].dot(gu) + St::q(p, k).dot(x_[k]) + St::r(p, k).dot(u_[k]));
    } else {
      St::cost_gradient_N(p, x_[N], gx);
      St::rows_N(p, x_[N], v);
      m.objective += 0.5 * (x_[N].dot(gx) + St::q(p, N).dot(x_[N]));
    }
    // Constraint forces: y_j = z_upper - z_lower per extended row.
    double y[kExtStore];
    const int rows = k < N ? kExtRows : NCN;
    for (int j = 0; j < rows; ++j) y[j] = 0.0;
    for (int n = 0; n < active_count(k); ++n) {
      const int i = active_side(k, n);
      Side& sd = side(k, i);
      const int j = side_row(k, i);
      if (side_upper(k, i)) {
        sd.rs = row_upper(p, k, j) - v[j] - sd.s;
        y[j] += sd.z;
      } else {
        sd.rs = v[j] - row_lower(p, k, j) - sd.s;
        y[j] -= sd.z;
      }
      m.primal = max_of(m.primal, std::fabs(sd.rs));
      m.dual_max = max_of(m.dual_max, sd.z);
      sz += sd.s * sd.z;
    }
    VecX fx = VecX::Zero();  // constraint part of the gradient
    VecU fu = VecU::Zero();
    if (k < N) {
      St::At_times_add(p, k, lam_[k + 1], fx);
      St::Bt_times_add(p, k, lam_[k + 1], fu);
      St::rows_transpose(p, k, y, fx, fu);
      for (int i = 0; i < NU; ++i) fu(i) += y[NC + i];
    } else {
      St::rows_transpose_N(p, y, fx);
    }
    if (k >= 1) {
      fx -= lam_[k];
      rx_[k] = gx + fx;
      m.stationarity = max_of(m.stationarity, rx_[k].template lpNorm<Eigen::Infinity>());
      m.gradient_scale = max_of(m.gradient_scale, gx.template lpNorm<Eigen::Infinity>());
      m.ray_stationarity = max_of(m.ray_stationarity, fx.template lpNorm<Eigen::Infinity>());
      m.dual_max = max_of(m.dual_max, lam_[k].template lpNorm<Eigen::Infinity>());
      m.primal_scale = max_of(m.primal_scale, x_[k].template lpNorm<Eigen::Infinity>());
    }
    if (k < N) {
      ru_[k] = gu + fu;
      for (int a = 0; a < m_[k]; ++a) {
        const int i = free_[k][a];
        m.stationarity = max_of(m.stationarity, std::fabs(ru_[k](i)));
        m.gradient_scale = max_of(m.gradient_scale, std::fabs(gu(i)));
        m.ray_stationarity = max_of(m.ray_stationarity, std::fabs(fu(i)));
        m.primal_scale = max_of(m.primal_scale, std::fabs(u_[k](i)));
      }
      rdyn_[k].setZero();
      St::A_times_add(p, k, x_[k], rdyn_[k]);
      St::B_times_add(p, k, u_[k], rdyn_[k]);
      rdyn_[k] += St::c(p, k) - x_[k + 1];
      m.primal = max_of(m.primal, rdyn_[k].template lpNorm<Eigen::Infinity>());
    }
  }
  m.gradient_scale = max_of(m.gradient_scale, m.ray_stationarity);
  m.mu = n_active_ > 0 ? sz / n_active_ : 0.0;
  return m;
}

// After take_step(p, alpha) every residual evaluate() forms is (1 - alpha) times the one
// before, in exact arithmetic: the dynamics, the stationarity in x and u, and the slack rows
// are linear in (x, u, lam, s, z), every variable moves by alpha times its direction, and
// the direction zeroes their linearisation (the complementarity, the one nonlinear residual,
// is not among them). So the residual vectors the next right-hand side reads are scaled, and
// so are their norms (rounding is monotone, so the largest scaled entry is the scaled
// largest one). The mean complementarity and the largest multiplier are formed again; the
// scales and the objective, which only set the tolerances, are the last evaluation's. The
// driver evaluates again wherever these measures come near an end of the solve.
template <class St>
typename RiccatiIpm<St>::Measures RiccatiIpm<St>::measures_after_step(double alpha, const Measures& last) {
  const double keep = 1.0 - alpha;
  Measures m = last;
  m.stationarity = keep * last.stationarity;
  m.primal = keep * last.primal;
  m.dual_max = 0.0;
  double sz = 0.0;
  for (int k = 0; k <= N; ++k) {
    for (int n = 0; n < active_count(k); ++n) {
      Side& sd = side(k, active_side(k, n));
      sd.rs *= keep;
      m.dual_max = max_of(m.dual_max, sd.z);
      sz += sd.s * sd.z;
    }
    if (k >= 1) {
      rx_[k] *= keep;
      m.dual_max = max_of(m.dual_max, lam_[k].template lpNorm<Eigen::Infinity>());
    }
    if (k < N) {
      ru_[k] *= keep;
      rdyn_[k] *= keep;
    }
  }
  m.mu = n_active_ > 0 ? sz / n_active_ : 0.0;
  return m;
}

// ---- Riccati factorisation ---------------------------------------------------------------

// Barrier weight of each extended row: the sum over its active sides of z / s.
template <class St>
void RiccatiIpm<St>::barrier_weights(int k, double* w) const {
  const int rows = k < N ? kExtRows : NCN;
  for (int j = 0; j < rows; ++j) w[j] = 0.0;
  for (int n = 0; n < active_count(k); ++n) {
    const int i = active_side(k, n);
    w[side_row(k, i)] += side(k, i).z / side(k, i).s;
  }
}

template <class St>
bool RiccatiIpm<St>::factorise(const Problem& p) {
  MatXX& PN = P_[N & 1];
  PN.setZero();
  St::add_state_weight(p, N, PN);
  if constexpr (NCN > 0) {
    double w[kExtStore];
    barrier_weights(N, w);
    St::rows_hessian_N(p, w, PN);
  }
  for (int k = N - 1; k >= 0; --k) {
    const MatXX& Pn = P_[(k + 1) & 1];
    MatXX& Pk = P_[k & 1];
    if (!factor_dispatch(p, k, Pn, Pk, k > 0, typename St::FreeCounts{})) return false;
  }
  return true;
}

template <class St>
template <std::size_t... Ms>
bool RiccatiIpm<St>::factor_dispatch(const Problem& p, int k, const MatXX& Pn, MatXX& Pk,
                                     bool need_p, std::index_sequence<Ms...>) {
  bool ok = false;
  const int m = m_[k];
  static_cast<void>(((m == static_cast<int>(Ms)
                          ? (ok = factor_step<static_cast<int>(Ms)>(p, k, Pn, Pk, need_p), true)
                          : false) ||
                     ...));
  return ok;
}

// One backward Riccati step at stage k with M free inputs (compile-time, so every product
// below is a fixed-size one on exactly the blocks that exist):
//   Ruu = R~ + B'P B,  Rux' = S~ + A'P B,  L L' = Ruu,  Yt = Rux' L^{-T},
//   P_k = Q~ + A'P A - Yt Yt',  Pd_k = P rdyn_k
// where Q~, S~, R~ include the barrier terms of the inequality rows and input bounds, and B
// holds only the free columns. Symmetric products are formed on their lower triangle.
template <class St>
template <int M>
bool RiccatiIpm<St>::factor_step(const Problem& p, int k, const MatXX& Pn, MatXX& Pk,
                                 bool need_p) {
  double w[kExtStore];
  barrier_weights(k, w);
  Pd_[k].setZero();
  mul_add_n(Pn, rdyn_[k], Pd_[k]);
  if (need_p) {
    MatXX PA;
    St::P_times_A(p, k, Pn, PA);
    Pk.setZero();
    St::add_state_weight(p, k, Pk);
    St::add_At_M_lower(p, k, PA, Pk);
  }
  if constexpr (M > 0) {
    const auto& B = St::B(p, k);
    // Hessian of the stage in the free inputs (lower triangle is what the Cholesky reads).
    Eigen::Matrix<double, M, M> Ruu;
    {
      MatUU Huu = MatUU::Zero();
      St::rows_hessian_uu(p, k, w, Huu);
      for (int a = 0; a < M; ++a) {
        const int ia = free_[k][a];
        for (int b = 0; b < M; ++b) Ruu(a, b) = Huu(ia, free_[k][b]);
        Ruu(a, a) += w[NC + ia];
      }
      St::add_input_weight_free(p, k, free_[k], M, Ruu);
    }
    Eigen::Matrix<double, NX, M> PB;
    if constexpr (St::kSparseB) {
      for (int a = 0; a < M; ++a) {
        auto column = PB.col(a);
        p_times_b_column(Pn, B, free_[k][a], column, std::make_index_sequence<NU>{});
      }
      for (int a = 0; a < M; ++a) {
        for (int b = 0; b <= a; ++b) Ruu(a, b) += b_col_dot(B, free_[k][a], PB.col(b));
      }
    } else {
      Eigen::Matrix<double, NX, M> Bf;
      for (int a = 0; a < M; ++a) Bf.col(a) = B.col(free_[k][a]);
      mul_nn(Pn, Bf, PB);
      mul_tn_add_lower(Bf, PB, Ruu);
    }
    Eigen::Matrix<double, NX, M> Yt;  // becomes (L^{-1} Rux)'
    St::At_times(p, k, PB, Yt);
    if constexpr (St::kHasCrossTerms) {
      MatXU Hxu = MatXU::Zero();
      St::cross_hessian(p, k, w, need_p ? &Pk : static_cast<MatXX*>(nullptr), Hxu);
      for (int a = 0; a < M; ++a) Yt.col(a) += Hxu.col(free_[k][a]);
    }
    // Cholesky Ruu = L L' in place (lower triangle). A pivot must keep a fraction of its
    // diagonal entry: anything less means Ruu is (numerically) not positive definite.
    // The reciprocals of the pivots are kept: every later solve multiplies by them (a
    // division's latency sits on the recursion's critical path).
    double inv_pivot[M];
    if (!cholesky(Ruu, inv_pivot, std::make_index_sequence<M>{})) return false;
    // Yt = Rux' L^{-T}, column by column.
    solve_yt(Yt, Ruu, inv_pivot, std::make_index_sequence<M>{});
    if (need_p) sub_outer_lower(Yt, Pk);
    for (int a = 0; a < M; ++a) Ruu(a, a) = inv_pivot[a];
    L_[k].template topLeftCorner<M, M>() = Ruu;
    Yt_[k].template leftCols<M>() = Yt;
  } else if constexpr (St::kHasCrossTerms) {
    MatXU Hxu = MatXU::Zero();
    St::cross_hessian(p, k, w, need_p ? &Pk : static_cast<MatXX*>(nullptr), Hxu);
  }
  if (need_p) mirror_lower(Pk);
  return true;
}

// ---- products with the declared patterns of A_k and B_k ----------------------------------------

// dst = P B(:, i) on column i's declared rows (i in 0..nu-1, as every free index is).
// Dispatched on i at run time to a sum whose rows
// are compile-time constants, so the column is formed in registers in one pass. The terms are
// added in the order of the pattern, as the loop over it that this replaces did, which started
// from zero: the sums are the same but for the sign of an all-zero entry.
template <class St>
template <std::size_t... Is, class Dst>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::p_times_b_column(const MatXX& P, const MatXU& B, int i,
                                                          Dst& dst, std::index_sequence<Is...>) {
  static_cast<void>(
      ((i == static_cast<int>(Is)
            ? (p_times_b_column_at<static_cast<int>(Is)>(
                   P, B, dst, std::make_index_sequence<St::kBColStart[Is + 1] - St::kBColStart[Is]>{}),
               true)
            : false) ||
       ...));
}

template <class St>
template <int I, class Dst, std::size_t... Ns>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::p_times_b_column_at(const MatXX& P, const MatXU& B, Dst& dst,
                                                             std::index_sequence<Ns...>) {
  constexpr int kStart = St::kBColStart[I];
  if constexpr (sizeof...(Ns) == 0) {
    dst.setZero();
  } else {
    dst = (... + (P.col(St::kBRow[kStart + Ns]) * B(St::kBRow[kStart + Ns], I)));
  }
}

// Dot products and updates with a column of B stay dense: a vectorised pass over its nx
// entries costs less than visiting its declared rows one by one.
template <class St>
EIGEN_ALWAYS_INLINE double RiccatiIpm<St>::b_col_dot(const MatXU& B, int i, const VecX& h) {
  return B.col(i).dot(h);
}

template <class St>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::b_col_axpy(const MatXU& B, int i, double t, VecX& y) {
  y += t * B.col(i);
}

// Cholesky R = L L' in place on the lower triangle, column by column (left-looking): column A
// is (R(A:, A) - sum over b < A of L(A:, b) L(A, b)) / L(A, A), with L(A, A) the square root
// of its first entry. Each term is a fixed-size update of contiguous rows, so it runs in
// vector registers, and the terms are taken off one at a time in the order of b, as the
// entry-by-entry loop this replaces did (same operations, same rounding). The columns unroll
// at compile time; the && fold stops at the first pivot that fails.
template <class St>
template <int M, std::size_t... As>
EIGEN_ALWAYS_INLINE bool RiccatiIpm<St>::cholesky(Eigen::Matrix<double, M, M>& R, double* inv_pivot,
                                                  std::index_sequence<As...>) {
  return (cholesky_column<static_cast<int>(As), M>(R, inv_pivot) && ...);
}

template <class St>
template <int A, int M>
EIGEN_ALWAYS_INLINE bool RiccatiIpm<St>::cholesky_column(Eigen::Matrix<double, M, M>& R,
                                                         double* inv_pivot) {
  const double pivot_floor = St::kPivotFloor * std::fabs(R(A, A));
  for (int b = 0; b < A; ++b) R.col(A).template tail<M - A>() -= R.col(b).template tail<M - A>() * R(A, b);
  const double d = R(A, A);
  if (!(d > pivot_floor)) return false;
  const double l = std::sqrt(d);
  const double inv = 1.0 / l;
  R(A, A) = l;
  inv_pivot[A] = inv;
  if constexpr (A + 1 < M) R.col(A).template tail<M - A - 1>() *= inv;
  return true;
}

template <class St>
template <int M, std::size_t... Bs>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::solve_lower_columns(const MatUUc& L, VecU& v,
                                                             std::index_sequence<Bs...>) {
  constexpr int kM = M;
  const auto column = [&](auto b_const) {
    constexpr int b = decltype(b_const)::value;
    v(b) *= L(b, b);
    if constexpr (b + 1 < kM) {
      v.template segment<kM - b - 1>(b + 1) -= L.col(b).template segment<kM - b - 1>(b + 1) * v(b);
    }
  };
  (column(std::integral_constant<int, static_cast<int>(Bs)>{}), ...);
  static_cast<void>(column);  // M = 0: no column
}

// Yt <- Yt L^{-T} for the lower-triangular L whose pivots' reciprocals are inv_pivot: column A
// is (Yt.col(A) - Yt(:, 0..A-1) L(A, 0..A-1)') / L(A, A). The columns are unrolled at compile
// time (a fold over A, not a recursion), so each one is a single fixed-size lazy product.
template <class St>
template <int M, std::size_t... As>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::solve_yt(Eigen::Matrix<double, NX, M>& Yt,
                                                  const Eigen::Matrix<double, M, M>& L,
                                                  const double* inv_pivot, std::index_sequence<As...>) {
  (solve_yt_column<static_cast<int>(As), M>(Yt, L, inv_pivot), ...);
}

template <class St>
template <int A, int M>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::solve_yt_column(Eigen::Matrix<double, NX, M>& Yt,
                                                         const Eigen::Matrix<double, M, M>& L,
                                                         const double* inv_pivot) {
  if constexpr (A == 0) {
    Yt.col(0) *= inv_pivot[0];
  } else {
    const VecX y = Yt.col(A) - Yt.template leftCols<A>().lazyProduct(L.row(A).template head<A>().transpose());
    Yt.col(A) = y * inv_pivot[A];
  }
}

// ---- right-hand sides and back-substitution ------------------------------------------------

// Gradient of the LQ subproblem: the stationarity residual plus the barrier terms
//   rho_j = sum over the sides of row j (upper: +, lower: -) of (rc - z rs) / s,
// with rc = -s z (predictor) or sigma mu - s z - ds dz (corrector, ds dz of the predictor).
template <class St>
void RiccatiIpm<St>::build_rhs(const Problem& p, Rhs mode, double sigma_mu) {
  for (int k = 1; k <= N; ++k) gx_[k] = rx_[k];
  for (int k = 0; k < N; ++k) gu_[k] = ru_[k];
  for (int k = 0; k <= N; ++k) {
    double rho[kExtStore];
    const int rows = k < N ? kExtRows : NCN;
    for (int j = 0; j < rows; ++j) rho[j] = 0.0;
    for (int n = 0; n < active_count(k); ++n) {
      const int i = active_side(k, n);
      Side& sd = side(k, i);
      double rc = -sd.s * sd.z;
      if (mode == Rhs::Corrector) rc += sigma_mu - sd.ds * sd.dz;
      sd.rc = rc;
      const double t = (rc - sd.z * sd.rs) / sd.s;
      rho[side_row(k, i)] += side_upper(k, i) ? t : -t;
    }
    if (k < N) {
      VecX unused_x = VecX::Zero();
      St::rows_transpose(p, k, rho, k > 0 ? gx_[k] : unused_x, gu_[k]);
      for (int i = 0; i < NU; ++i) gu_[k](i) += rho[NC + i];
    } else {
      St::rows_transpose_N(p, rho, gx_[k]);
    }
  }
}

// Solves the LQ subproblem with the stored factors: backward for the affine terms, forward
// for the step (x_0 is fixed, so dx_0 = 0). Each step runs with its free-input count m_k as a
// compile-time constant (dispatched like the factorisation), so the triangular solves unroll.
template <class St>
void RiccatiIpm<St>::back_substitute(const Problem& p) {
  VecX pn = gx_[N];
  for (int k = N - 1; k >= 0; --k) substitute_dispatch(p, k, &pn, typename St::FreeCounts{});
  dx_[0].setZero();
  for (int k = 0; k < N; ++k) substitute_dispatch(p, k, nullptr, typename St::FreeCounts{});
}

// The backward step when `pn` is given (it holds p_{k+1} and becomes p_k), else the forward one.
template <class St>
template <std::size_t... Ms>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::substitute_dispatch(const Problem& p, int k, VecX* pn,
                                                             std::index_sequence<Ms...>) {
  const int m = m_[k];
  static_cast<void>(((m == static_cast<int>(Ms)
                          ? ((pn != nullptr ? backward_step<static_cast<int>(Ms)>(p, k, *pn)
                                            : forward_step<static_cast<int>(Ms)>(p, k)),
                             true)
                          : false) ||
                     ...));
}

// Backward: p_k = g~x_k + A'h - Y'v with h = P_{k+1} rdyn_k + p_{k+1}, v = L^{-1}(g~u + B'h).
// With every input free (M = nu) the free index is the input's own.
template <class St>
template <int M>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::backward_step(const Problem& p, int k, VecX& pn) {
  const VecX h = Pd_[k] + pn;
  const auto& B = St::B(p, k);
  VecU& v = v_[k];
  for (int a = 0; a < M; ++a) {
    const int i = M == NU ? a : free_[k][a];
    v(a) = gu_[k](i) + b_col_dot(B, i, h);
  }
  // v <- L^{-1} v by columns: v(b) is final once scaled (the diagonal holds 1 / L(b, b)) and is
  // then taken off the entries below it, one vector update a column, in the order the
  // row-by-row loop subtracted them.
  solve_lower_columns<M>(L_[k], v, std::make_index_sequence<M>{});
  if (k > 0) {
    pn = gx_[k];
    St::At_times_add(p, k, h, pn);
    if constexpr (M > 0) pn.noalias() -= Yt_[k].template leftCols<M>().lazyProduct(v.template head<M>());
  }
}

// Forward: du = -L^{-T}(Y dx + v), dx_{k+1} = A dx + B du + rdyn.
template <class St>
template <int M>
EIGEN_ALWAYS_INLINE void RiccatiIpm<St>::forward_step(const Problem& p, int k) {
  const auto& B = St::B(p, k);
  double t[M > 0 ? M : 1];
  for (int a = 0; a < M; ++a) t[a] = Yt_[k].col(a).dot(dx_[k]) + v_[k](a);
  for (int a = M - 1; a >= 0; --a) {
    double e = -t[a];
    for (int b = a + 1; b < M; ++b) e -= L_[k](b, a) * t[b];
    t[a] = e * L_[k](a, a);
  }
  // Formed in a local: the compiler cannot tell dx_ from the problem's B, so it has to assume
  // that each column's update of dx_[k + 1] in place could change B.
  VecX next = rdyn_[k];
  St::A_times_add(p, k, dx_[k], next);
  if constexpr (M == NU) {
    for (int a = 0; a < M; ++a) du_[k](a) = t[a];
    for (int a = 0; a < M; ++a) b_col_axpy(B, a, t[a], next);
  } else {
    du_[k].setZero();
    for (int a = 0; a < M; ++a) {
      const int i = free_[k][a];
      du_[k](i) = t[a];
      b_col_axpy(B, i, t[a], next);
    }
  }
  dx_[k + 1] = next;
}

// Slack and dual directions of every active side from the primal direction:
//   ds = rs + G dw (lower) or rs - G dw (upper),  dz = (rc - z ds) / s.
template <class St>
void RiccatiIpm<St>::side_directions(const Problem& p) {
  for (int k = 0; k <= N; ++k) {
    double gd[kExtStore];
    if (k < N) {
      extended_rows(p, k, dx_[k], du_[k], gd);
    } else {
      St::rows_N(p, dx_[N], gd);
    }
    for (int n = 0; n < active_count(k); ++n) {
      const int i = active_side(k, n);
      Side& sd = side(k, i);
      const double g = gd[side_row(k, i)];
      sd.ds = sd.rs + (side_upper(k, i) ? -g : g);
      sd.dz = (sd.rc - sd.z * sd.ds) / sd.s;
    }
  }
}

// Largest alpha in (0, 1] keeping s + alpha ds >= (1 - fraction) s and the same for z.
template <class St>
double RiccatiIpm<St>::max_step(double fraction) const {
  double alpha = 1.0;
  for (int k = 0; k <= N; ++k) {
    for (int n = 0; n < active_count(k); ++n) {
      const Side& sd = side(k, active_side(k, n));
      if (sd.ds < 0.0) alpha = min_of(alpha, -fraction * sd.s / sd.ds);
      if (sd.dz < 0.0) alpha = min_of(alpha, -fraction * sd.z / sd.dz);
    }
  }
  return alpha;
}

template <class St>
double RiccatiIpm<St>::mu_after(double alpha) const {
  double sz = 0.0;
  for (int k = 0; k <= N; ++k) {
    for (int n = 0; n < active_count(k); ++n) {
      const Side& sd = side(k, active_side(k, n));
      sz += (sd.s + alpha * sd.ds) * (sd.z + alpha * sd.dz);
    }
  }
  return n_active_ > 0 ? sz / n_active_ : 0.0;
}

// Takes the step. The multiplier direction comes from the stationarity of the LQ
// subproblem, swept backwards:
//   dlam_k = Q~ dx_k + S~ du_k + g~x_k + A' dlam_{k+1},  dlam_N = Q~_N dx_N + g~x_N.
template <class St>
void RiccatiIpm<St>::take_step(const Problem& p, double alpha) {
  VecX dlam = VecX::Zero();
  for (int k = N; k >= 1; --k) {
    VecX d = gx_[k];
    St::state_weight_times(p, k, dx_[k], d);
    if (k < N) {
      St::cross_weight_times(p, k, du_[k], d);
      St::At_times_add(p, k, dlam, d);
      if constexpr (St::kHasStateRows) {
        double w[kExtStore];
        barrier_weights(k, w);
        double g[kExtStore];
        St::rows(p, k, dx_[k], du_[k], g);
        for (int j = 0; j < NC; ++j) g[j] *= w[j];
        VecU unused = VecU::Zero();
        St::rows_transpose(p, k, g, d, unused);
      }
    } else if constexpr (NCN > 0) {
      double w[kExtStore];
      barrier_weights(N, w);
      double g[kExtStore];
      St::rows_N(p, dx_[N], g);
      for (int j = 0; j < NCN; ++j) g[j] *= w[j];
      St::rows_transpose_N(p, g, d);
    }
    dlam = d;
    lam_[k] += alpha * dlam;
  }
  for (int k = 0; k < N; ++k) {
    x_[k + 1] += alpha * dx_[k + 1];
    u_[k] += alpha * du_[k];
  }
  for (int k = 0; k <= N; ++k) {
    for (int n = 0; n < active_count(k); ++n) {
      Side& sd = side(k, active_side(k, n));
      sd.s += alpha * sd.ds;
      sd.z += alpha * sd.dz;
    }
  }
}

// ---- infeasibility -------------------------------------------------------------------------

// Farkas certificate from the (diverging) multipliers y = (lam, z): with the constraints
// written as E w + e0 = 0 and lo <= G w + g0 <= hi over the free variables w, no w exists if
//   E'lam + G'(z_up - z_lo) = 0   and   -lam'e0 + z_up'(hi - g0) - z_lo'(lo - g0) < 0.
// Both are tested relative to the size of y.
template <class St>
bool RiccatiIpm<St>::infeasibility_certificate(const Problem& p, const Measures& m) {
  if (!(m.dual_max > 0.0)) return false;
  const double scale = m.dual_max;
  if (m.ray_stationarity > St::kCertificateTolerance * scale) return false;
  double support = 0.0;
  VecX xbar = St::x0(p);
  for (int k = 0; k <= N; ++k) {
    double g0[kExtStore];
    if (k < N) {
      VecU ubar = VecU::Zero();
      for (int i = 0; i < NU; ++i) {
        if (!is_free_[k][i]) ubar(i) = St::input_lower(p, k, i);
      }
      extended_rows(p, k, xbar, ubar, g0);
      VecX e0 = St::c(p, k);
      St::B_times_add(p, k, ubar, e0);
      if (k == 0) St::A_times_add(p, 0, xbar, e0);
      support -= lam_[k + 1].dot(e0);
    } else {
      St::rows_N(p, xbar, g0);
    }
    for (int n = 0; n < active_count(k); ++n) {
      const int i = active_side(k, n);
      const int j = side_row(k, i);
      const double z = side(k, i).z;
      if (side_upper(k, i)) {
        support += z * (row_upper(p, k, j) - g0[j]);
      } else {
        support -= z * (row_lower(p, k, j) - g0[j]);
      }
    }
    xbar.setZero();
  }
  return support < -St::kCertificateTolerance * scale;
}

template <class St>
double RiccatiIpm<St>::objective(const Problem& p) const {
  double f = 0.0;
  for (int k = 0; k < N; ++k) f += St::cost_value(p, k, x_[k], u_[k]);
  return f + St::cost_value_N(p, x_[N]);
}

}  // namespace locopush::mpc::core
