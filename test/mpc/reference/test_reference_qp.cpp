// Tests of the reference QP solver, the random OCP generators and the OCP text dump format.
// The solver is the oracle for the generated solvers, so it is checked here against things
// that do not share its code: hand-computed answers, an independent dense KKT solve, the KKT
// conditions evaluated directly on the OCP data, and feasible-direction perturbations.
#include "test/mpc/reference/ocp_problem.hpp"
#include "test/mpc/reference/ocp_text.hpp"
#include "test/mpc/reference/random_ocp.hpp"
#include "test/mpc/reference/reference_qp.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace locopush::test;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

bool finite_bound(double b) { return std::abs(b) < kNoBound; }

/// Removes every inequality (all bounds to "no bound").
void drop_all_bounds(OcpProblem& p) {
  for (int k = 0; k <= p.N; ++k) {
    p.lb[k].setConstant(-kNoBound);
    p.ub[k].setConstant(kNoBound);
  }
  for (int k = 0; k < p.N; ++k) {
    p.lbu[k].setConstant(-kNoBound);
    p.ubu[k].setConstant(kNoBound);
  }
}

void check_kkt(const OcpProblem& p, const ReferenceResult& r, const std::string& what) {
  CHECK_TEXT(r.status == RefStatus::Solved, (what + ": not solved").c_str());
  CHECK_TEXT(static_cast<int>(r.duals.pi.size()) == p.N + 1, (what + ": duals missing").c_str());
  const OcpKktErrors e = ocp_kkt_errors(p, r.sol, r.duals);
  CHECK_TEXT(e.stationarity <= 1e-10, (what + ": stationarity " + std::to_string(e.stationarity)).c_str());
  CHECK_TEXT(e.primal <= 1e-10, (what + ": primal violation " + std::to_string(e.primal)).c_str());
  CHECK_TEXT(e.dual_sign <= 1e-10, (what + ": multiplier sign " + std::to_string(e.dual_sign)).c_str());
  CHECK_TEXT(e.complementarity <= 1e-9, (what + ": complementarity " + std::to_string(e.complementarity)).c_str());
  DOUBLES_EQUAL(ocp_objective(p, r.sol), r.objective, 1e-12 * (1.0 + std::abs(r.objective)));
}

bool same_matrices(const std::vector<MatrixXd>& a, const std::vector<MatrixXd>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].rows() != b[i].rows() || a[i].cols() != b[i].cols() || !(a[i].array() == b[i].array()).all()) return false;
  }
  return true;
}
bool same_vectors(const std::vector<VectorXd>& a, const std::vector<VectorXd>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].size() != b[i].size() || !(a[i].array() == b[i].array()).all()) return false;
  }
  return true;
}
bool identical(const OcpProblem& a, const OcpProblem& b) {
  return a.N == b.N && a.nx == b.nx && a.nu == b.nu && a.nc == b.nc && a.nc_N == b.nc_N &&
         (a.x0.array() == b.x0.array()).all() && same_matrices(a.A, b.A) && same_matrices(a.B, b.B) &&
         same_vectors(a.c, b.c) && same_matrices(a.Q, b.Q) && same_matrices(a.S, b.S) && same_matrices(a.R, b.R) &&
         same_vectors(a.q, b.q) && same_vectors(a.r, b.r) && same_matrices(a.C, b.C) && same_matrices(a.D, b.D) &&
         same_vectors(a.lb, b.lb) && same_vectors(a.ub, b.ub) && same_vectors(a.lbu, b.lbu) &&
         same_vectors(a.ubu, b.ubu);
}

/// Tiny problem: N = 1, nx = nu = 1, x1 = x0 + u, cost 1/2 u^2 + 1/2 x1^2.
OcpProblem scalar_problem(double x0) {
  OcpProblem p;
  p.resize(1, 1, 1, 0, 0);
  p.x0(0) = x0;
  p.A[0](0, 0) = 1.0;
  p.B[0](0, 0) = 1.0;
  p.R[0](0, 0) = 1.0;
  p.Q[1](0, 0) = 1.0;
  return p;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}
std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

}  // namespace

// =============================================================================================

TEST_GROUP(OcpProblemHelpers){};

TEST(OcpProblemHelpers, ResizeAllocatesEveryBlockWithZeroDataAndNoBounds) {
  OcpProblem p;
  p.resize(3, 4, 2, 5, 1);
  LONGS_EQUAL(3, static_cast<long>(p.A.size()));
  LONGS_EQUAL(4, static_cast<long>(p.Q.size()));
  LONGS_EQUAL(4, static_cast<long>(p.C.size()));
  LONGS_EQUAL(5, p.C[0].rows());
  LONGS_EQUAL(1, p.C[3].rows());
  LONGS_EQUAL(1, p.lb[3].size());
  LONGS_EQUAL(2, p.D[2].cols());
  CHECK_TRUE(p.A[1].isZero(0.0) && p.B[2].isZero(0.0) && p.Q[3].isZero(0.0) && p.x0.isZero(0.0));
  DOUBLES_EQUAL(-kNoBound, p.lb[0].maxCoeff(), 0.0);
  DOUBLES_EQUAL(kNoBound, p.ub[3].minCoeff(), 0.0);
  DOUBLES_EQUAL(-kNoBound, p.lbu[2].maxCoeff(), 0.0);
  DOUBLES_EQUAL(kNoBound, p.ubu[0].minCoeff(), 0.0);
}

TEST(OcpProblemHelpers, ObjectiveMatchesAHandComputedValue) {
  OcpProblem p;
  p.resize(1, 1, 1, 0, 0);
  p.Q[0](0, 0) = 2.0;
  p.S[0](0, 0) = 0.5;
  p.R[0](0, 0) = 4.0;
  p.q[0](0) = 1.0;
  p.r[0](0) = -1.0;
  p.Q[1](0, 0) = 6.0;
  p.q[1](0) = 3.0;
  OcpSolution s;
  s.x = {VectorXd::Constant(1, 2.0), VectorXd::Constant(1, -1.0)};
  s.u = {VectorXd::Constant(1, 3.0)};
  // 1/2*2*4 + 2*0.5*3 + 1/2*4*9 + 1*2 - 1*3 + 1/2*6*1 + 3*(-1) = 4 + 3 + 18 + 2 - 3 + 3 - 3
  DOUBLES_EQUAL(24.0, ocp_objective(p, s), 1e-14);
}

TEST(OcpProblemHelpers, MaxViolationSeesEveryConstraintKindAndIgnoresAbsentBounds) {
  OcpProblem p;
  p.resize(2, 1, 1, 1, 1);
  p.A[0](0, 0) = p.A[1](0, 0) = 1.0;
  p.B[0](0, 0) = p.B[1](0, 0) = 1.0;
  p.C[0](0, 0) = 1.0;
  p.C[2](0, 0) = 1.0;
  OcpSolution s;
  s.x = {VectorXd::Zero(1), VectorXd::Ones(1), VectorXd::Constant(1, 2.0)};
  s.u = {VectorXd::Ones(1), VectorXd::Ones(1)};
  DOUBLES_EQUAL(0.0, ocp_max_violation(p, s), 0.0);
  p.x0(0) = 0.25;
  DOUBLES_EQUAL(0.25, ocp_max_violation(p, s), 1e-15);
  p.x0(0) = 0.0;
  p.c[1](0) = -0.5;  // dynamics defect of 0.5 at step 1
  DOUBLES_EQUAL(0.5, ocp_max_violation(p, s), 1e-15);
  p.c[1](0) = 0.0;
  p.ub[0](0) = -0.75;  // row 0 at step 0 is x_0 = 0
  DOUBLES_EQUAL(0.75, ocp_max_violation(p, s), 1e-15);
  p.ub[0](0) = kNoBound;
  p.lb[2](0) = 3.0;  // terminal row x_2 = 2
  DOUBLES_EQUAL(1.0, ocp_max_violation(p, s), 1e-15);
  p.lb[2](0) = -kNoBound;
  p.ubu[1](0) = 0.125;
  DOUBLES_EQUAL(0.875, ocp_max_violation(p, s), 1e-15);
  p.ubu[1](0) = 2e20;  // beyond kNoBound: no bound
  p.lbu[1](0) = -5e20;
  DOUBLES_EQUAL(0.0, ocp_max_violation(p, s), 0.0);
}

TEST(OcpProblemHelpers, KktCheckerAcceptsHandComputedMultipliersAndFlagsWrongOnes) {
  // Scalar problem with u >= -0.2: u = -0.2, x1 = 0.8; pi_1 = Q_N x1 = 0.8, pi_0 = A' pi_1,
  // yu = -(R u + B' pi_1) = -0.6 (lower bound active).
  OcpProblem p = scalar_problem(1.0);
  p.lbu[0](0) = -0.2;
  OcpSolution s;
  s.x = {VectorXd::Constant(1, 1.0), VectorXd::Constant(1, 0.8)};
  s.u = {VectorXd::Constant(1, -0.2)};
  OcpDuals d;
  d.pi = {VectorXd::Constant(1, 0.8), VectorXd::Constant(1, 0.8)};
  d.y = {VectorXd::Zero(0), VectorXd::Zero(0)};
  d.yu = {VectorXd::Constant(1, -0.6)};
  OcpKktErrors e = ocp_kkt_errors(p, s, d);
  CHECK_TRUE(e.stationarity < 1e-15 && e.primal < 1e-15 && e.dual_sign == 0.0 && e.complementarity < 1e-15);
  d.yu[0](0) = 0.6;  // pushing from an upper bound that does not exist
  e = ocp_kkt_errors(p, s, d);
  CHECK_TRUE(e.dual_sign > 0.5 && e.stationarity > 0.1);
  d.yu[0](0) = -0.6;
  s.u[0](0) = -0.1;  // off the bound, with a nonzero multiplier (and the dynamics broken)
  e = ocp_kkt_errors(p, s, d);
  CHECK_TRUE(e.complementarity > 0.05 && e.primal > 0.05);
}

TEST(OcpProblemHelpers, CountsActiveConstraintsButNotFixedInputsOrRowsOnlyOnThem) {
  OcpProblem p;
  p.resize(1, 1, 2, 1, 0);
  p.lbu[0] << 0.0, -1.0;
  p.ubu[0] << 0.0, 1.0;  // u0 fixed, u1 free in [-1, 1]
  p.D[0] << 1.0, 0.0;
  p.lb[0](0) = 0.0;
  p.ub[0](0) = 1.0;
  OcpSolution s;
  s.x = {VectorXd::Zero(1), VectorXd::Zero(1)};
  s.u = {(VectorXd(2) << 0.0, 1.0).finished()};
  LONGS_EQUAL(1, ocp_count_active(p, s, 1e-9));  // u1 at its upper bound only
  p.D[0] << 1.0, 1.0;                              // the row now involves u1 and sits at ub
  LONGS_EQUAL(2, ocp_count_active(p, s, 1e-9));
  s.u[0](1) = 0.5;
  LONGS_EQUAL(0, ocp_count_active(p, s, 1e-9));
}

// =============================================================================================

TEST_GROUP(ReferenceQpKnownAnswers){};

TEST(ReferenceQpKnownAnswers, MatchesAnIndependentDenseKktSolveOnAnUnconstrainedProblem) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    OcpProblem p = random_general(seed);
    drop_all_bounds(p);
    // Independent dense solve of the equality-constrained QP [H E'; E 0] [z; nu] = [-g; e],
    // with the variables ordered per stage (x_0, u_0, x_1, u_1, ..., x_N).
    const int nx = p.nx, nu = p.nu, N = p.N;
    const int n = N * (nx + nu) + nx, m = (N + 1) * nx;
    auto xi = [&](int k) { return k * (nx + nu); };
    auto ui = [&](int k) { return k * (nx + nu) + nx; };
    MatrixXd K = MatrixXd::Zero(n + m, n + m);
    VectorXd rhs = VectorXd::Zero(n + m);
    for (int k = 0; k <= N; ++k) {
      K.block(xi(k), xi(k), nx, nx) = p.Q[k];
      rhs.segment(xi(k), nx) = -p.q[k];
      if (k == N) break;
      K.block(xi(k), ui(k), nx, nu) = p.S[k];
      K.block(ui(k), xi(k), nu, nx) = p.S[k].transpose();
      K.block(ui(k), ui(k), nu, nu) = p.R[k];
      rhs.segment(ui(k), nu) = -p.r[k];
    }
    K.block(n, xi(0), nx, nx).setIdentity();
    rhs.segment(n, nx) = p.x0;
    for (int k = 0; k < N; ++k) {
      const int row = n + (k + 1) * nx;
      K.block(row, xi(k + 1), nx, nx).setIdentity();
      K.block(row, xi(k), nx, nx) = -p.A[k];
      K.block(row, ui(k), nx, nu) = -p.B[k];
      rhs.segment(row, nx) = p.c[k];
    }
    K.topRightCorner(n, m) = K.bottomLeftCorner(m, n).transpose();
    const VectorXd sol = K.fullPivLu().solve(rhs);

    const ReferenceResult r = solve_reference(p);
    CHECK_TRUE(r.status == RefStatus::Solved);
    for (int k = 0; k <= N; ++k) {
      CHECK_TRUE((r.sol.x[k] - sol.segment(xi(k), nx)).lpNorm<Eigen::Infinity>() < 1e-10);
      if (k < N) CHECK_TRUE((r.sol.u[k] - sol.segment(ui(k), nu)).lpNorm<Eigen::Infinity>() < 1e-10);
    }
    OcpSolution dense;
    for (int k = 0; k <= N; ++k) dense.x.push_back(sol.segment(xi(k), nx));
    for (int k = 0; k < N; ++k) dense.u.push_back(sol.segment(ui(k), nu));
    DOUBLES_EQUAL(ocp_objective(p, dense), r.objective, 1e-11 * (1.0 + std::abs(r.objective)));
  }
}

TEST(ReferenceQpKnownAnswers, FindsTheHandComputedAnswerOfAScalarProblemWithAnActiveInputBound) {
  // Unconstrained: u = -x0/2 = -0.5. With u >= -0.2: u = -0.2, x1 = 0.8, cost 0.02 + 0.32.
  OcpProblem p = scalar_problem(1.0);
  ReferenceResult r = solve_reference(p);
  CHECK_TRUE(r.status == RefStatus::Solved);
  DOUBLES_EQUAL(-0.5, r.sol.u[0](0), 1e-13);
  DOUBLES_EQUAL(0.25, r.objective, 1e-13);

  p.lbu[0](0) = -0.2;
  r = solve_reference(p);
  CHECK_TRUE(r.status == RefStatus::Solved);
  DOUBLES_EQUAL(-0.2, r.sol.u[0](0), 1e-13);
  DOUBLES_EQUAL(0.8, r.sol.x[1](0), 1e-13);
  DOUBLES_EQUAL(0.34, r.objective, 1e-13);
  // d/du of the cost at the bound is u + x1 = 0.6 > 0: the lower bound pushes with 0.6.
  DOUBLES_EQUAL(-0.6, r.duals.yu[0](0), 1e-12);
}

TEST(ReferenceQpKnownAnswers, FindsTheHandComputedAnswerOfAScalarProblemWithAnActiveTerminalRow) {
  // x1 >= 0.9 forces u = -0.1: cost 0.005 + 0.405. Multiplier: d/du = u + x1 = 0.8.
  OcpProblem p;
  p.resize(1, 1, 1, 0, 1);
  p.x0(0) = 1.0;
  p.A[0](0, 0) = 1.0;
  p.B[0](0, 0) = 1.0;
  p.R[0](0, 0) = 1.0;
  p.Q[1](0, 0) = 1.0;
  p.C[1](0, 0) = 1.0;
  p.lb[1](0) = 0.9;
  const ReferenceResult r = solve_reference(p);
  CHECK_TRUE(r.status == RefStatus::Solved);
  DOUBLES_EQUAL(-0.1, r.sol.u[0](0), 1e-13);
  DOUBLES_EQUAL(0.41, r.objective, 1e-13);
  DOUBLES_EQUAL(-0.8, r.duals.y[1](0), 1e-12);
}

TEST(ReferenceQpKnownAnswers, ClampsEachInputWhenOnlyTheInputsAreWeighted) {
  // Q = 0 (PSD, singular), S = 0, R diagonal: each input minimises 1/2 R u^2 + r u on its own
  // interval, so u = clamp(-r/R, lbu, ubu) exactly.
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    OcpProblem p = random_stage1(seed, Stage1Variant::ActiveBounds);
    for (int k = 0; k <= p.N; ++k) {
      p.Q[k].setZero();
      p.q[k].setZero();
    }
    for (int k = 0; k < p.N; ++k) {
      p.r[k](0) = (k % 3 == 0) ? 0.1 : (k % 3 == 1 ? -0.001 : -0.01);  // f_c below 0, at ~30 N, above F_max
      p.r[k](1) = (k % 2 == 0) ? 3.0 : -0.5;
    }
    const ReferenceResult r = solve_reference(p);
    CHECK_TRUE(r.status == RefStatus::Solved);
    for (int k = 0; k < p.N; ++k) {
      for (int j = 0; j < p.nu; ++j) {
        const double expect = std::clamp(-p.r[k](j) / p.R[k](j, j), p.lbu[k](j), p.ubu[k](j));
        DOUBLES_EQUAL(expect, r.sol.u[k](j), 1e-12 * (1.0 + std::abs(expect)));
      }
    }
  }
}

TEST(ReferenceQpKnownAnswers, HonoursFixedInputsAndEqualityRowsExactly) {
  // Pin one input and one row to their values at the solution of the free problem: the
  // solution may not change, and the pinned values must hold exactly.
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const OcpProblem free_problem = random_general(seed);
    const ReferenceResult r0 = solve_reference(free_problem);
    CHECK_TRUE(r0.status == RefStatus::Solved);
    OcpProblem p = free_problem;
    const double u_fix = r0.sol.u[2](1);
    p.lbu[2](1) = p.ubu[2](1) = u_fix;
    const double row = (p.C[5] * r0.sol.x[5] + p.D[5] * r0.sol.u[5])(0);
    p.lb[5](0) = p.ub[5](0) = row;
    const ReferenceResult r = solve_reference(p);
    check_kkt(p, r, "fixed input and equality row");
    DOUBLES_EQUAL(u_fix, r.sol.u[2](1), 1e-14 * (1.0 + std::abs(u_fix)));
    DOUBLES_EQUAL(row, (p.C[5] * r.sol.x[5] + p.D[5] * r.sol.u[5])(0), 1e-12);
    DOUBLES_EQUAL(r0.objective, r.objective, 1e-10 * (1.0 + std::abs(r0.objective)));
  }
}

TEST(ReferenceQpKnownAnswers, SolvesAProblemWithoutFreeVariablesAndChecksItsConstantRows) {
  OcpProblem p;
  p.resize(1, 1, 1, 0, 1);
  p.x0(0) = 1.0;
  p.A[0](0, 0) = 1.0;
  p.B[0](0, 0) = 1.0;
  p.R[0](0, 0) = 1.0;
  p.Q[1](0, 0) = 1.0;
  p.lbu[0](0) = p.ubu[0](0) = 0.5;  // everything is determined: x1 = 1.5
  p.C[1](0, 0) = 1.0;
  p.ub[1](0) = 2.0;
  ReferenceResult r = solve_reference(p);
  CHECK_TRUE(r.status == RefStatus::Solved);
  DOUBLES_EQUAL(1.5, r.sol.x[1](0), 1e-14);
  DOUBLES_EQUAL(1.25, r.objective, 1e-14);
  check_kkt(p, r, "no free variables");
  p.ub[1](0) = 1.0;  // x1 <= 1 cannot hold
  r = solve_reference(p);
  CHECK_TRUE(r.status == RefStatus::Infeasible);
  DOUBLES_EQUAL(0.5, r.min_violation, 1e-12);
}

// =============================================================================================

TEST_GROUP(ReferenceQpOptimality){};

TEST(ReferenceQpOptimality, SatisfiesTheKktConditionsOnRandomStage1Problems) {
  for (Stage1Variant v : {Stage1Variant::Nominal, Stage1Variant::ActiveBounds, Stage1Variant::AffineTerm}) {
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
      const OcpProblem p = random_stage1(seed, v);
      check_kkt(p, solve_reference(p), "stage1 variant " + std::to_string(static_cast<int>(v)) + " seed " + std::to_string(seed));
    }
  }
}

TEST(ReferenceQpOptimality, SatisfiesTheKktConditionsOnRandomStage2Problems) {
  for (Stage2Variant v : {Stage2Variant::Nominal, Stage2Variant::ManyActiveFriction, Stage2Variant::ChangingContacts,
                          Stage2Variant::FourStance}) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      const OcpProblem p = random_stage2(seed, v);
      check_kkt(p, solve_reference(p), "stage2 variant " + std::to_string(static_cast<int>(v)) + " seed " + std::to_string(seed));
    }
  }
}

TEST(ReferenceQpOptimality, SatisfiesTheKktConditionsOnRandomGeneralProblems) {
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const OcpProblem p = random_general(seed);
    check_kkt(p, solve_reference(p), "general seed " + std::to_string(seed));
  }
}

TEST(ReferenceQpOptimality, SatisfiesTheKktConditionsAlongClosedLoopSequences) {
  const std::vector<OcpProblem> s1 = stage1_sequence(3, 6);
  const std::vector<OcpProblem> s2 = stage2_sequence(3, 6);
  for (size_t i = 0; i < s1.size(); ++i) check_kkt(s1[i], solve_reference(s1[i]), "stage1 sequence " + std::to_string(i));
  for (size_t i = 0; i < s2.size(); ++i) check_kkt(s2[i], solve_reference(s2[i]), "stage2 sequence " + std::to_string(i));
}

TEST(ReferenceQpOptimality, NoFeasibleDirectionLowersTheObjective) {
  // Another feasible point comes from the same constraints with a different cost; by convexity
  // every point between the two is feasible, and none may be better than the reference answer.
  std::vector<OcpProblem> problems = {random_general(21), random_stage1(21, Stage1Variant::ActiveBounds),
                                      random_stage2(21, Stage2Variant::ManyActiveFriction)};
  for (const OcpProblem& p : problems) {
    const ReferenceResult best = solve_reference(p);
    CHECK_TRUE(best.status == RefStatus::Solved);
    for (int variant = 0; variant < 3; ++variant) {
      OcpProblem other = p;
      for (int k = 0; k <= p.N; ++k) other.q[k] = -other.q[k] * (1.0 + variant);
      for (int k = 0; k < p.N; ++k) other.r[k] = -other.r[k] + VectorXd::Constant(p.nu, 0.01 * (variant - 1));
      const ReferenceResult alt = solve_reference(other);
      CHECK_TRUE(alt.status == RefStatus::Solved);
      for (double theta : {1e-7, 1e-4, 1e-2, 0.3, 1.0}) {
        OcpSolution mix = best.sol;
        for (int k = 0; k <= p.N; ++k) mix.x[k] += theta * (alt.sol.x[k] - best.sol.x[k]);
        for (int k = 0; k < p.N; ++k) mix.u[k] += theta * (alt.sol.u[k] - best.sol.u[k]);
        CHECK_TRUE(ocp_max_violation(p, mix) < 1e-9);
        CHECK_TRUE(ocp_objective(p, mix) >= best.objective - 1e-12 * (1.0 + std::abs(best.objective)));
      }
    }
  }
}

TEST(ReferenceQpOptimality, GivesTheSameAnswerWhenRowsAreRescaled) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const OcpProblem p = random_general(seed);
    OcpProblem scaled = p;
    for (int k = 0; k <= p.N; ++k) {
      const double f = 0.01 + 50.0 * k;  // positive row scaling keeps the feasible set
      scaled.C[k] *= f;
      if (k < p.N) scaled.D[k] *= f;
      for (int i = 0; i < scaled.lb[k].size(); ++i) {
        if (finite_bound(scaled.lb[k](i))) scaled.lb[k](i) *= f;
        if (finite_bound(scaled.ub[k](i))) scaled.ub[k](i) *= f;
      }
    }
    const ReferenceResult a = solve_reference(p), b = solve_reference(scaled);
    CHECK_TRUE(a.status == RefStatus::Solved && b.status == RefStatus::Solved);
    DOUBLES_EQUAL(a.objective, b.objective, 1e-10 * (1.0 + std::abs(a.objective)));
    for (int k = 0; k < p.N; ++k) CHECK_TRUE((a.sol.u[k] - b.sol.u[k]).lpNorm<Eigen::Infinity>() < 1e-8);
  }
}

// =============================================================================================

TEST_GROUP(ReferenceQpFeasibility){};

TEST(ReferenceQpFeasibility, ReportsContradictoryInputBoundsAsInfeasible) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const OcpProblem g = random_general_infeasible(seed, InfeasibleKind::ContradictoryInputBounds);
    const OcpProblem s1 = make_infeasible(random_stage1(seed), InfeasibleKind::ContradictoryInputBounds, seed);
    const OcpProblem s2 = make_infeasible(random_stage2(seed), InfeasibleKind::ContradictoryInputBounds, seed);
    for (const OcpProblem* p : {&g, &s1, &s2}) {
      const ReferenceResult r = solve_reference(*p);
      CHECK_TRUE(r.status == RefStatus::Infeasible);
      CHECK_TRUE(r.min_violation > kInfeasibleViolation);
    }
  }
}

TEST(ReferenceQpFeasibility, ReportsContradictoryRowBoundsAsInfeasible) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const OcpProblem g = random_general_infeasible(seed, InfeasibleKind::ContradictoryRowBounds);
    const OcpProblem s2 = make_infeasible(random_stage2(seed), InfeasibleKind::ContradictoryRowBounds, seed);
    CHECK_TRUE(solve_reference(g).status == RefStatus::Infeasible);
    CHECK_TRUE(solve_reference(s2).status == RefStatus::Infeasible);
  }
}

TEST(ReferenceQpFeasibility, ReportsAnUnreachableTerminalStateAsInfeasible) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const OcpProblem p = random_general_infeasible(seed, InfeasibleKind::UnreachableTerminalState);
    // Every individual bound is consistent: only the dynamics make the terminal row unreachable.
    for (int k = 0; k < p.N; ++k) CHECK_TRUE((p.lbu[k].array() <= p.ubu[k].array()).all());
    for (int k = 0; k <= p.N; ++k) CHECK_TRUE((p.lb[k].array() <= p.ub[k].array()).all());
    const ReferenceResult r = solve_reference(p);
    CHECK_TRUE(r.status == RefStatus::Infeasible);
  }
}

TEST(ReferenceQpFeasibility, ReportsTheFeasibleOriginalsAsSolved) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    CHECK_TRUE(solve_reference(random_general(seed)).status == RefStatus::Solved);
    CHECK_TRUE(solve_reference(random_stage1(seed)).status == RefStatus::Solved);
    CHECK_TRUE(solve_reference(random_stage2(seed)).status == RefStatus::Solved);
  }
}

TEST(ReferenceQpFeasibility, SolvesProblemsWhoseFeasibleSetIsTinyButNotEmpty) {
  // The unreachable-terminal construction with its bound moved just inside the reachable set:
  // the feasible set is a sliver, but it exists. The reachable maximum of the bounded row is
  // computed here independently, by simulating unit input perturbations.
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    OcpProblem p = random_general_infeasible(seed, InfeasibleKind::UnreachableTerminalState);
    auto terminal_row = [&](const std::vector<VectorXd>& u) {
      VectorXd x = p.x0;
      for (int k = 0; k < p.N; ++k) x = p.A[k] * x + p.B[k] * u[static_cast<size_t>(k)] + p.c[k];
      return (p.C[p.N] * x)(0);
    };
    std::vector<VectorXd> u0(static_cast<size_t>(p.N), VectorXd::Zero(p.nu));
    const double base = terminal_row(u0);
    double reach = base;
    for (int k = 0; k < p.N; ++k) {
      for (int j = 0; j < p.nu; ++j) {
        std::vector<VectorXd> u = u0;
        u[static_cast<size_t>(k)](j) = 1.0;
        const double slope = terminal_row(u) - base;
        reach += std::max(slope * p.lbu[k](j), slope * p.ubu[k](j));
      }
    }
    CHECK_TRUE(p.lb[p.N](0) > reach + 0.05);
    p.lb[p.N](0) = reach - 1e-5;
    const ReferenceResult r = solve_reference(p);
    CHECK_TRUE(r.status == RefStatus::Solved);
    CHECK_TRUE(ocp_max_violation(p, r.sol) < 1e-10);
    p.lb[p.N](0) = reach + 1e-4;  // and just outside it
    CHECK_TRUE(solve_reference(p).status == RefStatus::Infeasible);
  }
}

// =============================================================================================

TEST_GROUP(RandomOcpGenerators){};

TEST(RandomOcpGenerators, AreDeterministicInTheSeed) {
  CHECK_TRUE(identical(random_stage1(5), random_stage1(5)));
  CHECK_TRUE(identical(random_stage2(5, Stage2Variant::ChangingContacts), random_stage2(5, Stage2Variant::ChangingContacts)));
  CHECK_TRUE(identical(random_general(5), random_general(5)));
  CHECK_FALSE(identical(random_stage1(5), random_stage1(6)));
  CHECK_FALSE(identical(random_stage2(5), random_stage2(6)));
  CHECK_FALSE(identical(random_general(5), random_general(6)));
}

TEST(RandomOcpGenerators, ZeroOrderHoldMatchesAFineRungeKuttaIntegration) {
  // A stage-1-like nilpotent model with an affine term, integrated with RK4: with a constant
  // input the exact solution is a polynomial of degree <= 3 in t, which RK4 integrates exactly.
  MatrixXd Ac = MatrixXd::Zero(7, 7);
  Ac(0, 3) = 1.0;
  Ac(1, 4) = 1.0;
  Ac(2, 5) = 1.0;
  Ac(4, 6) = -0.3 * 0.8;
  Ac(5, 6) = -0.3 * 0.6;
  MatrixXd Bc = MatrixXd::Zero(7, 2);
  Bc(3, 1) = -30.0 / 0.13;
  Bc(4, 0) = 0.8 / 5.0;
  Bc(5, 0) = 0.6 / 5.0;
  VectorXd cc = VectorXd::LinSpaced(7, 0.1, 0.7);
  MatrixXd A, B;
  VectorXd c;
  zoh_nilpotent(Ac, Bc, cc, 0.03, A, B, c);
  VectorXd x(7);
  x << 0.3, 1.0, -2.0, 0.4, 0.2, -0.1, 9.81;
  VectorXd u(2);
  u << 25.0, 0.07;
  VectorXd y = x;
  const int steps = 30;
  const double h = 0.03 / steps;
  auto f = [&](const VectorXd& z) { return VectorXd(Ac * z + Bc * u + cc); };
  for (int i = 0; i < steps; ++i) {
    const VectorXd k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2), k4 = f(y + h * k3);
    y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  CHECK_TRUE((A * x + B * u + c - y).lpNorm<Eigen::Infinity>() < 1e-12);
}

TEST(RandomOcpGenerators, Stage1ProblemsHaveTheStatedStructure) {
  for (Stage1Variant v : {Stage1Variant::Nominal, Stage1Variant::ActiveBounds, Stage1Variant::AffineTerm}) {
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      const OcpProblem p = random_stage1(seed, v);
      LONGS_EQUAL(10, p.N);
      LONGS_EQUAL(7, p.nx);
      LONGS_EQUAL(2, p.nu);
      LONGS_EQUAL(0, p.nc);
      LONGS_EQUAL(0, p.nc_N);
      DOUBLES_EQUAL(9.81, p.x0(6), 0.0);
      for (int k = 0; k <= p.N; ++k) {
        CHECK_TRUE(p.Q[k].isDiagonal(0.0));
        CHECK_TRUE(p.Q[k].diagonal().minCoeff() >= 0.0);
        DOUBLES_EQUAL(0.0, p.Q[k](6, 6), 0.0);  // no weight on the gravity state
      }
      for (int k = 0; k < p.N; ++k) {
        CHECK_TRUE(p.R[k].isDiagonal(0.0));
        CHECK_TRUE(p.R[k].diagonal().minCoeff() > 0.0);
        CHECK_TRUE(p.S[k].isZero(0.0));
        DOUBLES_EQUAL(0.0, p.lbu[k](0), 0.0);
        CHECK_TRUE(p.ubu[k](0) >= 55.0 && p.ubu[k](0) <= 65.0);
        DOUBLES_EQUAL(-0.15, p.lbu[k](1), 0.0);
        DOUBLES_EQUAL(0.15, p.ubu[k](1), 0.0);
        // Integrator chains: psi <- omega, p <- v, v <- g (friction), omega <- d, v <- f_c.
        DOUBLES_EQUAL(0.03, p.A[k](0, 3), 1e-15);
        DOUBLES_EQUAL(0.03, p.A[k](1, 4), 1e-15);
        DOUBLES_EQUAL(0.0, p.A[k](0, 1), 0.0);
        const double friction = std::hypot(p.A[k](4, 6), p.A[k](5, 6)) / 0.03;  // mu * |h|, |h| = 1
        CHECK_TRUE(friction >= 0.2 - 1e-12 && friction <= 0.5 + 1e-12);
        CHECK_TRUE(p.B[k](3, 1) < 0.0);  // a positive d turns the box clockwise
        DOUBLES_EQUAL(0.0, p.B[k](3, 0), 0.0);
        const double accel = std::hypot(p.B[k](4, 0), p.B[k](5, 0)) / 0.03;  // 1 / m_b
        CHECK_TRUE(accel > 1.0 / 5.6 && accel < 1.0 / 4.4);
        if (v != Stage1Variant::AffineTerm) CHECK_TRUE(p.c[k].isZero(0.0));
      }
    }
  }
  CHECK_FALSE(random_stage1(1, Stage1Variant::AffineTerm).c[3].isZero(0.0));
}

// The spec's stage 2 has a 13th state g (g' = 0, no weight) that carries gravity into p_z and
// v_z; the solver's 12 states have it in c_k instead. Put the state back (x0 gets -9.81, A a
// column that moves p_z by dt^2/2 and v_z by dt per unit of it, c loses what that column
// adds) and the reference solver must find the same forces and the same trajectory.
TEST(RandomOcpGenerators, Stage2WithTheSpecsGravityStateIsTheSameQp) {
  const double g = 9.81, dt = 0.03;
  for (Stage2Variant v : {Stage2Variant::Nominal, Stage2Variant::ChangingContacts}) {
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      const OcpProblem p12 = random_stage2(seed, v);
      OcpProblem p13;
      p13.resize(p12.N, 13, p12.nu, p12.nc, p12.nc_N);
      p13.x0.head(12) = p12.x0;
      p13.x0(12) = -g;
      for (int k = 0; k <= p12.N; ++k) {
        p13.Q[k].topLeftCorner(12, 12) = p12.Q[k];
        p13.q[k].head(12) = p12.q[k];
        p13.lb[k] = p12.lb[k];
        p13.ub[k] = p12.ub[k];
        if (k < p12.N) {
          p13.A[k].topLeftCorner(12, 12) = p12.A[k];
          p13.A[k](12, 12) = 1.0;
          p13.A[k](5, 12) = 0.5 * dt * dt;
          p13.A[k](11, 12) = dt;
          p13.B[k].topRows(12) = p12.B[k];
          p13.c[k].head(12) = p12.c[k];
          p13.c[k](5) += 0.5 * dt * dt * g;
          p13.c[k](11) += dt * g;
          p13.S[k].topRows(12) = p12.S[k];
          p13.R[k] = p12.R[k];
          p13.r[k] = p12.r[k];
          p13.D[k] = p12.D[k];
          p13.C[k].leftCols(12) = p12.C[k];
          p13.lbu[k] = p12.lbu[k];
          p13.ubu[k] = p12.ubu[k];
        }
      }
      const ReferenceResult r12 = solve_reference(p12);
      const ReferenceResult r13 = solve_reference(p13);
      CHECK_TRUE(r12.status == RefStatus::Solved);
      CHECK_TRUE(r13.status == RefStatus::Solved);
      double du = 0.0, dx = 0.0, f = 0.0;
      for (int k = 0; k < p12.N; ++k) {
        du = std::max(du, (r12.sol.u[k] - r13.sol.u[k]).lpNorm<Eigen::Infinity>());
        f = std::max(f, r12.sol.u[k].lpNorm<Eigen::Infinity>());
      }
      for (int k = 0; k <= p12.N; ++k) {
        dx = std::max(dx, (r12.sol.x[k] - r13.sol.x[k].head(12)).lpNorm<Eigen::Infinity>());
        DOUBLES_EQUAL(-g, r13.sol.x[k](12), 1e-9);
      }
      CHECK_TRUE(f > 10.0);           // the feet carry the weight: a problem with forces in it
      CHECK_TRUE(du <= 1e-5 * f);     // newtons
      CHECK_TRUE(dx <= 1e-7);         // metres, radians and their rates
    }
  }
}

TEST(RandomOcpGenerators, Stage2ProblemsHaveTheStatedStructure) {
  for (Stage2Variant v : {Stage2Variant::Nominal, Stage2Variant::ManyActiveFriction, Stage2Variant::ChangingContacts,
                          Stage2Variant::FourStance}) {
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      const OcpProblem p = random_stage2(seed, v);
      LONGS_EQUAL(10, p.N);
      LONGS_EQUAL(12, p.nx);
      LONGS_EQUAL(12, p.nu);
      LONGS_EQUAL(16, p.nc);
      LONGS_EQUAL(0, p.nc_N);
      const auto stance = stage2_stance(p);
      for (int k = 0; k <= p.N; ++k) {
        CHECK_TRUE(p.Q[k].isDiagonal(0.0));
        CHECK_TRUE(p.Q[k].diagonal().minCoeff() >= 0.0);
      }
      for (int k = 0; k < p.N; ++k) {
        CHECK_TRUE(p.R[k].isDiagonal(0.0));
        CHECK_TRUE(p.R[k].diagonal().minCoeff() >= 1e-5 && p.R[k].diagonal().maxCoeff() <= 1e-4);
        CHECK_TRUE(p.S[k].isZero(0.0));
        CHECK_TRUE(p.C[k].isZero(0.0));
        DOUBLES_EQUAL(0.03, p.A[k](3, 9), 1e-15);    // p <- v
        // Gravity (no vertical push): vz falls by g dt and pz by g dt^2 / 2 per step.
        DOUBLES_EQUAL(-0.03 * 9.81, p.c[k](11), 1e-15);
        DOUBLES_EQUAL(-0.03 * 0.03 / 2 * 9.81, p.c[k](5), 1e-15);
        const double fc = std::hypot(p.c[k](9), p.c[k](10)) / 0.03 * 12.0;  // ~ f_c (m ~ 12)
        CHECK_TRUE(fc <= 60.0 * 12.0 / 11.5 + 1e-9);
        int n_stance = 0;
        for (int i = 0; i < 4; ++i) {
          const bool st = stance[static_cast<size_t>(k)][static_cast<size_t>(i)];
          n_stance += st ? 1 : 0;
          for (int j = 0; j < 3; ++j) {
            if (!st) {
              DOUBLES_EQUAL(0.0, p.lbu[k](3 * i + j), 0.0);
              DOUBLES_EQUAL(0.0, p.ubu[k](3 * i + j), 0.0);
            }
          }
          if (st) {
            DOUBLES_EQUAL(-kNoBound, p.lbu[k](3 * i), 0.0);
            DOUBLES_EQUAL(kNoBound, p.ubu[k](3 * i + 1), 0.0);
            CHECK_TRUE(p.lbu[k](3 * i + 2) >= 0.0 && p.lbu[k](3 * i + 2) <= 10.0);
            CHECK_TRUE(p.ubu[k](3 * i + 2) >= 150.0 && p.ubu[k](3 * i + 2) <= 250.0);
          }
          // Friction pyramid rows: [fx - mu fz <= 0, fx + mu fz >= 0, fy - mu fz <= 0, fy + mu fz >= 0].
          for (int j = 0; j < 4; ++j) {
            const int row = 4 * i + j;
            const int tangential = 3 * i + (j < 2 ? 0 : 1);
            const double mu = std::abs(p.D[k](row, 3 * i + 2));
            CHECK_TRUE(mu >= 0.25 && mu <= 0.8);
            for (int col = 0; col < 12; ++col) {
              if (col != tangential && col != 3 * i + 2) DOUBLES_EQUAL(0.0, p.D[k](row, col), 0.0);
            }
            DOUBLES_EQUAL(1.0, p.D[k](row, tangential), 0.0);
            const bool upper = (j % 2 == 0);
            DOUBLES_EQUAL(upper ? -mu : mu, p.D[k](row, 3 * i + 2), 0.0);
            DOUBLES_EQUAL(upper ? -kNoBound : 0.0, p.lb[k](row), 0.0);
            DOUBLES_EQUAL(upper ? 0.0 : kNoBound, p.ub[k](row), 0.0);
          }
        }
        if (v == Stage2Variant::FourStance) {
          LONGS_EQUAL(4, n_stance);
        } else if (v == Stage2Variant::ChangingContacts) {
          CHECK_TRUE(n_stance == 2 || n_stance == 4);
        } else {
          // Trot: exactly one diagonal pair, FR+RL or FL+RR.
          LONGS_EQUAL(2, n_stance);
          const auto& s = stance[static_cast<size_t>(k)];
          CHECK_TRUE(s[0] == s[3] && s[1] == s[2] && s[0] != s[1]);
        }
      }
      if (v == Stage2Variant::Nominal || v == Stage2Variant::ManyActiveFriction) {
        int switches = 0;
        for (int k = 1; k < p.N; ++k) switches += stance[static_cast<size_t>(k)] != stance[static_cast<size_t>(k - 1)] ? 1 : 0;
        CHECK_TRUE(switches >= 1 && switches <= 2);  // duty 0.5 over one 10-step cycle
      }
    }
  }
}

TEST(RandomOcpGenerators, Stage2ChangingContactsSwitchesAtManyStepsIncludingTheFirst) {
  std::set<int> first_switch;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const auto stance = stage2_stance(random_stage2(seed, Stage2Variant::ChangingContacts));
    for (int k = 1; k < kStageHorizon; ++k) {
      if (stance[static_cast<size_t>(k)] != stance[static_cast<size_t>(k - 1)]) {
        first_switch.insert(k);
        break;
      }
    }
  }
  CHECK_TRUE(first_switch.count(1) == 1);  // pattern changes right after step 0
  CHECK_TRUE(first_switch.size() >= 3);
}

TEST(RandomOcpGenerators, GeneralProblemsAreDenseWithPsdStageHessians) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const OcpProblem p = random_general(seed);
    LONGS_EQUAL(8, p.N);
    LONGS_EQUAL(4, p.nx);
    LONGS_EQUAL(2, p.nu);
    LONGS_EQUAL(3, p.nc);
    LONGS_EQUAL(2, p.nc_N);
    for (int k = 0; k < p.N; ++k) {
      MatrixXd Hk(6, 6);
      Hk << p.Q[k], p.S[k], p.S[k].transpose(), p.R[k];
      CHECK_TRUE(Eigen::SelfAdjointEigenSolver<MatrixXd>(Hk).eigenvalues().minCoeff() > -1e-12);
      CHECK_TRUE(Eigen::SelfAdjointEigenSolver<MatrixXd>(p.R[k]).eigenvalues().minCoeff() > 1e-3);
      CHECK_FALSE(p.S[k].isZero(0.0));
      CHECK_TRUE((p.C[k].array() != 0.0).all() && (p.D[k].array() != 0.0).all());
      CHECK_TRUE((p.lb[k].array() <= p.ub[k].array()).all());
    }
    CHECK_TRUE((p.C[p.N].array() != 0.0).all());
  }
}

TEST(RandomOcpGenerators, ManyActiveFrictionProblemsHaveManyActiveConstraints) {
  int total_aggressive = 0, total_nominal = 0;
  const int count = 8;
  for (std::uint64_t seed = 0; seed < count; ++seed) {
    const OcpProblem a = random_stage2(seed, Stage2Variant::ManyActiveFriction);
    const ReferenceResult ra = solve_reference(a);
    CHECK_TRUE(ra.status == RefStatus::Solved);
    total_aggressive += ocp_count_active(a, ra.sol, 1e-8);
    const OcpProblem n = random_stage2(seed, Stage2Variant::Nominal);
    const ReferenceResult rn = solve_reference(n);
    CHECK_TRUE(rn.status == RefStatus::Solved);
    total_nominal += ocp_count_active(n, rn.sol, 1e-8);
  }
  CHECK_TRUE(total_aggressive >= 6 * count);
  CHECK_TRUE(total_aggressive > total_nominal);
}

TEST(RandomOcpGenerators, Stage1ActiveBoundsProblemsPushInputsToTheirBounds) {
  int total = 0;
  const int count = 8;
  for (std::uint64_t seed = 0; seed < count; ++seed) {
    const OcpProblem p = random_stage1(seed, Stage1Variant::ActiveBounds);
    const ReferenceResult r = solve_reference(p);
    CHECK_TRUE(r.status == RefStatus::Solved);
    total += ocp_count_active(p, r.sol, 1e-8);
  }
  CHECK_TRUE(total >= 6 * count);
}

TEST(RandomOcpGenerators, SequencesMoveSmoothlyAndNeverRepeatAProblem) {
  const std::vector<OcpProblem> s2 = stage2_sequence(9, 60);
  const std::vector<OcpProblem> s1 = stage1_sequence(9, 60);
  LONGS_EQUAL(60, static_cast<long>(s2.size()));
  LONGS_EQUAL(60, static_cast<long>(s1.size()));
  for (size_t n = 1; n < s2.size(); ++n) {
    const OcpProblem& a = s2[n - 1];
    const OcpProblem& b = s2[n];
    CHECK_FALSE((a.x0.array() == b.x0.array()).all());
    CHECK_FALSE((a.A[0].array() == b.A[0].array()).all());  // yaw moves
    CHECK_FALSE((a.q[0].array() == b.q[0].array()).all());  // reference moves
    CHECK_FALSE((a.c[0].array() == b.c[0].array()).all());  // box force moves
    CHECK_TRUE((a.x0 - b.x0).lpNorm<Eigen::Infinity>() < 0.05);  // 3 ms apart
    CHECK_TRUE((a.A[5] - b.A[5]).lpNorm<Eigen::Infinity>() < 1e-3);
  }
  for (size_t n = 1; n < s1.size(); ++n) {
    CHECK_FALSE((s1[n - 1].x0.array() == s1[n].x0.array()).all());
    CHECK_FALSE((s1[n - 1].q[0].array() == s1[n].q[0].array()).all());
    CHECK_FALSE((s1[n - 1].B[0].array() == s1[n].B[0].array()).all());
    CHECK_TRUE((s1[n - 1].x0 - s1[n].x0).lpNorm<Eigen::Infinity>() < 0.05);
  }
  // The trot phase advances 3 ms per problem: 10 problems later the pattern is shifted by one
  // step (one 30 ms prediction step), and the contact pattern does change along the sequence
  // (60 problems span 0.18 s, longer than one 0.15 s stance).
  int changes = 0;
  for (size_t n = 0; n + 10 < s2.size(); ++n) {
    const auto now = stage2_stance(s2[n]);
    const auto later = stage2_stance(s2[n + 10]);
    for (int k = 0; k + 1 < kStageHorizon; ++k) CHECK_TRUE(later[static_cast<size_t>(k)] == now[static_cast<size_t>(k + 1)]);
    changes += stage2_stance(s2[n + 1])[0] != now[0] ? 1 : 0;
  }
  CHECK_TRUE(changes >= 1);
}

// =============================================================================================

TEST_GROUP(OcpTextFormat){};

TEST(OcpTextFormat, WriteThenReadRoundTripsExactly) {
  const std::vector<OcpProblem> problems = {random_stage2(4, Stage2Variant::ChangingContacts), random_general(4),
                                            random_stage1(4, Stage1Variant::AffineTerm)};
  for (const OcpProblem& p : problems) {
    const ReferenceResult r = solve_reference(p);
    std::stringstream ss;
    write_ocp_text(ss, p, &r.sol, to_string(r.status));
    OcpProblem q;
    OcpSolution s;
    std::string status, error;
    CHECK_TEXT(read_ocp_text(ss, q, &s, &status, &error), error.c_str());
    CHECK_TRUE(identical(p, q));
    CHECK_TRUE(same_vectors(r.sol.x, s.x));
    CHECK_TRUE(same_vectors(r.sol.u, s.u));
    STRCMP_EQUAL("solved", status.c_str());
  }
}

TEST(OcpTextFormat, PrintsAbsentBoundsAsOneE20AndSeventeenDigits) {
  OcpProblem p = scalar_problem(1.0 / 3.0);
  std::stringstream ss;
  write_ocp_text(ss, p, nullptr, "");
  const std::string text = ss.str();
  STRCMP_CONTAINS("lbu 0 1 1 -1e+20\n", text.c_str());
  STRCMP_CONTAINS("x0 0 1 1 0.33333333333333331\n", text.c_str());
  CHECK_TRUE(text.rfind("ocp 1 1 1 0 0\n", 0) == 0);  // the header is the first line
  STRCMP_CONTAINS("C 0 0 1\n", text.c_str());
  STRCMP_CONTAINS("\nstatus none\n", text.c_str());
}

TEST(OcpTextFormat, ReadsAFileWithoutASolutionAndWithCommentsAndBlankLines) {
  const OcpProblem p = random_general(8);
  std::stringstream ss;
  write_ocp_text(ss, p, nullptr, "not_solved");
  std::vector<std::string> lines = lines_of(ss.str());
  lines.insert(lines.begin() + 3, "# a comment in the middle");
  lines.insert(lines.begin() + 5, "   ");
  lines.insert(lines.begin(), "");
  std::istringstream in(join(lines));
  OcpProblem q;
  OcpSolution s;
  s.x.push_back(VectorXd::Ones(2));
  std::string status, error;
  CHECK_TEXT(read_ocp_text(in, q, &s, &status, &error), error.c_str());
  CHECK_TRUE(identical(p, q));
  CHECK_TRUE(s.x.empty() && s.u.empty());
  STRCMP_EQUAL("not_solved", status.c_str());
}

TEST(OcpTextFormat, NamesTheLineOfEachKindOfMalformedInput) {
  const OcpProblem p = random_general(8);
  std::stringstream ss;
  write_ocp_text(ss, p, nullptr, "solved");
  const std::vector<std::string> good = lines_of(ss.str());
  // Line numbers are 1-based; good[0] is the header, good[1] a comment, good[2] x0, good[3] A 0.
  struct Case {
    size_t index;
    std::string replacement;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {3, "A 0 4 4 1 2 3", "line 4: "},                                  // too few values
      {4, "B 0 4 2 1 2 3 4 5 6 7 x", "line 5: "},                        // bad value
      {5, "c 0 4 1 1 nan 3 4", "line 6: "},                              // non-finite value
      {6, "Qx 0 4 4", "line 7: "},                                       // unknown block
      {7, "S 9 4 2 1 2 3 4 5 6 7 8", "line 8: "},                        // step out of range
      {8, "R 0 3 2 1 2 3 4 5 6", "line 9: "},                            // wrong size
      {0, "ocp 8 4 2 3", "line 1: "},                                    // bad header
      {1, "ocp 8 4 2 3 2", "line 2: "},                                  // second header
      {good.size() - 1, "status two words", "line " + std::to_string(good.size()) + ": "},
  };
  for (const Case& c : cases) {
    std::vector<std::string> lines = good;
    lines[c.index] = c.replacement;
    std::istringstream in(join(lines));
    OcpProblem q;
    std::string error;
    CHECK_FALSE(read_ocp_text(in, q, nullptr, nullptr, &error));
    STRCMP_CONTAINS(c.expect.c_str(), error.c_str());
  }
  {  // duplicate block
    std::vector<std::string> lines = good;
    lines.insert(lines.begin() + 4, good[3]);
    std::istringstream in(join(lines));
    OcpProblem q;
    std::string error;
    CHECK_FALSE(read_ocp_text(in, q, nullptr, nullptr, &error));
    STRCMP_CONTAINS("line 5: duplicate", error.c_str());
  }
  {  // truncated: no status line
    std::vector<std::string> lines = good;
    lines.pop_back();
    std::istringstream in(join(lines));
    OcpProblem q;
    std::string error;
    CHECK_FALSE(read_ocp_text(in, q, nullptr, nullptr, &error));
    STRCMP_CONTAINS(("line " + std::to_string(good.size()) + ": end of file before the status line").c_str(), error.c_str());
  }
  {  // a block missing
    std::vector<std::string> lines = good;
    lines.erase(lines.begin() + 10);
    std::istringstream in(join(lines));
    OcpProblem q;
    std::string error;
    CHECK_FALSE(read_ocp_text(in, q, nullptr, nullptr, &error));
    STRCMP_CONTAINS("missing block", error.c_str());
  }
}
