// The generated stage-2 (robot SRBD) solver against the reference solver and the rules of
// docs/solver.md: friction pyramids, swing feet fixed to zero, contacts changing along the
// horizon and between solves.
#include "test/mpc/qp_test_support.hpp"

#include "alloc_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

using locopush::mpc::NewContacts;
using locopush::mpc::QpOptions;
using locopush::mpc::QpResult;
using locopush::mpc::QpStatus;
using locopush::mpc::WarmStart;
namespace s2 = locopush::mpc::stage2;
namespace t = locopush::test;

namespace {

t::OcpProblem stage2_problem(int i) {
  return t::random_stage2(20000 + static_cast<std::uint64_t>(i), static_cast<t::Stage2Variant>(i % 4));
}

}  // namespace

TEST_GROUP(Stage2Qp) {
  std::unique_ptr<s2::Problem> problem = std::make_unique<s2::Problem>();
  std::unique_ptr<s2::Workspace> ws = std::make_unique<s2::Workspace>();

  void load(const t::OcpProblem& o) { CHECK_TRUE(t::to_stage2(o, *problem)); }
  QpResult solve(const QpOptions& options = QpOptions{}) { return ws->solve(*problem, options); }
};

TEST(Stage2Qp, MatchesTheReferenceOnAThousandRandomProblemsOfEveryVariant) {
  const t::ReferenceComparison c = t::compare_with_reference<s2::Problem, s2::Workspace>(
      t::kRandomProblemCount, stage2_problem,
      [](const t::OcpProblem& o, s2::Problem& p) { return t::to_stage2(o, p); });
  c.print("stage 2 (nominal, many active friction rows, changing contacts, four stance)");
  STRCMP_EQUAL("", c.first_failure.c_str());
  CHECK_TRUE(c.passed());
  CHECK_TRUE(c.reference_solved >= c.problems * 99 / 100);
  CHECK_TRUE(c.max_relative_objective_error <= t::kObjectiveTolerance);
  CHECK_TRUE(c.max_violation <= t::kViolationTolerance);
}

TEST(Stage2Qp, EliminatesSwingFeetFromTheNewtonStep) {
  const t::OcpProblem o = t::random_stage2(7, t::Stage2Variant::ChangingContacts);
  load(o);
  CHECK_TRUE(solve().status == QpStatus::Solved);
  const std::vector<std::array<bool, 4>> stance = t::stage2_stance(o);
  for (int k = 0; k < s2::N; ++k) {
    int feet = 0;
    for (bool st : stance[static_cast<std::size_t>(k)]) feet += st ? 1 : 0;
    LONGS_EQUAL(3 * feet, ws->free_inputs(k));
    for (int i = 0; i < 4; ++i) {
      if (stance[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)]) continue;
      for (int j = 0; j < 3; ++j) DOUBLES_EQUAL(0.0, ws->input(k)(3 * i + j), 0.0);
    }
  }
}

TEST(Stage2Qp, RejectsFixingPartOfAFootsForces) {
  // The spec groups each foot's three forces: a foot is in swing (all three fixed) or in
  // stance (all three free). One fixed component of a stance foot is outside that contract.
  load(t::random_stage2(5, t::Stage2Variant::FourStance));
  CHECK_TRUE(solve().status == QpStatus::Solved);
  problem->lbu[3][4] = problem->ubu[3][4] = 0.0;  // FL's f_y fixed, its f_x and f_z free
  CHECK_TRUE(solve().status == QpStatus::BadInput);
  // The whole foot fixed is a swing foot again, and solves.
  for (int j = 3; j < 6; ++j) problem->lbu[3][j] = problem->ubu[3][j] = 0.0;
  CHECK_TRUE(solve().status == QpStatus::Solved);
  LONGS_EQUAL(9, ws->free_inputs(3));
}

TEST(Stage2Qp, ReportsContradictoryForceBoundsAsPrimalInfeasible) {
  for (int seed = 0; seed < 20; ++seed) {
    load(t::make_infeasible(stage2_problem(seed), t::InfeasibleKind::ContradictoryInputBounds, seed));
    CHECK_TRUE(solve().status == QpStatus::PrimalInfeasible);
  }
  // f_min > f_max on one stance foot, written out.
  load(t::random_stage2(3, t::Stage2Variant::FourStance));
  problem->lbu[4][2] = 90.0;
  problem->ubu[4][2] = 80.0;
  CHECK_TRUE(solve().status == QpStatus::PrimalInfeasible);
}

TEST(Stage2Qp, ReportsContradictoryFrictionRowBoundsAsPrimalInfeasible) {
  for (int seed = 0; seed < 20; ++seed) {
    load(t::make_infeasible(stage2_problem(seed), t::InfeasibleKind::ContradictoryRowBounds, seed));
    CHECK_TRUE(solve().status == QpStatus::PrimalInfeasible);
  }
}

TEST(Stage2Qp, RejectsABoundOnAFrictionRowSideTheSpecDoesNotDeclare) {
  load(t::random_stage2(5, t::Stage2Variant::FourStance));
  problem->lb[0][0] = -50.0;  // row 0 is "fx - mu fz <= 0": upper side only
  CHECK_TRUE(solve().status == QpStatus::BadInput);
}

TEST(Stage2Qp, RejectsDynamicsWithANonzeroWhereTheSpecDeclaresAZero) {
  // The products use only the nonzeros codegen/stage2.json declares for A_k and B_k: a
  // coupling the SRBD model cannot have must be refused, not silently dropped.
  load(t::random_stage2(5, t::Stage2Variant::FourStance));
  const s2::Problem good = *problem;
  CHECK_TRUE(solve().status == QpStatus::Solved);
  std::vector<std::function<double&(s2::Problem&)>> outside = {
      [](s2::Problem& p) -> double& { return p.A[2](5, 0); },   // height from roll
      [](s2::Problem& p) -> double& { return p.A[0](6, 9); },   // body rate from velocity
      [](s2::Problem& p) -> double& { return p.A[9](11, 5); },  // vertical speed from height
      [](s2::Problem& p) -> double& { return p.B[4](11, 0); },  // vertical speed from an x force
      [](s2::Problem& p) -> double& { return p.B[7](3, 1); },   // x position from a y force
  };
  for (const auto& entry : outside) {
    *problem = good;
    entry(*problem) = 1e-3;
    const QpResult r = solve();
    CHECK_TRUE(r.status == QpStatus::BadInput);
    LONGS_EQUAL(0, r.iterations);
  }
  // A negative zero is still a zero.
  *problem = good;
  problem->A[2](5, 0) = -0.0;
  problem->B[4](11, 0) = -0.0;
  CHECK_TRUE(solve().status == QpStatus::Solved);
}

TEST(Stage2Qp, NeverClaimsSolvedWhenTheIterationCapIsTooSmall) {
  for (int seed = 0; seed < 10; ++seed) {
    load(stage2_problem(seed));
    QpOptions options;
    options.max_iterations = 2;
    const QpResult r = solve(options);
    CHECK_TRUE(r.status == QpStatus::IterationCap);
    LONGS_EQUAL(2, r.iterations);
    options.max_iterations = 0;
    CHECK_TRUE(solve(options).status == QpStatus::IterationCap);
  }
  // The compile-time cap bounds any request.
  load(stage2_problem(1));
  QpOptions options;
  options.max_iterations = 1000000;
  CHECK_TRUE(solve(options).iterations <= s2::Structure::kMaxIterations);
}

TEST(Stage2Qp, RejectsNanOrInfInEveryDataFieldBeforeAnyArithmetic) {
  load(stage2_problem(2));
  const s2::Problem good = *problem;
  std::vector<std::function<double&(s2::Problem&)>> fields = {
      [](s2::Problem& p) -> double& { return p.x0(5); },
      [](s2::Problem& p) -> double& { return p.A[3](2, 7); },
      [](s2::Problem& p) -> double& { return p.B[9](11, 4); },
      [](s2::Problem& p) -> double& { return p.c[0](11); },
      [](s2::Problem& p) -> double& { return p.Q[s2::N](3); },
      [](s2::Problem& p) -> double& { return p.Q[1](0); },
      [](s2::Problem& p) -> double& { return p.R[6](8); },
      [](s2::Problem& p) -> double& { return p.q[4](9); },
      [](s2::Problem& p) -> double& { return p.r[2](1); },
      [](s2::Problem& p) -> double& { return p.D[5][s2::d_index(13, 11)]; },
      [](s2::Problem& p) -> double& { return p.lb[7][1]; },
      [](s2::Problem& p) -> double& { return p.ub[8][0]; },
      [](s2::Problem& p) -> double& { return p.lbu[1][2]; },
      [](s2::Problem& p) -> double& { return p.ubu[9][11]; },
  };
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (const auto& field : fields) {
    for (double value : bad) {
      *problem = good;
      field(*problem) = value;
      const QpResult r = solve();
      CHECK_TRUE(r.status == QpStatus::BadInput);
      LONGS_EQUAL(0, r.iterations);
    }
  }
  // And a good problem still solves in the same workspace afterwards.
  *problem = good;
  CHECK_TRUE(solve().status == QpStatus::Solved);
}

TEST(Stage2Qp, RejectsANanInAnyStepOfEveryPerStepField) {
  // The check passes over each field's steps as one array: a NaN in any step's first or last
  // entry, the terminal step's included, is found.
  load(stage2_problem(4));
  const s2::Problem good = *problem;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  using Entry = std::function<double&(s2::Problem&, int k, bool last)>;
  const std::vector<std::pair<Entry, int>> fields = {
      {[](s2::Problem& p, int k, bool last) -> double& { return last ? p.A[k](11, 11) : p.A[k](0, 0); }, s2::N},
      {[](s2::Problem& p, int k, bool last) -> double& { return last ? p.B[k](11, 11) : p.B[k](0, 0); }, s2::N},
      {[](s2::Problem& p, int k, bool last) -> double& { return p.c[k](last ? 11 : 0); }, s2::N},
      {[](s2::Problem& p, int k, bool last) -> double& { return p.Q[k](last ? 11 : 0); }, s2::N + 1},
      {[](s2::Problem& p, int k, bool last) -> double& { return p.R[k](last ? 11 : 0); }, s2::N},
      {[](s2::Problem& p, int k, bool last) -> double& { return p.q[k](last ? 11 : 0); }, s2::N + 1},
      {[](s2::Problem& p, int k, bool last) -> double& { return p.r[k](last ? 11 : 0); }, s2::N},
  };
  for (const auto& [field, steps] : fields) {
    for (int k = 0; k < steps; ++k) {
      for (bool last : {false, true}) {
        *problem = good;
        field(*problem, k, last) = nan;
        const QpResult r = solve();
        CHECK_TRUE(r.status == QpStatus::BadInput);
        LONGS_EQUAL(0, r.iterations);
      }
    }
  }
  // A nonzero outside the declared pattern, at every step: A's height from roll, B's
  // vertical speed from an x force.
  for (int k = 0; k < s2::N; ++k) {
    *problem = good;
    problem->A[k](5, 0) = 1e-3;
    CHECK_TRUE(solve().status == QpStatus::BadInput);
    *problem = good;
    problem->B[k](11, 0) = -1e-3;
    CHECK_TRUE(solve().status == QpStatus::BadInput);
  }
  *problem = good;
  CHECK_TRUE(solve().status == QpStatus::Solved);
}

TEST(Stage2Qp, WarmStartNeedsFewerIterationsThanColdStartOnAClosedLoopSequence) {
  const std::vector<t::OcpProblem> sequence = t::stage2_sequence(11, t::kSequenceLength);
  long cold = 0;
  long warm = 0;
  QpOptions warm_options;
  warm_options.warm_start = WarmStart::Warm;
  warm_options.shift_steps = t::kSolvePeriod / t::kStageDt;
  auto cold_ws = std::make_unique<s2::Workspace>();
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
  std::printf("\n  stage 2 closed-loop sequence: %.2f iterations cold, %.2f warm (average)\n",
              static_cast<double>(cold) / n, static_cast<double>(warm) / n);
  CHECK_TRUE(warm < cold);
}

TEST(Stage2Qp, CarryingTheSolutionAcrossAContactChangeSavesIterationsOverAColdStart) {
  // Where the sampled contact pattern moves on by a step, the warm start keeps the previous
  // solution (newly free feet take their values from the next step) instead of starting
  // cold. Both must reach the same optimum; carrying must take fewer Newton steps in total
  // over the solves that met a new pattern.
  const std::vector<t::OcpProblem> sequence = t::stage2_sequence(12, 400);
  QpOptions carry;
  carry.warm_start = WarmStart::Warm;
  carry.shift_steps = t::kSolvePeriod / t::kStageDt;
  carry.on_new_contacts = NewContacts::Carry;
  QpOptions cold = carry;
  cold.on_new_contacts = NewContacts::Cold;
  auto cold_ws = std::make_unique<s2::Workspace>();
  long carry_steps = 0;
  long cold_steps = 0;
  int changes = 0;
  for (std::size_t n = 0; n < sequence.size(); ++n) {
    load(sequence[n]);
    const QpResult rc = cold_ws->solve(*problem, cold);
    const QpResult rw = solve(carry);
    CHECK_TRUE(rc.status == QpStatus::Solved);
    CHECK_TRUE(rw.status == QpStatus::Solved);
    CHECK_TRUE(t::relative_difference(rw.objective, rc.objective) < 1e-7);
    bool changed = false;
    for (int k = 0; n > 0 && k < s2::N; ++k) {
      for (int i = 0; i < s2::nu; ++i) {
        const bool fixed_now = sequence[n].lbu[k](i) == sequence[n].ubu[k](i);
        const bool fixed_before = sequence[n - 1].lbu[k](i) == sequence[n - 1].ubu[k](i);
        changed = changed || fixed_now != fixed_before;
      }
    }
    if (!changed) continue;
    ++changes;
    carry_steps += rw.iterations;
    cold_steps += rc.iterations;
  }
  std::printf("\n  stage 2, %d solves after a contact change: %.2f iterations carried, %.2f cold\n",
              changes, static_cast<double>(carry_steps) / changes, static_cast<double>(cold_steps) / changes);
  CHECK_TRUE(changes >= 20);
  CHECK_TRUE(carry_steps < cold_steps);
}

TEST(Stage2Qp, SolvesWithoutTouchingTheHeap) {
  const std::vector<t::OcpProblem> sequence = t::stage2_sequence(5, 20);
  std::vector<std::unique_ptr<s2::Problem>> problems;
  for (const t::OcpProblem& o : sequence) {
    problems.push_back(std::make_unique<s2::Problem>());
    CHECK_TRUE(t::to_stage2(o, *problems.back()));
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
  UNSIGNED_LONGS_EQUAL(0, counts.frees);
}

TEST(Stage2Qp, ASolveInSlicesTakesTheSameStepsAsOneSolve) {
  // The executive runs a solve a few iterations per frame: begin(), then iterate() in slices.
  // Slicing must not change the iterates: same iterations, same solution to the last bit.
  const std::vector<t::OcpProblem> sequence = t::stage2_sequence(21, 30);
  auto sliced = std::make_unique<s2::Workspace>();
  QpOptions options;
  options.warm_start = WarmStart::Warm;
  options.shift_steps = t::kSolvePeriod / t::kStageDt;
  for (std::size_t n = 0; n < sequence.size(); ++n) {
    load(sequence[n]);
    const QpResult whole = solve(options);
    const int slice = 1 + static_cast<int>(n % 3);  // slices of 1, 2 and 3 iterations
    int calls = 0;
    if (sliced->begin(*problem, options)) {
      while (!sliced->iterate(*problem, slice)) {
        CHECK_TRUE(sliced->in_progress());
        ++calls;
        CHECK_TRUE(calls <= s2::Structure::kMaxIterations);
      }
    }
    CHECK_FALSE(sliced->in_progress());
    const QpResult& r = sliced->result();
    CHECK_TRUE(r.status == whole.status);
    LONGS_EQUAL(whole.iterations, r.iterations);
    CHECK_TRUE(calls >= (whole.iterations - 1) / slice);
    for (int k = 0; k < s2::N; ++k) {
      CHECK_TRUE(sliced->input(k) == ws->input(k));
      CHECK_TRUE(sliced->state(k + 1) == ws->state(k + 1));
    }
  }
}

TEST(Stage2Qp, TheCapPathRunsEveryCappedIterationWithoutBreakingDown) {
  // WCET measurement: with the cap path on, no solve may end before its cap (a pivot failure
  // or an infeasibility certificate would make the measured worst case shorter than the one
  // the bound assumes), and the iterate must stay finite.
  const std::vector<t::OcpProblem> sequence = t::stage2_sequence(31, 40);
  ws->set_cap_path(true);
  QpOptions options;
  options.warm_start = WarmStart::Warm;
  options.shift_steps = t::kSolvePeriod / t::kStageDt;
  for (const t::OcpProblem& o : sequence) {
    load(o);
    const QpResult r = solve(options);
    CHECK_TRUE(r.status == QpStatus::IterationCap);
    LONGS_EQUAL(s2::Structure::kMaxIterations, r.iterations);
    CHECK_TRUE(std::isfinite(r.objective));
    for (int k = 0; k < s2::N; ++k) CHECK_TRUE(ws->input(k).allFinite());
  }
  // Off again, the same workspace converges as before.
  ws->set_cap_path(false);
  load(sequence.front());
  CHECK_TRUE(solve().status == QpStatus::Solved);
}

// Two successive problems of a closed-loop push (SRBD plant, a 7.9 kg box at mu 0.6 told 5 kg
// and 0.5, 24 December): warm-started from the first one's solution, the second meets its
// stationarity and primal tolerances within a few iterations while its mean complementarity
// stays above its tolerance, and without the restart it ends at the cap (30 iterations on
// x86-64). With the restart it is solved, at the reference's optimum.
TEST(Stage2Qp, AWarmStartThatStallsRestartsColdAndReachesTheOptimum) {
  const t::OcpProblem first = t::read_instance("stage2_stalling_warm_start_prev.txt");
  const t::OcpProblem second = t::read_instance("stage2_stalling_warm_start_next.txt");
  load(first);
  QpOptions cold;
  cold.warm_start = WarmStart::Cold;
  CHECK_EQUAL(int(QpStatus::Solved), int(solve(cold).status));
  load(second);
  QpOptions warm;
  warm.warm_start = WarmStart::Warm;
  warm.shift_steps = 0.003 / 0.03;  // the firmware's solve period over the prediction step
  const QpResult r = solve(warm);
  CHECK_EQUAL(int(QpStatus::Solved), int(r.status));
  const t::ReferenceResult ref = t::solve_reference(second);
  CHECK_TRUE(ref.status == t::RefStatus::Solved);
  const double scale = std::max(1.0, std::fabs(ref.objective));
  CHECK_TRUE(std::fabs(r.objective - ref.objective) <= t::kObjectiveTolerance * scale);
}
