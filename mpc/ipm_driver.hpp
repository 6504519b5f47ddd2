// The iteration both interior-point cores share: the solve's life cycle (begin, iterate in
// slices, finish), the convergence test and its tolerances, the warm start's choice between
// carrying the previous solution and starting cold, the warm restart, the cap path, and
// Mehrotra's predictor-corrector step. What an iteration computes on (the OCP's steps for
// RiccatiIpm, the condensed inputs for CondensedIpm) is the derived class's, through these
// hooks (CRTP: no virtual calls, everything inlines):
//
//   QpStatus setup(p)                          structure of the solve: free inputs, sides;
//                                               fills is_free_, m_, n_active_
//   void prepare(p)                            work once per solve before the start (condensing)
//   void start_cold(p), start_warm(p, shift, pattern_changed, was_free, newly_free)
//   Measures evaluate(p)                       residuals of the current iterate
//   Measures measures_after_step(alpha, last)  the measures after take_step, carried from
//                                               the last ones, where kMeasuresAfterStep says so
//   bool factorise(p)                          false: a pivot failed (NumericalFailure)
//   void direction(p, Rhs, sigma_mu)           a Newton direction from the factors
//   double max_step(fraction), mu_after(alpha), void take_step(p, alpha)
//   bool infeasibility_certificate(p, m)       at divergence or the cap
//   double objective_at_end(p)                 the returned iterate's cost (states made final)
//
// docs/solver.md describes the method. No heap, no recursion; every loop is bounded by a
// compile-time size or the iteration cap.
#pragma once

#include "mpc/ipm_common.hpp"
#include "mpc/qp_types.hpp"

#include <cmath>
#include <cstdint>

namespace locopush::mpc::core {

template <class Derived, class St>
class IpmDriver {
 public:
  using Structure = St;
  using Problem = typename St::Problem;
  static constexpr int N = St::N;
  static constexpr int NU = St::nu;
  static constexpr int kMaxIterations = St::kMaxIterations;  ///< the spec's cap

  /// Solves `p`. With a warm start, the previous solution held in this object is the
  /// starting point (after a failed or rejected solve the next one starts cold).
  /// Equivalent to begin(p, options) and iterate(p, cap).
  QpResult solve(const Problem& p, const QpOptions& options) {
    if (begin(p, options)) iterate(p, St::kMaxIterations);
    return result_;
  }

  /// A solve in slices (the executive gives each frame a fixed number of iterations):
  /// begin() checks the data, reads the structure and places the starting point; iterate()
  /// then runs at most `max_steps` Newton steps and says whether the solve has ended. `p`
  /// must stay unchanged until it has. begin() returns false when the solve ended at once
  /// (rejected data); result() is the outcome once ended, and iterate() after the end does
  /// nothing. The iterates are the same as one solve()'s whatever the slicing.
  bool begin(const Problem& p, const QpOptions& options);
  bool iterate(const Problem& p, int max_steps);
  bool in_progress() const { return in_progress_; }
  const QpResult& result() const { return result_; }
  int iterations_so_far() const { return it_; }
  int free_inputs(int k) const { return m_[k]; }  ///< m_k of the last solve

  /// The worst-case path, for the WCET report: every solve runs all of its capped iterations.
  /// Convergence and the divergence test are not checked, and the centring keeps the mean
  /// complementarity at least kCapPathMuFloor times its starting value, so the iterate never
  /// breaks down (a pivot or a certificate ending the solve early); every iteration does the
  /// same work as a normal one, predictor and corrector included. Solves end IterationCap
  /// (or PrimalInfeasible, when the certificate at the cap holds).
  /// For tests of the residuals carried through a step (kMeasuresAfterStep): those the solve
  /// in progress holds for its iterate, and whether they were carried; and the same
  /// evaluated. Evaluating replaces what was carried, so a test evaluates on a copy.
  struct HeldResiduals {
    QpResiduals residuals;
    bool carried = false;
  };
  HeldResiduals held_residuals() const { return {{meas_.stationarity, meas_.primal, meas_.mu}, carried_}; }
  QpResiduals evaluate_residuals(const Problem& p) {
    const Measures m = self().evaluate(p);
    return {m.stationarity, m.primal, m.mu};
  }

  void set_cap_path(bool on) { cap_path_ = on; }
  bool cap_path() const { return cap_path_; }
  static constexpr double kCapPathMuFloor = 1e-6;
  /// A warm-started solve that still has more than this fraction of its starting mean
  /// complementarity after St::kWarmRestartIterations iterations, or of the one it had halfway
  /// there, restarts cold.
  static constexpr double kWarmRestartProgress = 0.1;
  static constexpr int kWarmRestartHalfway = St::kWarmRestartIterations / 2;
  /// After a step whose scaled stationarity and primal residual both come within this factor
  /// of their tolerances, the residuals are evaluated, not carried (kMeasuresAfterStep).
  static constexpr double kExactWithin = 4.0;

 protected:
  enum class Rhs : std::uint8_t { Affine, Corrector };

  struct Measures {
    double stationarity = 0.0;
    double primal = 0.0;
    double mu = 0.0;
    double gradient_scale = 0.0;    ///< largest cost-gradient or constraint-force entry
    double primal_scale = 0.0;      ///< largest |x|, |u| (whatever the iterate holds)
    double dual_max = 0.0;          ///< largest |lambda|, z (0: no divergence test)
    double ray_stationarity = 0.0;  ///< constraint part of stationarity (no cost terms)
    double objective = 0.0;         ///< the cost at the iterate
  };

  // ---- structure of this solve (filled by the derived setup()) ----
  bool is_free_[N][NU];
  std::int8_t m_[N];
  int n_active_ = 0;

  // ---- state of the solve in progress (begin / iterate) ----
  QpResult result_{};
  Measures meas_{};  ///< residuals of the current iterate
  int it_ = 0;
  int cap_ = 0;
  double mu_start_ = 0.0;  ///< mean complementarity of the starting point
  double mu_halfway_ = 0.0;  ///< and of the iterate after kWarmRestartHalfway iterations
  bool in_progress_ = false;
  bool evaluated_ = false;  ///< meas_ holds the residuals of the current iterate
  bool cap_path_ = false;
  bool warm_started_ = false;  ///< the solve in progress started warm and has not restarted
  bool warm_valid_ = false;    ///< the iterate held is a solution to warm-start from
  bool stepped_ = false;       ///< the iterate is the last one's plus a step of alpha_
  bool exact_next_ = false;    ///< the next measures come from evaluate()
  bool carried_ = false;       ///< meas_ was carried through the last step
  double alpha_ = 0.0;

  /// The warm start's inputs `u` (the previous solution, shifted): a fixed or newly free
  /// input takes its cold value, every other one is clipped into its bounds.
  template <class VecU>
  void place_warm_inputs(const Problem& p, const bool (&newly_free)[N][NU], VecU* u) const {
    for (int k = 0; k < N; ++k) {
      for (int i = 0; i < NU; ++i) {
        const double lo = St::input_lower(p, k, i);
        const double hi = St::input_upper(p, k, i);
        double v = u[k](i);
        if (!is_free_[k][i] || newly_free[k][i]) {
          v = cold_input(lo, hi, !is_free_[k][i]);
        } else {
          if (is_bound(lo) && v < lo) v = lo;
          if (is_bound(hi) && v > hi) v = hi;
        }
        u[k](i) = v;
      }
    }
  }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
  bool finish(const Problem& p, QpStatus status);
};

// ======================================================================================
// Implementation
// ======================================================================================

template <class Derived, class St>
bool IpmDriver<Derived, St>::begin(const Problem& p, const QpOptions& options) {
  profile_phase(Phase::Setup);
  in_progress_ = false;
  evaluated_ = false;
  it_ = 0;
  result_ = QpResult{};
  if (!St::valid_data(p) || !std::isfinite(options.shift_steps)) {
    warm_valid_ = false;
    result_.status = QpStatus::BadInput;
    return false;
  }
  bool warm = options.warm_start == WarmStart::Warm && warm_valid_;
  bool was_free[N][NU];
  if (warm) {
    for (int k = 0; k < N; ++k) {
      for (int i = 0; i < NU; ++i) was_free[k][i] = is_free_[k][i];
    }
  }
  const QpStatus setup_status = self().setup(p);
  if (setup_status != QpStatus::Solved) {
    warm_valid_ = false;
    result_.status = setup_status;
    return false;
  }
  self().prepare(p);
  double shift = options.shift_steps;  // finite: checked above
  if (shift < 0.0) shift = 0.0;
  if (shift > 1.0) shift = 1.0;
  // Inputs free now that were fixed in the previous solve (one step later when the warm
  // start shifts by about one step; the repeated last step compares with itself). Their
  // previous values and the multipliers of the rows they enter belong to another active set.
  bool newly_free[N][NU];
  bool pattern_changed = false;
  if (warm) {
    const int offset = shift >= 0.5 ? 1 : 0;
    for (int k = 0; k < N; ++k) {
      const int kp = k + offset < N ? k + offset : N - 1;
      for (int i = 0; i < NU; ++i) {
        newly_free[k][i] = is_free_[k][i] && !was_free[kp][i];
        if (is_free_[k][i] != was_free[kp][i]) pattern_changed = true;
      }
    }
    if (pattern_changed && options.on_new_contacts == NewContacts::Cold) warm = false;
  }
  if (warm) {
    self().start_warm(p, shift, pattern_changed, was_free, newly_free);
  } else {
    self().start_cold(p);
  }
  warm_started_ = warm;
  cap_ = options.max_iterations;
  if (cap_ > St::kMaxIterations) cap_ = St::kMaxIterations;
  if (cap_ < 0) cap_ = 0;
  stepped_ = false;
  exact_next_ = false;
  mu_start_ = -1.0;  // set by the first evaluation
  mu_halfway_ = -1.0;  // set by the evaluation after kWarmRestartHalfway iterations
  in_progress_ = true;
  return true;
}

template <class Derived, class St>
bool IpmDriver<Derived, St>::finish(const Problem& p, QpStatus status) {
  result_.status = status;
  result_.iterations = it_;
  result_.residuals.stationarity = meas_.stationarity;
  result_.residuals.primal = meas_.primal;
  result_.residuals.complementarity = meas_.mu;
  result_.objective = self().objective_at_end(p);
  warm_valid_ = (status == QpStatus::Solved || status == QpStatus::IterationCap);
  in_progress_ = false;
  return true;
}

template <class Derived, class St>
bool IpmDriver<Derived, St>::iterate(const Problem& p, int max_steps) {
  if (!in_progress_) return true;
  int steps = 0;
  for (;;) {  // bounded: each pass takes a step, at most max_steps of them, and it_ <= cap_
    if (!evaluated_) {
      profile_phase(Phase::Residuals);
      // After a step the residuals are the last ones scaled (docs/solver.md, "Residuals
      // after a step"). That is cheaper than evaluating them where the solve goes on anyway:
      // when the scaled stationarity or primal residual stays above kExactWithin times its
      // tolerance (the last evaluation's), and the multipliers do not diverge. Everything
      // else, every end of a solve included, is decided, and reported, on an evaluation.
      QpResiduals& tol = result_.tolerances;
      bool by_step = false;
      if constexpr (Derived::kMeasuresAfterStep) {
        if (stepped_ && !exact_next_ && !cap_path_ && it_ < cap_) {  // the cap path: plain iterations
          const double keep = 1.0 - alpha_;
          by_step = keep * meas_.stationarity > kExactWithin * tol.stationarity ||
                    keep * meas_.primal > kExactWithin * tol.primal;
          if (by_step) meas_ = self().measures_after_step(alpha_, meas_);
        }
      }
      if (!by_step) meas_ = self().evaluate(p);
      carried_ = by_step;
      exact_next_ = false;
      evaluated_ = true;
      if (mu_start_ < 0.0) mu_start_ = meas_.mu;
      if (it_ == kWarmRestartHalfway && mu_halfway_ < 0.0) mu_halfway_ = meas_.mu;
      const bool diverging = meas_.dual_max > St::kDualDivergence * (1.0 + meas_.gradient_scale);
      if (by_step) {
        if (diverging) {
          exact_next_ = true;  // once: the next pass evaluates
          evaluated_ = false;
          continue;
        }
      } else {
        // Converged: stationarity relative to the size of the gradients, primal residuals
        // relative to the size of the iterate, and a duality gap (n mu) relative to the cost.
        tol.stationarity = St::kTolStationarity * (1.0 + meas_.gradient_scale);
        tol.primal = St::kTolPrimal * (1.0 + meas_.primal_scale);
        tol.complementarity = St::kTolGap * (1.0 + std::fabs(meas_.objective)) / (n_active_ > 0 ? n_active_ : 1);
        if (!cap_path_) {
          if (meas_.stationarity <= tol.stationarity && meas_.primal <= tol.primal && meas_.mu <= tol.complementarity) {
            return finish(p, QpStatus::Solved);
          }
          if (diverging && self().infeasibility_certificate(p, meas_)) {
            return finish(p, QpStatus::PrimalInfeasible);
          }
        }
        if (it_ >= cap_) {
          return finish(p, self().infeasibility_certificate(p, meas_) ? QpStatus::PrimalInfeasible
                                                                      : QpStatus::IterationCap);
        }
      }
      // A warm start can stall: a step's input jumps between its two bounds on every
      // iteration, both multipliers large, and the mean complementarity stays put while the
      // other residuals are met (docs/solver.md, "Warm restart"). Past the spec's count, a
      // solve whose mean complementarity has not fallen to kWarmRestartProgress of its start,
      // or of its value halfway there (a first step can take it down tenfold and then stall),
      // restarts cold, once, its iterations still counted against the same cap. Not on the
      // cap path, whose every iteration must be a plain one.
      if (warm_started_ && !cap_path_ && St::kWarmRestartIterations > 0 && it_ >= St::kWarmRestartIterations &&
          (meas_.mu > kWarmRestartProgress * mu_start_ ||
           (mu_halfway_ >= 0.0 && meas_.mu > kWarmRestartProgress * mu_halfway_))) {
        warm_started_ = false;
        self().start_cold(p);
        stepped_ = false;
        evaluated_ = false;
        continue;  // at most once per solve: warm_started_ stays false until the next begin()
      }
    }
    if (steps >= max_steps) return false;
    const Measures& m = meas_;
    profile_phase(Phase::Factorisation);
    if (!self().factorise(p)) return finish(p, QpStatus::NumericalFailure);
    // Predictor (affine-scaling) direction.
    profile_phase(Phase::BackSubstitution);
    self().direction(p, Rhs::Affine, 0.0);
    profile_phase(Phase::StepLength);
    if (n_active_ > 0) {
      const double mu_aff = self().mu_after(self().max_step(1.0));
      double ratio = m.mu > 0.0 ? mu_aff / m.mu : 0.0;
      if (ratio > 1.0) ratio = 1.0;
      double sigma_mu = ratio * ratio * ratio * m.mu;
      if (cap_path_) sigma_mu = max_of(sigma_mu, kCapPathMuFloor * mu_start_);
      // Corrector: centring plus the second-order term of the predictor.
      profile_phase(Phase::BackSubstitution);
      self().direction(p, Rhs::Corrector, sigma_mu);
      profile_phase(Phase::StepLength);
    }
    double tau = 1.0 - m.mu;  // fraction to the boundary, tends to 1 as mu -> 0
    if (tau < St::kFractionToBoundary) tau = St::kFractionToBoundary;
    if (tau > 0.999999) tau = 0.999999;
    const double alpha = n_active_ > 0 ? self().max_step(tau) : 1.0;
    self().take_step(p, alpha);
    stepped_ = true;
    alpha_ = alpha;
    ++it_;
    ++steps;
    evaluated_ = false;
  }
}

}  // namespace locopush::mpc::core
