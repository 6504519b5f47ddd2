// Slow, dense, obviously-correct reference solver for OcpProblem (test/host code only).
// The method is described at the top of reference_qp.cpp.
#pragma once

#include "test/mpc/reference/ocp_problem.hpp"

#include <Eigen/Dense>
#include <vector>

namespace locopush::test {

enum class RefStatus { Solved, Infeasible, Failed };

/// Lagrange multipliers in the OCP layout. Lagrangian convention:
///   L = f + pi_0'(x0 - x_0) + sum_k pi_{k+1}'(A_k x_k + B_k u_k + c_k - x_{k+1})
///         + sum_k y_k'(C_k x_k + D_k u_k) + y_N'(C_N x_N) + sum_k yu_k' u_k   (+ constants)
/// so that, at a solution,
///   Q_k x_k + S_k u_k + q_k + A_k' pi_{k+1} - pi_k + C_k' y_k = 0        (k < N)
///   Q_N x_N + q_N - pi_N + C_N' y_N = 0
///   S_k' x_k + R_k u_k + r_k + B_k' pi_{k+1} + D_k' y_k + yu_k = 0
/// A row or input multiplier is > 0 only where its upper bound is active, < 0 only where its
/// lower bound is active (either sign for a fixed input or a row with lb == ub).
struct OcpDuals {
  std::vector<Eigen::VectorXd> pi;  ///< N+1: pi[0] for x_0 = x0, pi[k+1] for dynamics step k
  std::vector<Eigen::VectorXd> y;   ///< N+1: polytopic rows (y[N] has nc_N rows)
  std::vector<Eigen::VectorXd> yu;  ///< N: input bounds
};

struct ReferenceResult {
  RefStatus status = RefStatus::Failed;
  OcpSolution sol;           ///< filled when Solved (best iterate otherwise, may be empty)
  double objective = 0.0;    ///< ocp_objective(p, sol) when Solved
  int iterations = 0;        ///< interior-point iterations, phase 2 (+ phase 1 if it ran)
  double kkt_residual = 0.0; ///< max of stationarity, primal violation, complementarity (absolute)
  // Extras beyond the minimal interface, for KKT checks and diagnostics:
  OcpDuals duals;                  ///< filled when Solved
  double min_violation = 0.0;      ///< phase-1 result (max-norm), when phase 1 ran
  bool polished = false;           ///< the active-set polish step was accepted
};

/// Solves the OCP QP densely: Solved (verified feasible, KKT residual small), Infeasible
/// (phase 1 proves the smallest achievable max-violation exceeds kInfeasibleViolation) or
/// Failed (neither could be established).
ReferenceResult solve_reference(const OcpProblem& p);

/// Threshold on the phase-1 minimal max-norm violation above which a problem is Infeasible.
constexpr double kInfeasibleViolation = 1e-7;

const char* to_string(RefStatus s);

/// The KKT conditions of an OCP at (s, d), evaluated directly from the OCP data (usable on any
/// solver's output whose multipliers follow the OcpDuals convention above).
struct OcpKktErrors {
  double stationarity = 0.0;      ///< largest gradient-of-Lagrangian entry / largest term in it
  double stationarity_abs = 0.0;  ///< the same, absolute
  double primal = 0.0;            ///< ocp_max_violation
  double dual_sign = 0.0;         ///< largest multiplier on an absent bound side / of wrong sign
  double complementarity = 0.0;   ///< max |multiplier| * distance to its bound
};
OcpKktErrors ocp_kkt_errors(const OcpProblem& p, const OcpSolution& s, const OcpDuals& d);

/// Number of active inequalities (within tol of a finite bound) at s: polytopic rows and input
/// bounds, leaving out fixed inputs (lbu == ubu) and rows that only involve fixed inputs (e.g.
/// the friction rows of a swing foot, which hold trivially as 0 <= 0).
int ocp_count_active(const OcpProblem& p, const OcpSolution& s, double tol);

}  // namespace locopush::test
