// Outcome types shared by every generated QP solver (stage 1, stage 2 and their variants).
//
// A solver never ends the program and never throws: it returns a QpResult whose status says
// what happened. What a status means for the robot (use the plan, shift the previous plan,
// hold) is the caller's decision, not the solver's.
#pragma once

#include <cstdint>

namespace locopush::mpc {

/// A bound whose magnitude is at least this is "no bound" on that side.
constexpr double kNoBound = 1e20;

enum class QpStatus : std::uint8_t {
  Solved,            ///< stationarity, primal and complementarity residuals within tolerance
  IterationCap,      ///< the iteration cap was reached first; the iterate is not a solution
  PrimalInfeasible,  ///< contradictory bounds, or a certificate that no point meets the constraints
  NumericalFailure,  ///< a Riccati pivot was not positive (indefinite or singular step)
  BadInput,          ///< NaN/Inf in the data, or data that break the declared structure
};

constexpr int kQpStatusCount = 5;

/// Names indexed by the status value (for logs and the benchmark's JSON).
constexpr const char* kQpStatusNames[kQpStatusCount] = {
    "solved", "iteration_cap", "primal_infeasible", "numerical_failure", "bad_input"};

constexpr const char* to_string(QpStatus s) {
  return kQpStatusNames[static_cast<int>(s)];
}

/// Final KKT residuals of the returned iterate, all infinity norms (absolute, unscaled).
struct QpResiduals {
  double stationarity = 0.0;     ///< gradient of the Lagrangian w.r.t. the free variables
  double primal = 0.0;           ///< dynamics and inequality (slack) residuals
  double complementarity = 0.0;  ///< mean of s_i z_i over the active inequality sides
};

struct QpResult {
  QpStatus status = QpStatus::BadInput;
  int iterations = 0;  ///< Newton steps taken
  QpResiduals residuals;
  /// What "Solved" required of `residuals` on this problem: the spec's tolerances scaled by
  /// the size of the gradients, of the iterate and of the cost (see docs/solver.md).
  QpResiduals tolerances;
  double objective = 0.0;  ///< cost of the returned iterate (0 when the data were rejected)
};

enum class WarmStart : std::uint8_t {
  Cold,  ///< ignore any previous solution
  Warm,  ///< start from the previous solution, shifted by QpOptions::shift_steps
};

enum class NewContacts : std::uint8_t {
  Cold,   ///< a changed pattern of fixed inputs starts the solve cold
  Carry,  ///< keep the previous solution; newly free inputs and their sides start cold
};

struct QpOptions {
  WarmStart warm_start = WarmStart::Cold;
  /// How far the horizon moved since the previous solve, in prediction steps, in [0, 1]:
  /// 1 when the solve period equals the step (the previous solution is shifted by one step),
  /// solve_period / dt when it is shorter (the shift interpolates between neighbouring steps).
  double shift_steps = 1.0;
  /// What a warm start does where the pattern of fixed inputs (swing feet) differs from the
  /// previous solve's after the shift: carry the previous solution over and start only the
  /// newly free inputs and the sides they enter from the cold values (Carry), or start the
  /// whole solve cold (Cold).
  NewContacts on_new_contacts = NewContacts::Carry;
  /// Newton steps allowed; clamped to [0, the spec's compile-time cap].
  int max_iterations = 1 << 30;
};

}  // namespace locopush::mpc
