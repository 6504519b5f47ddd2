// Shared helpers of the generated-solver tests: random-problem counts, comparison against
// the reference solver, the recorded instances of test/mpc/data, and small checks. Test code
// only (CppUTest tests).
#pragma once

#include "test/mpc/ocp_convert.hpp"
#include "test/mpc/reference/ocp_text.hpp"
#include "test/mpc/reference/random_ocp.hpp"
#include "test/mpc/reference/reference_qp.hpp"

#include "mpc/qp_types.hpp"

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <CppUTest/TestHarness.h>

#ifndef LOCOPUSH_QP_RANDOM_COUNT
#define LOCOPUSH_QP_RANDOM_COUNT 1000
#endif
#ifndef LOCOPUSH_QP_SEQUENCE_LENGTH
#define LOCOPUSH_QP_SEQUENCE_LENGTH 200
#endif

namespace locopush::test {

/// Random problems per structure compared against the reference (1000 in native builds; the
/// cross and sanitizer builds set a smaller count, see test/mpc/CMakeLists.txt).
constexpr int kRandomProblemCount = LOCOPUSH_QP_RANDOM_COUNT;
/// Length of the closed-loop sequences of the warm-start tests (several contact changes).
constexpr int kSequenceLength = LOCOPUSH_QP_SEQUENCE_LENGTH;

constexpr double kObjectiveTolerance = 1e-6;  ///< relative to max(1, |reference objective|)
constexpr double kViolationTolerance = 1e-7;  ///< largest constraint violation

struct ReferenceComparison {
  int problems = 0;          ///< problems generated
  int reference_solved = 0;  ///< of which the reference solved (compared)
  int solved = 0;            ///< of which the generated solver solved
  double max_relative_objective_error = 0.0;
  double max_violation = 0.0;
  double max_stationarity = 0.0;     ///< largest reported residual over the solved problems
  double max_primal_residual = 0.0;
  double max_complementarity = 0.0;
  std::string first_failure;  ///< empty when every compared problem passed

  bool passed() const { return first_failure.empty() && solved == reference_solved; }
  void print(const char* name) const {
    std::printf("\n  %s: %d problems, %d solved by the reference, %d by the generated solver; "
                "max objective rel. error %.2e, max violation %.2e; largest reported residuals: "
                "stationarity %.2e, primal %.2e, complementarity %.2e\n",
                name, problems, reference_solved, solved, max_relative_objective_error,
                max_violation, max_stationarity, max_primal_residual, max_complementarity);
  }
};

/// Solves `count` problems from `make(i)` with the generated solver (cold start) and with
/// the reference, and compares objective, feasibility and the reported KKT residuals.
template <class Problem, class Workspace, class Make, class Convert>
ReferenceComparison compare_with_reference(int count, Make make, Convert convert) {
  ReferenceComparison c;
  auto problem = std::make_unique<Problem>();
  auto ws = std::make_unique<Workspace>();
  char buf[256];
  for (int i = 0; i < count; ++i) {
    const OcpProblem o = make(i);
    ++c.problems;
    if (!convert(o, *problem)) {
      if (c.first_failure.empty()) c.first_failure = "problem " + std::to_string(i) + " does not convert";
      continue;
    }
    const ReferenceResult ref = solve_reference(o);
    // The dense reference may underflow to subnormals on its way (harmless there); the
    // test's floating-point plugin fails on FE_UNDERFLOW, and it is meant for the solver
    // under test, which runs after this line.
    std::feclearexcept(FE_UNDERFLOW);
    if (ref.status != RefStatus::Solved) continue;
    ++c.reference_solved;
    const mpc::QpResult r = ws->solve(*problem, mpc::QpOptions{});
    if (r.status != mpc::QpStatus::Solved) {
      std::snprintf(buf, sizeof buf, "problem %d: status %s after %d iterations", i,
                    mpc::to_string(r.status), r.iterations);
      if (c.first_failure.empty()) c.first_failure = buf;
      continue;
    }
    ++c.solved;
    const OcpSolution s = solution_of(*ws);
    const double obj = ocp_objective(o, s);
    const double rel = std::fabs(obj - ref.objective) / std::max(1.0, std::fabs(ref.objective));
    const double viol = ocp_max_violation(o, s);
    c.max_relative_objective_error = std::max(c.max_relative_objective_error, rel);
    c.max_violation = std::max(c.max_violation, viol);
    c.max_stationarity = std::max(c.max_stationarity, r.residuals.stationarity);
    c.max_primal_residual = std::max(c.max_primal_residual, r.residuals.primal);
    c.max_complementarity = std::max(c.max_complementarity, r.residuals.complementarity);
    // Solved means every reported residual is within the tolerance the solve reports, and
    // those tolerances are tight enough for the accuracy asked of the objective.
    const bool residuals_ok = r.residuals.stationarity <= r.tolerances.stationarity &&
                              r.residuals.primal <= r.tolerances.primal &&
                              r.residuals.primal <= kViolationTolerance &&
                              r.residuals.complementarity <= r.tolerances.complementarity;
    // The reported objective is the cost of the returned iterate.
    const bool objective_consistent = std::fabs(obj - r.objective) <= 1e-9 * (1.0 + std::fabs(obj));
    if ((rel > kObjectiveTolerance || viol > kViolationTolerance || !objective_consistent ||
         !residuals_ok) &&
        c.first_failure.empty()) {
      std::snprintf(buf, sizeof buf,
                    "problem %d: objective %.12g vs reference %.12g, violation %.3g, residuals "
                    "%.3g %.3g %.3g",
                    i, obj, ref.objective, viol, r.residuals.stationarity, r.residuals.primal,
                    r.residuals.complementarity);
      c.first_failure = buf;
    }
  }
  return c;
}

#ifdef LOCOPUSH_QP_DATA_DIR
/// A recorded problem of test/mpc/data (the `--dump` text format); the test fails when it
/// cannot be read.
inline OcpProblem read_instance(const char* name) {
  std::ifstream in(std::string(LOCOPUSH_QP_DATA_DIR) + "/" + name);
  OcpProblem o;
  std::string error;
  if (!read_ocp_text(in, o, nullptr, nullptr, &error)) FAIL(("cannot read " + std::string(name) + ": " + error).c_str());
  return o;
}
#endif

/// Relative objective error of two solves of the same problem.
inline double relative_difference(double a, double b) {
  return std::fabs(a - b) / std::max(1.0, std::fabs(b));
}

}  // namespace locopush::test
