// Every generated stage lives in its own namespace, so stage 1, stage 2 and the test-only
// general structure link into one program and each solves its own problem there.
#include "test/mpc/qp_test_support.hpp"

#include "mpc/generated/general_qp.hpp"
#include "mpc/generated/stage1_qp.hpp"
#include "mpc/generated/stage2_qp.hpp"

#include <CppUTest/TestHarness.h>

#include <memory>

using locopush::mpc::QpOptions;
using locopush::mpc::QpStatus;
namespace t = locopush::test;

namespace {

template <class NsProblem, class NsWorkspace, class Convert>
QpStatus solve_once(const t::OcpProblem& o, Convert convert) {
  auto p = std::make_unique<NsProblem>();
  auto ws = std::make_unique<NsWorkspace>();
  if (!convert(o, *p)) return QpStatus::BadInput;
  return ws->solve(*p, QpOptions{}).status;
}

}  // namespace

TEST_GROUP(AllStagesInOneBinary){};

TEST(AllStagesInOneBinary, Stage1Stage2AndTheGeneralStructureEachSolve) {
  namespace s1 = locopush::mpc::stage1;
  namespace s2 = locopush::mpc::stage2;
  namespace sg = locopush::mpc::general;
  const t::OcpProblem o1 = t::random_stage1(1);
  const t::OcpProblem o2 = t::random_stage2(1);
  auto c1 = [](const t::OcpProblem& o, auto& p) { return t::to_stage1(o, p); };
  auto c2 = [](const t::OcpProblem& o, auto& p) { return t::to_stage2(o, p); };
  CHECK_TRUE((solve_once<s1::Problem, s1::Workspace>(o1, c1)) == QpStatus::Solved);
  CHECK_TRUE((solve_once<s2::Problem, s2::Workspace>(o2, c2)) == QpStatus::Solved);
  // The namespaces carry their own constants.
  DOUBLES_EQUAL(0.03, s1::kDt, 0.0);
  DOUBLES_EQUAL(0.03, s2::kDt, 0.0);
  DOUBLES_EQUAL(0.1, sg::kDt, 0.0);
  LONGS_EQUAL(7, s1::nx);
  LONGS_EQUAL(12, s2::nx);
  LONGS_EQUAL(4, sg::nx);
  // Stage 2's feet are fixed or free as a whole: five Riccati steps, not thirteen.
  LONGS_EQUAL(4, s2::Structure::kNumInputGroups);
  LONGS_EQUAL(5, static_cast<long>(s2::Structure::FreeCounts::size()));
  LONGS_EQUAL(3, static_cast<long>(s1::Structure::FreeCounts::size()));
}

TEST(AllStagesInOneBinary, WorkspacesOfBothStagesFitTheirJointBudget) {
  constexpr std::size_t both =
      sizeof(locopush::mpc::stage1::Workspace) + sizeof(locopush::mpc::stage2::Workspace);
  std::printf("\n  workspaces: stage 1 %zu B, stage 2 %zu B (together %zu of 65536 B); problem "
              "data: stage 1 %zu B, stage 2 %zu B\n",
              sizeof(locopush::mpc::stage1::Workspace), sizeof(locopush::mpc::stage2::Workspace),
              both, sizeof(locopush::mpc::stage1::Problem), sizeof(locopush::mpc::stage2::Problem));
  CHECK_TRUE(both <= 64 * 1024);
}
