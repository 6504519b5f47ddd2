// Primal-dual interior-point method for OCP QPs whose only inequalities are input bounds,
// on the condensed problem: the states are eliminated once per solve, and the iterations
// run on the N nu inputs alone.
//
// The problem is the one of mpc/riccati_ipm.hpp without polytopic rows and cross terms:
//   min  sum_k 1/2 x'Q x + 1/2 u'R u + q'x + r'u  +  1/2 x_N'Q_N x_N + q_N'x_N
//   s.t. x_0 = x0,  x_{k+1} = A x_k + B u_k + c_k,  lbu <= u_k <= ubu.
// With w = (u_0, ..., u_{N-1}) and the states a function of w, the cost is
//   J(w) = 1/2 w'H w + g'w + c0,
// H dense (N nu)^2 and positive definite when R is. Each interior-point iteration then costs
// one product H w, one block LDL' factorisation of H + D (D the barrier's diagonal) and two
// pairs of triangular solves, against a Riccati recursion's pass over N steps of nx states:
// for stage 1 (N = 10, nx = 7, nu = 2) a 20 x 20 system in place of ten 7-state steps.
// docs/solver.md, "Stage 1: the condensed solver", has the numbers.
//
// Condensing (once per solve, in begin()): with P_N = Q_N and P_k = Q_k + A_k'P_{k+1}A_k,
//   H_jj = B_j'P_{j+1}B_j + R_j,   H_ij = B_i'(A_{i+1}' ... A_j') P_{j+1} B_j  (i < j),
// built column block by column block from the last step backwards, with one P in hand; g is
// the cost's gradient at w = 0 (the adjoint sweep along the free response x(w = 0)), and c0
// the cost of that response.
//
// The iteration is the Riccati core's, restated on w: the same residuals (stationarity of
// the free inputs, slack residuals), tolerances, starting points (cold, warm shifted by
// shift_steps, newly free inputs cold), Mehrotra predictor-corrector, fraction to the
// boundary, warm restart, cap path and begin/iterate slicing. With bounds only, bounds that
// contradict each other are the one way to be infeasible; setup() finds them, so no
// certificate is needed. Fixed inputs (lbu == ubu) keep their value: their rows and columns
// of the Newton system are the identity's.
//
// Memory: everything lives in the object; its size is a compile-time constant. No heap, no
// recursion, every loop bounded by a compile-time size or the iteration cap.
#pragma once

#include "mpc/ipm_common.hpp"
#include "mpc/ipm_driver.hpp"
#include "mpc/qp_types.hpp"
#include "mpc/small_blas.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace locopush::mpc::core {

template <class St>
class CondensedIpm : public IpmDriver<CondensedIpm<St>, St> {
  using Base = IpmDriver<CondensedIpm<St>, St>;
  friend Base;

 public:
  using Structure = St;
  static constexpr int N = St::N;
  static constexpr int NX = St::nx;
  static constexpr int NU = St::nu;
  static constexpr int NV = N * NU;  ///< condensed variables: every step's inputs
  static constexpr int kMaxIterations = St::kMaxIterations;  ///< the spec's cap
  static constexpr int NS = St::kNumSides;  ///< input-bound sides per step
  static_assert(N >= 1 && NX >= 1 && NU >= 1, "empty dimensions");
  static_assert(St::nc == 0 && St::nc_N == 0, "condensing is for problems with input bounds only");
  static_assert(!St::kHasCrossTerms, "condensing assumes S = 0");
  static_assert(NS >= 1, "an OCP without inequalities needs no interior point");

  using Problem = typename St::Problem;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using MatUU = Eigen::Matrix<double, NU, NU>;
  using VecV = Eigen::Matrix<double, NV, 1>;
  using MatVV = Eigen::Matrix<double, NV, NV>;
  static_assert(sizeof(VecU) == NU * sizeof(double), "the inputs must lie back to back");

  // solve(), begin() / iterate() (slices), result(), the cap path: IpmDriver's.
  const VecX& state(int k) const { return x_[k]; }  ///< x_k, k = 0..N, of the ended solve
  const VecU& input(int k) const { return u_[k]; }  ///< u_k, k = 0..N-1 (fixed inputs included)

 private:
  using typename Base::Measures;
  using typename Base::Rhs;
  using Base::is_free_;
  using Base::m_;
  using Base::meas_;
  using Base::n_active_;

  // The bound sides, as arrays over all N nu inputs: index 0 the lower sides
  // "u - lower - s = 0", 1 the upper ones "upper - u - s = 0", with slack s >= 0 and
  // multiplier z >= 0. A side that takes no part (no bound, or a fixed input) has mask 0,
  // s = 1, z = 0 and a zero direction, so it drops out of every sum without a branch.
  using ArrV = Eigen::Array<double, NV, 1>;
  static constexpr double kSign[2] = {1.0, -1.0};  ///< d(side value)/du: +1 lower, -1 upper
  struct Declared {
    bool side[2][NU > 0 ? NU : 1];
    constexpr const bool* operator[](int i) const { return side[i]; }
  };
  static constexpr Declared declared_sides() {
    Declared d{};
    for (int i = 0; i < NS; ++i) d.side[St::kSideUpper[i] ? 1 : 0][St::kSideRow[i]] = true;
    return d;
  }
  static constexpr Declared kDeclared = declared_sides();  ///< the spec's sides per input

  Eigen::Map<VecV> w() { return Eigen::Map<VecV>(u_[0].data()); }
  Eigen::Map<const VecV> w() const { return Eigen::Map<const VecV>(u_[0].data()); }

  // ---- the driver's hooks (mpc/ipm_driver.hpp) ----
  QpStatus setup(const Problem& p);
  void prepare(const Problem& p) { condense(p); }
  void start_cold(const Problem& p);
  void start_warm(const Problem& p, double shift, bool pattern_changed, const bool (&was_free)[N][NU],
                  bool (&newly_free)[N][NU]);
  static constexpr bool kMeasuresAfterStep = false;  ///< evaluate() after every step
  Measures evaluate(const Problem& p);
  bool factorise(const Problem& p);
  void direction(const Problem& p, Rhs mode, double sigma_mu);
  double max_step(double fraction) const;
  double mu_after(double alpha) const;
  void take_step(const Problem& p, double alpha);
  // Bounds that do not contradict each other always admit a point (setup() checks), so
  // there is nothing to certify: the cap is the only other way a solve ends.
  bool infeasibility_certificate(const Problem&, const Measures&) const { return false; }
  double objective_at_end(const Problem& p) {
    simulate_states(p);
    return meas_.objective;  // J(w) at the returned iterate
  }

  // ---- the pieces ----
  void condense(const Problem& p);
  void place_slacks(double floor, double mu0, bool keep_duals, const bool (*newly_free)[NU]);
  void mask_fixed(int r, int c, MatUU& S) const;
  bool invert_pivot_block(int a, const VecV& entry);
  void solve_factored(VecV& b) const;
  void simulate_states(const Problem& p);

  // ---- iterate (kept between solves for the warm start) ----
  VecX x_[N + 1];
  VecU u_[N];
  ArrV s_[2];
  ArrV z_[2];

  // ---- the sides' directions and residuals, and this solve's bounds ----
  ArrV ds_[2];
  ArrV dz_[2];
  ArrV rs_[2];      ///< slack residuals
  ArrV inv_s_[2];   ///< 1 / s and 1 / z (1 where z = 0) of the current iterate: a division
  ArrV inv_z_[2];   ///< each per side and iteration, the rest multiplies
  ArrV bound_[2];   ///< the bounds (0 where the mask is)
  ArrV mask_[2];    ///< 1 where the side takes part, else 0
  ArrV free_;       ///< 1 for a free input, 0 for a fixed one
  bool any_fixed_ = false;

  // ---- the condensed problem ----
  MatVV H_;   ///< Hessian of J(w), both triangles
  VecV g_;    ///< gradient of J at w = 0
  double c0_ = 0.0;  ///< J(0): the cost of the free response
  MatVV L_;   ///< block LDL' of H + D: W below the diagonal, the pivot blocks' inverses on it
  VecV r_;     ///< stationarity residual (free inputs; 0 on fixed ones)
  VecV dw_;    ///< Newton step
};

// ======================================================================================
// Implementation
// ======================================================================================

// ---- setup: free inputs, bound consistency, side activity --------------------------------

template <class St>
QpStatus CondensedIpm<St>::setup(const Problem& p) {
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < NU; ++i) {
      const double lo = St::input_lower(p, k, i);
      const double hi = St::input_upper(p, k, i);
      if (is_bound(lo) && is_bound(hi) && lo > hi) return QpStatus::PrimalInfeasible;
    }
  }
  n_active_ = 0;
  any_fixed_ = false;
  for (int k = 0; k < N; ++k) {
    int m = 0;
    for (int i = 0; i < NU; ++i) {
      const double lo = St::input_lower(p, k, i);
      is_free_[k][i] = !(is_bound(lo) && lo == St::input_upper(p, k, i));
      if (is_free_[k][i]) ++m;
    }
    m_[k] = static_cast<std::int8_t>(m);
    if (m < NU) any_fixed_ = true;
    // A group of inputs is fixed or free as a whole (the spec's input groups).
    if constexpr (St::kNumInputGroups < NU) {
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
    for (int i = 0; i < NU; ++i) {
      const int v = k * NU + i;
      free_(v) = is_free_[k][i] ? 1.0 : 0.0;
      for (int side = 0; side < 2; ++side) {
        const double b = side == 0 ? St::input_lower(p, k, i) : St::input_upper(p, k, i);
        const bool on = is_free_[k][i] && is_bound(b);
        if (on && !kDeclared[side][i]) return QpStatus::BadInput;  // a bound the spec did not declare
        mask_[side](v) = on ? 1.0 : 0.0;
        bound_[side](v) = on ? b : 0.0;
        if (on) ++n_active_;
      }
    }
  }
  return QpStatus::Solved;
}

// ---- condensing ----------------------------------------------------------------------------

template <class St>
void CondensedIpm<St>::condense(const Problem& p) {
  // The diagonal blocks, from the last step backwards with P = P_{j+1} in hand.
  MatXX P = MatXX::Zero();
  St::add_state_weight(p, N, P);
  std::int8_t all[NU];  // R_j on every input (a fixed one's row is replaced in factorise())
  for (int i = 0; i < NU; ++i) all[i] = static_cast<std::int8_t>(i);
  // B_k' with its columns (nu entries each) contiguous: the products B_i' Y below then sum
  // whole columns of the block, packets, in place of single products.
  Eigen::Matrix<double, NU, NX> Bt[N];
  for (int k = 0; k < N; ++k) Bt[k] = St::B(p, k).transpose();
  // Row-major: a row of Y is one packet for the propagation through A' (At_times_rows).
  using MatXUr = Eigen::Matrix<double, NX, NU, NU == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
  MatXUr Y[N];  // Y[j] = P_{j+1} B_j, then carried back through A_j', A_{j-1}', ...
  for (int j = N - 1; j >= 0; --j) {
    const MatXU& Bj = St::B(p, j);
    Y[j].noalias() = P.lazyProduct(Bj);
    MatUU Hjj;
    Hjj.noalias() = Bt[j].lazyProduct(Y[j]);
    St::add_input_weight_free(p, j, all, NU, Hjj);
    H_.template block<NU, NU>(j * NU, j * NU) = Hjj;
    if (j >= 1) {
      // P_j = Q_j + A_j' P_{j+1} A_j (lower triangle, then mirrored).
      MatXX M;
      St::P_times_A(p, j, P, M);  // M = P_{j+1} A_j: P is free again
      P.setZero();
      St::add_state_weight(p, j, P);
      St::add_At_M_lower(p, j, M, P);
      mirror_lower(P);
    }
  }
  // The blocks above the diagonal, row block i from the last but one backwards: every Y[j],
  // j > i, takes one more A_{i+1}', then H_ij = B_i' Y[j]. The propagations of one row block
  // are independent of each other, so they overlap (column by column, each would be a chain
  // of dependent products).
  for (int i = N - 2; i >= 0; --i) {
    for (int j = i + 1; j < N; ++j) {
      const MatXUr y = Y[j];
      St::At_times_rows(p, i + 1, y, Y[j]);
      MatUU Hij;
      Hij.noalias() = Bt[i].lazyProduct(Y[j]);
      H_.template block<NU, NU>(i * NU, j * NU) = Hij;
      H_.template block<NU, NU>(j * NU, i * NU) = Hij.transpose();
    }
  }
  // Gradient at w = 0: the free response forward, its adjoint backward.
  x_[0] = St::x0(p);
  for (int k = 0; k < N; ++k) {
    x_[k + 1] = St::c(p, k);
    St::A_times_add(p, k, x_[k], x_[k + 1]);
  }
  VecX lam;
  St::cost_gradient_N(p, x_[N], lam);
  const VecU zero_u = VecU::Zero();
  c0_ = St::cost_value_N(p, x_[N]);
  for (int k = N - 1; k >= 0; --k) {
    VecX gx;
    VecU gu;
    St::cost_gradient(p, k, x_[k], zero_u, gx, gu);
    c0_ += St::cost_value(p, k, x_[k], zero_u);
    St::Bt_times_add(p, k, lam, gu);
    g_.template segment<NU>(k * NU) = gu;
    St::At_times_add(p, k, lam, gx);
    lam = gx;
  }
}

// ---- starting points ---------------------------------------------------------------------

template <class St>
void CondensedIpm<St>::start_cold(const Problem& p) {
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < NU; ++i) {
      u_[k](i) = cold_input(St::input_lower(p, k, i), St::input_upper(p, k, i), !is_free_[k][i]);
    }
  }
  place_slacks(St::kColdSlackFloor, St::kColdMu, false, nullptr);
}

// As RiccatiIpm::start_warm without rows or states: the inputs and multipliers move `shift`
// steps earlier, a newly free input takes the next step's value when that one was free (its
// sides that step's multipliers), else its cold value.
template <class St>
void CondensedIpm<St>::start_warm(const Problem& p, double shift, bool pattern_changed,
                                  const bool (&was_free)[N][NU], bool (&newly_free)[N][NU]) {
  const double keep = 1.0 - shift;
  for (int k = 0; k + 1 < N; ++k) {
    bool carried[NU];
    for (int i = 0; i < NU; ++i) carried[i] = newly_free[k][i] && was_free[k + 1][i];
    if (shift > 0.0) u_[k] = keep * u_[k] + shift * u_[k + 1];
    for (int i = 0; i < NU; ++i) {
      const int v = k * NU + i;
      for (int side = 0; side < 2; ++side) {
        ArrV& z = z_[side];
        z(v) = carried[i] ? z(v + NU) : (shift > 0.0 ? keep * z(v) + shift * z(v + NU) : z(v));
      }
      if (!carried[i]) continue;
      u_[k](i) = u_[k + 1](i);
      newly_free[k][i] = false;
    }
  }
  this->place_warm_inputs(p, newly_free, u_);
  if (pattern_changed) {
    place_slacks(St::kNewContactsSlackFloor, St::kNewContactsMu, true, newly_free);
  } else {
    place_slacks(St::kWarmSlackFloor, St::kWarmMu, true, newly_free);
  }
}

// Slacks from the current inputs, pushed to at least `floor`; duals kept (warm) but raised
// so that s*z >= mu0, or set to mu0/s (cold). Inactive sides hold s = 1, z = 0; the sides of
// a newly free input (when `newly_free` is given) start cold.
template <class St>
void CondensedIpm<St>::place_slacks(double floor, double mu0, bool keep_duals, const bool (*newly_free)[NU]) {
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < NU; ++i) {
      const int v = k * NU + i;
      const bool fresh = newly_free != nullptr && newly_free[k][i];
      const double fl = fresh ? St::kColdSlackFloor : floor;
      const double m0 = fresh ? St::kColdMu : mu0;
      for (int side = 0; side < 2; ++side) {
        if (mask_[side](v) == 0.0) {
          s_[side](v) = 1.0;
          z_[side](v) = 0.0;
          continue;
        }
        const double slack = kSign[side] * (u_[k](i) - bound_[side](v));
        const double sv = slack > fl ? slack : fl;
        const double z_min = m0 / sv;
        s_[side](v) = sv;
        z_[side](v) = (keep_duals && !fresh && z_[side](v) > z_min) ? z_[side](v) : z_min;
      }
    }
  }
}

// ---- residuals ---------------------------------------------------------------------------

template <class St>
typename CondensedIpm<St>::Measures CondensedIpm<St>::evaluate(const Problem&) {
  Measures m;
  const auto wv = w();
  VecV grad;  // H w + g
  grad.noalias() = H_ * wv;
  const ArrV hw = grad.array();
  grad += g_;
  // J(w) = 1/2 w'(H w + g) + 1/2 g'w + c0 (it scales the gap's tolerance; the objective
  // reported at the end is the cost of the simulated states, objective()).
  m.objective = 0.5 * wv.dot(grad) + 0.5 * g_.dot(wv) + c0_;
  for (int side = 0; side < 2; ++side) {
    rs_[side] = mask_[side] * (kSign[side] * (wv.array() - bound_[side]) - s_[side]);
    m.primal = max_of(m.primal, rs_[side].abs().maxCoeff());
    inv_s_[side] = s_[side].inverse();
    inv_z_[side] = (z_[side] + (1.0 - mask_[side])).inverse();
  }
  const double sz = (s_[0] * z_[0] + s_[1] * z_[1]).sum();  // z = 0 on the sides not taking part
  const ArrV y = z_[1] - z_[0];  // the bounds' force on each input
  r_.array() = free_ * (grad.array() + y);
  m.stationarity = r_.array().abs().maxCoeff();
  // The scale of the sum's terms, as for a QP's relative tolerance: H w, g, the forces.
  m.gradient_scale = (free_ * hw.abs().max(g_.array().abs()).max(y.abs())).maxCoeff();
  m.primal_scale = (free_ * wv.array().abs()).maxCoeff();
  m.mu = n_active_ > 0 ? sz / n_active_ : 0.0;
  return m;
}

// ---- Newton step -------------------------------------------------------------------------

// L L' = H + D on the free inputs, D the barrier weights z / s of their sides; a fixed
// input's row and column are the identity's.
//
// By blocks of one step's nu inputs: every product is a fixed nu x nu one, whose sums are
// independent of each other (a scalar dot-product Cholesky is a chain of dependent
// additions, latency-bound at these sizes), over short loops whose code stays small.
template <class St>
bool CondensedIpm<St>::factorise(const Problem&) {
  // Right-looking by block columns: the updates of the trailing blocks are independent
  // products, no chain of sums.
  L_ = H_;
  L_.diagonal().array() += z_[0] * inv_s_[0] + z_[1] * inv_s_[1];  // z = 0 off the sides taking part
  if (any_fixed_) {
    for (int c = 0; c < N; ++c) {
      for (int r = c; r < N; ++r) {
        MatUU S = L_.template block<NU, NU>(r * NU, c * NU);
        mask_fixed(r, c, S);
        L_.template block<NU, NU>(r * NU, c * NU) = S;
      }
    }
  }
  const VecV entry = L_.diagonal();  // the pivots' floors are fractions of these
  for (int a = 0; a < N; ++a) {
    // Block LDL': the pivot block S_a = D_a keeps its inverse, the blocks below it become
    // W_ra = M_ra S_a^-1, and each trailing block loses W_ra M_ca'. No square root, and one
    // division per pivot, on the chain from one block column to the next.
    if (!invert_pivot_block(a, entry)) return false;
    const MatUU Sinv = L_.template block<NU, NU>(a * NU, a * NU);
    MatUU W[N];
    for (int r = a + 1; r < N; ++r) W[r].noalias() = L_.template block<NU, NU>(r * NU, a * NU).lazyProduct(Sinv);
    for (int c = a + 1; c < N; ++c) {
      const MatUU Mca_t = L_.template block<NU, NU>(c * NU, a * NU).transpose();
      for (int r = c; r < N; ++r) L_.template block<NU, NU>(r * NU, c * NU).noalias() -= W[r].lazyProduct(Mca_t);
    }
    for (int r = a + 1; r < N; ++r) L_.template block<NU, NU>(r * NU, a * NU) = W[r];
  }
  return true;
}

// A fixed input's row and column of the Newton system are the identity's.
template <class St>
void CondensedIpm<St>::mask_fixed(int r, int c, MatUU& S) const {
  for (int i = 0; i < NU; ++i) {
    for (int j = 0; j < NU; ++j) {
      const bool fixed_i = free_(r * NU + i) == 0.0;
      const bool fixed_j = free_(c * NU + j) == 0.0;
      if (fixed_i || fixed_j) S(i, j) = (r == c && i == j) ? 1.0 : 0.0;
    }
  }
}

// The pivot block a (symmetric, reduced by the block columns before it) replaced by its
// inverse, from its own LDL' factors: unit lower U and pivots d, inverse U^-T diag(1/d) U^-1.
// Each pivot must keep a fraction kPivotFloor of its entry in H + D (`entry`, before any
// reduction), else the system is (numerically) not positive definite.
template <class St>
EIGEN_ALWAYS_INLINE bool CondensedIpm<St>::invert_pivot_block(int a, const VecV& entry) {
  MatUU S = L_.template block<NU, NU>(a * NU, a * NU);
  double inv_d[NU];
  for (int j = 0; j < NU; ++j) {
    const double d = S(j, j);  // reduced by the pivots before j in this block
    if (!(d > St::kPivotFloor * std::fabs(entry(a * NU + j)))) return false;
    inv_d[j] = 1.0 / d;
    for (int r = j + 1; r < NU; ++r) {
      const double u = S(r, j) * inv_d[j];  // U(r, j)
      for (int c = j + 1; c <= r; ++c) S(r, c) -= u * S(c, j);
      S(r, j) = u;
    }
  }
  // V = U^-1 (unit lower), then S^-1 = V' diag(1/d) V.
  MatUU V = MatUU::Identity();
  for (int j = 0; j < NU; ++j) {
    for (int r = j + 1; r < NU; ++r) {
      double e = 0.0;
      for (int b = j; b < r; ++b) e -= S(r, b) * V(b, j);
      V(r, j) = e;
    }
  }
  MatUU DV = V;
  for (int j = 0; j < NU; ++j) DV.row(j) *= inv_d[j];
  L_.template block<NU, NU>(a * NU, a * NU).noalias() = V.transpose().lazyProduct(DV);
  return true;
}

// With M = W D W' (W unit lower by blocks, the pivot blocks' inverses on L_'s diagonal):
// forward W y = b by block columns, then y <- D^-1 y, then backward W' x = y, in place.
template <class St>
void CondensedIpm<St>::solve_factored(VecV& b) const {
  for (int a = 0; a < N; ++a) {
    const VecU y = b.template segment<NU>(a * NU);
    for (int r = a + 1; r < N; ++r) {
      b.template segment<NU>(r * NU).noalias() -= L_.template block<NU, NU>(r * NU, a * NU).lazyProduct(y);
    }
  }
  for (int a = N - 1; a >= 0; --a) {
    VecU e = L_.template block<NU, NU>(a * NU, a * NU).lazyProduct(b.template segment<NU>(a * NU));
    for (int r = a + 1; r < N; ++r) {
      e.noalias() -= L_.template block<NU, NU>(r * NU, a * NU).transpose().lazyProduct(b.template segment<NU>(r * NU));
    }
    b.template segment<NU>(a * NU) = e;
  }
}

// The direction for the complementarity target `rc` = -s z (predictor) or
// sigma mu - s z - ds dz (corrector): (H + D) dw = -(r + rho), with
//   rho_v = sum over the sides of input v (upper: +, lower: -) of (rc - z rs) / s,
// then ds = rs + dw (lower) or rs - dw (upper) and dz = (rc - z ds) / s.
template <class St>
void CondensedIpm<St>::direction(const Problem&, Rhs mode, double sigma_mu) {
  ArrV rc[2];
  dw_ = -r_;
  for (int side = 0; side < 2; ++side) {
    rc[side] = -s_[side] * z_[side];
    if (mode == Rhs::Corrector) rc[side] += sigma_mu * mask_[side] - ds_[side] * dz_[side];
    // The side's barrier term, with the sign of its value's derivative.
    dw_.array() += kSign[side] * (rc[side] - z_[side] * rs_[side]) * inv_s_[side];
  }
  // Fixed inputs have rhs 0 and identity rows: their step is 0.
  solve_factored(dw_);
  for (int side = 0; side < 2; ++side) {
    ds_[side] = rs_[side] + kSign[side] * mask_[side] * dw_.array();
    dz_[side] = (rc[side] - z_[side] * ds_[side]) * inv_s_[side];
  }
}

// Largest alpha in (0, 1] keeping s + alpha ds >= (1 - fraction) s and the same for z:
// fraction / max(fraction, largest -ds / s and -dz / z), from the inverses of the positive
// s and z (a z of a side not taking part is 0 with dz = 0; its inverse is taken of 1).
template <class St>
double CondensedIpm<St>::max_step(double fraction) const {
  double rate = fraction;
  for (int side = 0; side < 2; ++side) {
    rate = max_of(rate, (-ds_[side] * inv_s_[side]).maxCoeff());
    rate = max_of(rate, (-dz_[side] * inv_z_[side]).maxCoeff());
  }
  return fraction / rate;
}

template <class St>
double CondensedIpm<St>::mu_after(double alpha) const {
  double sz = 0.0;
  for (int side = 0; side < 2; ++side) {
    sz += ((s_[side] + alpha * ds_[side]) * (z_[side] + alpha * dz_[side])).sum();
  }
  return n_active_ > 0 ? sz / n_active_ : 0.0;
}

template <class St>
void CondensedIpm<St>::take_step(const Problem&, double alpha) {
  w() += alpha * dw_;
  for (int side = 0; side < 2; ++side) {
    s_[side] += alpha * ds_[side];
    z_[side] += alpha * dz_[side];
  }
}

// ---- the states of the returned iterate -------------------------------------

template <class St>
void CondensedIpm<St>::simulate_states(const Problem& p) {
  x_[0] = St::x0(p);
  for (int k = 0; k < N; ++k) {
    x_[k + 1] = St::c(p, k);
    St::A_times_add(p, k, x_[k], x_[k + 1]);
    St::B_times_add(p, k, u_[k], x_[k + 1]);
  }
}

}  // namespace locopush::mpc::core
