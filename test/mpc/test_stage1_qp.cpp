// The generated stage-1 (box contact optimizer) solver against the reference solver: push
// force and contact offset with box bounds, time-varying linearisation.
#include "test/mpc/qp_test_support.hpp"

#include "alloc_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

using locopush::mpc::QpOptions;
using locopush::mpc::QpResult;
using locopush::mpc::QpStatus;
using locopush::mpc::WarmStart;
namespace s1 = locopush::mpc::stage1;
namespace t = locopush::test;

namespace {

t::OcpProblem stage1_problem(int i) {
  return t::random_stage1(10000 + static_cast<std::uint64_t>(i), static_cast<t::Stage1Variant>(i % 3));
}

}  // namespace

TEST_GROUP(Stage1Qp) {
  std::unique_ptr<s1::Problem> problem = std::make_unique<s1::Problem>();
  std::unique_ptr<s1::Workspace> ws = std::make_unique<s1::Workspace>();

  void load(const t::OcpProblem& o) { CHECK_TRUE(t::to_stage1(o, *problem)); }
  QpResult solve(const QpOptions& options = QpOptions{}) { return ws->solve(*problem, options); }
};

TEST(Stage1Qp, MatchesTheReferenceOnAThousandRandomProblemsOfEveryVariant) {
  const t::ReferenceComparison c = t::compare_with_reference<s1::Problem, s1::Workspace>(
      t::kRandomProblemCount, stage1_problem,
      [](const t::OcpProblem& o, s1::Problem& p) { return t::to_stage1(o, p); });
  c.print("stage 1 (nominal, active bounds, affine term)");
  STRCMP_EQUAL("", c.first_failure.c_str());
  CHECK_TRUE(c.passed());
  CHECK_TRUE(c.reference_solved >= c.problems * 99 / 100);
  CHECK_TRUE(c.max_relative_objective_error <= t::kObjectiveTolerance);
  CHECK_TRUE(c.max_violation <= t::kViolationTolerance);
}

TEST(Stage1Qp, KeepsThePushForceAndOffsetInsideTheirBounds) {
  for (int seed = 0; seed < 50; ++seed) {
    load(t::random_stage1(static_cast<std::uint64_t>(seed), t::Stage1Variant::ActiveBounds));
    CHECK_TRUE(solve().status == QpStatus::Solved);
    for (int k = 0; k < s1::N; ++k) {
      for (int i = 0; i < s1::nu; ++i) {
        CHECK_TRUE(ws->input(k)(i) >= problem->lbu[k][i] - 1e-9);
        CHECK_TRUE(ws->input(k)(i) <= problem->ubu[k][i] + 1e-9);
      }
    }
  }
}

TEST(Stage1Qp, ReportsAMaximumForceBelowZeroAsPrimalInfeasible) {
  for (int seed = 0; seed < 20; ++seed) {
    load(t::make_infeasible(stage1_problem(seed), t::InfeasibleKind::ContradictoryInputBounds, seed));
    CHECK_TRUE(solve().status == QpStatus::PrimalInfeasible);
  }
  load(stage1_problem(3));
  problem->ubu[2][0] = -1.0;  // F_max < 0 <= f_c
  CHECK_TRUE(solve().status == QpStatus::PrimalInfeasible);
}

TEST(Stage1Qp, RejectsDynamicsWithANonzeroWhereTheSpecDeclaresAZero) {
  // The products use only the nonzeros codegen/stage1.json declares for A_k: a coupling the
  // box model cannot have must be refused, not silently dropped.
  load(stage1_problem(4));
  const s1::Problem good = *problem;
  CHECK_TRUE(solve().status == QpStatus::Solved);
  problem->A[2](3, 0) = 1e-3;  // yaw rate from yaw
  QpResult r = solve();
  CHECK_TRUE(r.status == QpStatus::BadInput);
  LONGS_EQUAL(0, r.iterations);
  *problem = good;
  problem->A[7](6, 4) = -2.0;  // gravity state from a velocity
  CHECK_TRUE(solve().status == QpStatus::BadInput);
  *problem = good;
  problem->A[7](6, 4) = -0.0;  // a negative zero is still a zero
  CHECK_TRUE(solve().status == QpStatus::Solved);
}

// The condensed solver keeps a fixed input (lbu == ubu) at its value: its row and column of
// the Newton system are the identity's, and its cost enters the others' gradient. Fixing
// inputs at random steps (inside their bounds, some at a bound) must still give the
// reference's optimum, which treats them as equality constraints.
TEST(Stage1Qp, FixedInputsMatchTheReference) {
  int compared = 0;
  for (int seed = 0; seed < 60; ++seed) {
    t::OcpProblem o = stage1_problem(seed);
    std::uint64_t bits = 0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(seed + 1);
    int fixed = 0;
    for (int k = 0; k < s1::N; ++k) {
      for (int i = 0; i < s1::nu; ++i) {
        bits ^= bits << 13;
        bits ^= bits >> 7;
        bits ^= bits << 17;
        if (bits % 4 != 0) continue;  // about a quarter of the inputs
        const double lo = o.lbu[k](i);
        const double hi = o.ubu[k](i);
        const double where = static_cast<double>((bits >> 8) % 5) / 4.0;  // 0, 1/4, ..., 1
        const double v = lo + where * (hi - lo);
        o.lbu[k](i) = v;
        o.ubu[k](i) = v;
        ++fixed;
      }
    }
    if (fixed == 0) continue;
    load(o);
    const QpResult r = solve();
    const t::ReferenceResult ref = t::solve_reference(o);
    std::feclearexcept(FE_UNDERFLOW);  // the dense reference's, as in compare_with_reference
    CHECK_TRUE(ref.status == t::RefStatus::Solved);
    CHECK_EQUAL(int(QpStatus::Solved), int(r.status));
    const double scale = std::max(1.0, std::fabs(ref.objective));
    CHECK_TRUE(std::fabs(r.objective - ref.objective) <= t::kObjectiveTolerance * scale);
    for (int k = 0; k < s1::N; ++k) {
      for (int i = 0; i < s1::nu; ++i) {
        if (o.lbu[k](i) == o.ubu[k](i)) {
          DOUBLES_EQUAL(o.lbu[k](i), ws->input(k)(i), 0.0);
        }
      }
      LONGS_EQUAL(s1::nu - ((o.lbu[k](0) == o.ubu[k](0)) + (o.lbu[k](1) == o.ubu[k](1))), ws->free_inputs(k));
    }
    ++compared;
  }
  CHECK_TRUE(compared >= 50);
}

// A negative input weight with the inputs unbounded makes the condensed Hessian indefinite:
// a pivot fails, and the solve says so instead of stepping on.
TEST(Stage1Qp, ReportsANonConvexInputWeightAsNumericalFailure) {
  load(stage1_problem(5));
  for (int k = 0; k < s1::N; ++k) {
    problem->R[k] = -1e3 * problem->R[k].cwiseAbs() - s1::VecU::Constant(1e3);
    problem->lbu[k][0] = -locopush::mpc::kNoBound;
    problem->ubu[k][0] = locopush::mpc::kNoBound;
  }
  const QpResult r = solve();
  CHECK_EQUAL(int(QpStatus::NumericalFailure), int(r.status));
  for (int k = 0; k < s1::N; ++k) CHECK_TRUE(ws->input(k).allFinite());
}

TEST(Stage1Qp, NeverClaimsSolvedWhenTheIterationCapIsTooSmall) {
  for (int seed = 0; seed < 10; ++seed) {
    load(stage1_problem(seed));
    QpOptions options;
    options.max_iterations = 1;
    const QpResult r = solve(options);
    CHECK_TRUE(r.status == QpStatus::IterationCap);
    LONGS_EQUAL(1, r.iterations);
  }
}

TEST(Stage1Qp, RejectsNanOrInfInEveryDataFieldBeforeAnyArithmetic) {
  load(stage1_problem(2));
  const s1::Problem good = *problem;
  std::vector<std::function<double&(s1::Problem&)>> fields = {
      [](s1::Problem& p) -> double& { return p.x0(0); },
      [](s1::Problem& p) -> double& { return p.A[3](2, 6); },
      [](s1::Problem& p) -> double& { return p.B[9](4, 1); },
      [](s1::Problem& p) -> double& { return p.c[0](6); },
      [](s1::Problem& p) -> double& { return p.Q[s1::N](3); },
      [](s1::Problem& p) -> double& { return p.R[6](1); },
      [](s1::Problem& p) -> double& { return p.q[4](5); },
      [](s1::Problem& p) -> double& { return p.r[2](0); },
      [](s1::Problem& p) -> double& { return p.lbu[1][1]; },
      [](s1::Problem& p) -> double& { return p.ubu[9][0]; },
  };
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (const auto& field : fields) {
    for (double value : bad) {
      *problem = good;
      field(*problem) = value;
      CHECK_TRUE(solve().status == QpStatus::BadInput);
    }
  }
  *problem = good;
  CHECK_TRUE(solve().status == QpStatus::Solved);
}

TEST(Stage1Qp, WarmStartNeedsFewerIterationsThanColdStartOnAClosedLoopSequence) {
  const std::vector<t::OcpProblem> sequence = t::stage1_sequence(11, t::kSequenceLength);
  long cold = 0;
  long warm = 0;
  QpOptions warm_options;
  warm_options.warm_start = WarmStart::Warm;
  warm_options.shift_steps = t::kSolvePeriod / t::kStageDt;
  auto cold_ws = std::make_unique<s1::Workspace>();
  for (const t::OcpProblem& o : sequence) {
    load(o);
    const QpResult rc = cold_ws->solve(*problem, QpOptions{});
    const QpResult rw = solve(warm_options);
    CHECK_TRUE(rc.status == QpStatus::Solved);
    CHECK_TRUE(rw.status == QpStatus::Solved);
    CHECK_TRUE(t::relative_difference(rw.objective, rc.objective) < 1e-7);
    cold += rc.iterations;
    warm += rw.iterations;
  }
  const double n = static_cast<double>(sequence.size());
  std::printf("\n  stage 1 closed-loop sequence: %.2f iterations cold, %.2f warm (average)\n",
              static_cast<double>(cold) / n, static_cast<double>(warm) / n);
  CHECK_TRUE(warm < cold);
}

TEST(Stage1Qp, SolvesWithoutTouchingTheHeap) {
  const std::vector<t::OcpProblem> sequence = t::stage1_sequence(5, 20);
  std::vector<std::unique_ptr<s1::Problem>> problems;
  for (const t::OcpProblem& o : sequence) {
    problems.push_back(std::make_unique<s1::Problem>());
    CHECK_TRUE(t::to_stage1(o, *problems.back()));
  }
  QpOptions options;
  options.warm_start = WarmStart::Warm;
  locopush::testing::HeapCounts counts;
  int solved = 0;
  {
    locopush::testing::HeapWindow window;
    for (const auto& p : problems) solved += ws->solve(*p, options).status == QpStatus::Solved ? 1 : 0;
    counts = window.counts();
  }
  CHECK_TRUE(locopush::testing::heap_counter_is_live());
  LONGS_EQUAL(20, solved);
  UNSIGNED_LONGS_EQUAL(0, counts.allocations());
}

TEST(Stage1Qp, TheCapPathRunsEveryCappedIterationWithoutBreakingDown) {
  const std::vector<t::OcpProblem> sequence = t::stage1_sequence(31, 40);
  ws->set_cap_path(true);
  QpOptions options;
  options.warm_start = WarmStart::Warm;
  options.shift_steps = t::kSolvePeriod / t::kStageDt;
  for (const t::OcpProblem& o : sequence) {
    load(o);
    const QpResult r = solve(options);
    CHECK_TRUE(r.status == QpStatus::IterationCap);
    LONGS_EQUAL(s1::Structure::kMaxIterations, r.iterations);
    for (int k = 0; k < s1::N; ++k) CHECK_TRUE(ws->input(k).allFinite());
  }
}

TEST(Stage1Qp, ASolveInSlicesTakesTheSameStepsAsOneSolve) {
  const std::vector<t::OcpProblem> sequence = t::stage1_sequence(21, 30);
  auto sliced = std::make_unique<s1::Workspace>();
  QpOptions options;
  options.warm_start = WarmStart::Warm;
  options.shift_steps = t::kSolvePeriod / t::kStageDt;
  for (const t::OcpProblem& o : sequence) {
    load(o);
    const QpResult whole = solve(options);
    if (sliced->begin(*problem, options)) {
      for (int calls = 0; !sliced->iterate(*problem, 1); ++calls) CHECK_TRUE(calls <= s1::Structure::kMaxIterations);
    }
    CHECK_TRUE(sliced->result().status == whole.status);
    LONGS_EQUAL(whole.iterations, sliced->result().iterations);
    for (int k = 0; k < s1::N; ++k) CHECK_TRUE(sliced->input(k) == ws->input(k));
  }
}

// Two successive closed-loop problems (docs/solver.md, "Warm restart"): a 5.5 kg box at mu 0.69
// on a random path, told 5 kg and 0.5. Warm-started from the first one's solution with the
// firmware's shift, the second stalls: the last step's contact offset jumps between its bounds
// on every iteration and the mean complementarity stays near 1e-2, so the solve used to end at
// the iteration cap (x86-64; on another target the same data may well not stall at all). The
// restart turns it into a cold solve, which reaches the reference's optimum.
TEST(Stage1Qp, AWarmStartThatStallsRestartsColdAndReachesTheOptimum) {
  const t::OcpProblem first = t::read_instance("stage1_stalling_warm_start_prev.txt");
  const t::OcpProblem second = t::read_instance("stage1_stalling_warm_start_next.txt");
  CHECK_TRUE(t::to_stage1(first, *problem));
  QpOptions cold;
  cold.warm_start = WarmStart::Cold;
  CHECK_EQUAL(int(QpStatus::Solved), int(s1::solve(*problem, *ws, cold).status));
  CHECK_TRUE(t::to_stage1(second, *problem));
  QpOptions warm;
  warm.warm_start = WarmStart::Warm;
  warm.shift_steps = 0.003 / 0.03;  // the firmware's solve period over the prediction step
  const QpResult r = s1::solve(*problem, *ws, warm);
  CHECK_EQUAL(int(QpStatus::Solved), int(r.status));
  const t::ReferenceResult ref = t::solve_reference(second);
  CHECK_TRUE(ref.status == t::RefStatus::Solved);
  const double scale = std::max(1.0, std::fabs(ref.objective));
  CHECK_TRUE(std::fabs(r.objective - ref.objective) <= t::kObjectiveTolerance * scale);
}
