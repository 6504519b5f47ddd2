// The paper's result, measured in closed loop: the hierarchical MPC follows S1-S4, the
// fixed-contact baseline does not. Outcomes only (no timing): each test runs one whole
// scenario through app::run, the firmware unchanged on the simulated HAL and plant.
#include "test/sim/app/scenario.hpp"

#include <CppUTest/TestHarness.h>

#include <cstdio>

using namespace locopush;

namespace {

app::RunResult run_scenario(app::Scenario s, loop::ControllerKind c, double mu = 0.5) {
  app::RunSpec spec;
  spec.scenario = s;
  spec.controller = c;
  spec.box_mu = mu;
  app::RunResult r = app::run(spec);
  CHECK_TRUE_TEXT(r.ok, r.error.c_str());
  const app::Metrics& m = r.metrics;
  std::printf("\n  %s/%s mu %.1f: success %d, rms pos %.3f m, rms heading %.2f deg, final %.3f m, "
              "contact %d, collision %d, fell %d",
              app::to_string(s), app::controller_name(c), mu, m.success, m.rms_pos_err_m,
              m.rms_heading_err_deg, m.final_dist_m, m.contact_kept, m.collision, m.fell);
  // Whatever the controller does, nothing but valid commands reaches the motors.
  LONGS_EQUAL(0, r.invalid_command_ticks);
  return r;
}

}  // namespace

TEST_GROUP(Scenarios){};

TEST(Scenarios, HierarchicalMpcFollowsTheStraightLine) {
  const app::RunResult r = run_scenario(app::Scenario::Straight, loop::ControllerKind::Hmpc);
  const app::Metrics& m = r.metrics;
  CHECK_TRUE(m.success);
  CHECK_TRUE(m.rms_pos_err_m < 0.03);
  CHECK_TRUE(m.rms_heading_err_deg < 3.0);
  CHECK_TRUE(m.contact_kept);
  CHECK_FALSE(m.fell);
  LONGS_EQUAL(0, m.heap_allocs_after_init);
}

TEST(Scenarios, HierarchicalMpcTracksEverySpeedStepWithinASecond) {
  const app::RunResult r = run_scenario(app::Scenario::SpeedSteps, loop::ControllerKind::Hmpc);
  const app::Metrics& m = r.metrics;
  CHECK_TRUE(m.success);
  CHECK_TRUE(m.speed_steps.size() >= 4);
  CHECK_TRUE(m.steps_all_settled);
  CHECK_TRUE(m.max_settle_s >= 0.0 && m.max_settle_s <= 1.0);
}

TEST(Scenarios, HierarchicalMpcFollowsTheQuarterCircle) {
  const app::RunResult r = run_scenario(app::Scenario::QuarterCircle, loop::ControllerKind::Hmpc);
  const app::Metrics& m = r.metrics;
  CHECK_TRUE(m.success);
  CHECK_TRUE(m.rms_pos_err_m < 0.05);
  CHECK_TRUE(m.contact_kept);
}

TEST(Scenarios, HierarchicalMpcPushesBetweenTheObstaclesWithoutTouchingOne) {
  const app::RunResult r = run_scenario(app::Scenario::Obstacles, loop::ControllerKind::Hmpc);
  const app::Metrics& m = r.metrics;
  CHECK_TRUE(m.success);
  CHECK_FALSE(m.collision);
  CHECK_TRUE(m.arrived);
  // The whole S4 run, tick loop only: not one heap call.
  LONGS_EQUAL(0, m.heap_allocs_after_init);
}

TEST(Scenarios, HierarchicalMpcKeepsALowFrictionBoxOnTheStraightLine) {
  // mu 0.2, the paper's hardware estimate: the box slides on at the slightest push, so a plan
  // whose contact point jumps across the face faster than the trot can carry the head spins it
  // off the head (13 cm RMS and contact lost before stage 1 bounded how fast d may move).
  const app::RunResult r = run_scenario(app::Scenario::Straight, loop::ControllerKind::Hmpc, 0.2);
  const app::Metrics& m = r.metrics;
  CHECK_TRUE(m.success);
  CHECK_TRUE(m.contact_kept);
  CHECK_TRUE(m.rms_pos_err_m < 0.03);
  CHECK_TRUE(m.rms_heading_err_deg < 3.0);
}

TEST(Scenarios, FixedContactLosesTheBoxOnTheStraightLine) {
  const app::RunResult r = run_scenario(app::Scenario::Straight, loop::ControllerKind::FixedContact);
  const app::Metrics& m = r.metrics;
  CHECK_FALSE(m.success);
  // The box turns away from a push at its centre: heading error far beyond the MPC's.
  CHECK_TRUE(m.rms_heading_err_deg > 10.0);
}

TEST(Scenarios, FixedContactLosesTheBoxOnTheQuarterCircle) {
  const app::RunResult r = run_scenario(app::Scenario::QuarterCircle, loop::ControllerKind::FixedContact);
  CHECK_FALSE(r.metrics.success);
}
