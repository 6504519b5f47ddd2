// The generator on a structure with everything dense (Q, R, S, C, D, terminal rows): the
// general code paths, and infeasibility that only the state constraints reveal.
#include "test/mpc/qp_test_support.hpp"

#include "mpc/generated/general_qp.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

using locopush::mpc::QpOptions;
using locopush::mpc::QpResult;
using locopush::mpc::QpStatus;
namespace g = locopush::mpc::general;
namespace t = locopush::test;

TEST_GROUP(GeneralQp) {
  std::unique_ptr<g::Problem> problem = std::make_unique<g::Problem>();
  std::unique_ptr<g::Workspace> ws = std::make_unique<g::Workspace>();

  void load(const t::OcpProblem& o) { CHECK_TRUE(t::to_general(o, *problem)); }
  QpResult solve(const QpOptions& options = QpOptions{}) { return ws->solve(*problem, options); }
};

TEST(GeneralQp, MatchesTheReferenceOnAThousandRandomDenseProblems) {
  const t::ReferenceComparison c = t::compare_with_reference<g::Problem, g::Workspace>(
      t::kRandomProblemCount,
      [](int i) { return t::random_general(30000 + static_cast<std::uint64_t>(i)); },
      [](const t::OcpProblem& o, g::Problem& p) { return t::to_general(o, p); });
  c.print("general dense structure");
  STRCMP_EQUAL("", c.first_failure.c_str());
  CHECK_TRUE(c.passed());
  CHECK_TRUE(c.reference_solved >= c.problems * 99 / 100);
}

TEST(GeneralQp, ResidualsCarriedThroughAStepAgreeWithTheEvaluatedOnes) {
  // After a step the driver scales the last residuals by (1 - alpha) instead of evaluating
  // them (docs/solver.md, "Residuals after a step"). On this structure every kind of linear
  // residual is there (dense cross weights, state rows, terminal rows); a carried measure
  // must agree with an evaluation of the same iterate.
  int carried = 0;
  double worst = 0.0;
  for (int seed = 0; seed < 200; ++seed) {
    load(t::random_general(40000 + static_cast<std::uint64_t>(seed)));
    if (!ws->begin(*problem, QpOptions{})) continue;
    double previous = 0.0;  // the largest residual before the step
    for (int slice = 0; slice < g::Structure::kMaxIterations && !ws->iterate(*problem, 1); ++slice) {
      const g::Workspace::HeldResiduals held = ws->held_residuals();
      if (held.carried) {
        ++carried;
        auto copy = std::make_unique<g::Workspace>(*ws);
        const locopush::mpc::QpResiduals ev = copy->evaluate_residuals(*problem);
        const double scale = 1.0 + previous;
        worst = std::max({worst, std::fabs(ev.stationarity - held.residuals.stationarity) / scale,
                          std::fabs(ev.primal - held.residuals.primal) / scale});
        DOUBLES_EQUAL(ev.stationarity, held.residuals.stationarity, 1e-9 * scale);
        DOUBLES_EQUAL(ev.primal, held.residuals.primal, 1e-9 * scale);
        DOUBLES_EQUAL(ev.complementarity, held.residuals.complementarity, 1e-12 * (1.0 + ev.complementarity));
      }
      previous = std::max(held.residuals.stationarity, held.residuals.primal);
    }
  }
  std::printf("\n  %d carried measures, largest difference %.2e of the residual before the step\n", carried, worst);
  CHECK_TRUE(carried >= 200);
}

TEST(GeneralQp, ReportsAnUnreachableTerminalStateAsPrimalInfeasible) {
  for (int seed = 0; seed < 50; ++seed) {
    load(t::random_general_infeasible(static_cast<std::uint64_t>(seed), t::InfeasibleKind::UnreachableTerminalState));
    const QpResult r = solve();
    if (r.status != QpStatus::PrimalInfeasible) std::printf("\n  seed %d: %s\n", seed, locopush::mpc::to_string(r.status));
    CHECK_TRUE(r.status == QpStatus::PrimalInfeasible);
  }
}

TEST(GeneralQp, ReportsContradictoryRowAndInputBoundsAsPrimalInfeasible) {
  for (int seed = 0; seed < 20; ++seed) {
    load(t::random_general_infeasible(static_cast<std::uint64_t>(seed), t::InfeasibleKind::ContradictoryRowBounds));
    CHECK_TRUE(solve().status == QpStatus::PrimalInfeasible);
    load(t::random_general_infeasible(static_cast<std::uint64_t>(seed), t::InfeasibleKind::ContradictoryInputBounds));
    CHECK_TRUE(solve().status == QpStatus::PrimalInfeasible);
  }
}

TEST(GeneralQp, ReportsANonConvexInputWeightAsNumericalFailure) {
  load(t::random_general(4));
  for (int k = 0; k < g::N; ++k) {
    problem->R[k] = -problem->R[k];
    for (int i = 0; i < g::nu; ++i) {
      problem->lbu[k][i] = -locopush::mpc::kNoBound;
      problem->ubu[k][i] = locopush::mpc::kNoBound;
    }
  }
  const QpResult r = solve();
  CHECK_TRUE(r.status == QpStatus::NumericalFailure);
}
