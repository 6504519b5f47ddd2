// The whole firmware in closed loop with the plant, through the simulated HAL: start-up,
// fault reactions and the heap. (Pushing performance is measured by the scenario runs, not
// asserted here.)
#include "test/sim/closed_loop.hpp"

#include "alloc_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>
#include <memory>

using namespace locopush;
using loop::Fault;
using loop::Mode;

namespace {

constexpr hal::TimeUs kSecond = 1000000;

// A straight path ahead of the box; `gap_m` between the head and the box at the start.
sim::ClosedLoopConfig straight_config(double gap_m, double speed_mps) {
  sim::ClosedLoopConfig c;
  c.plant.initial.box_gap_m = gap_m;
  const double box_x = 0.25 + 0.03 + gap_m + 0.2;  // head offset + radius + gap + half depth
  const control::Waypoint w[2] = {{box_x, 0.0, speed_mps}, {box_x + 5.0, 0.0, 0.0}};
  c.path.set(w, 2);
  // Real CPU time is measured on a shared machine: overruns must not decide these outcomes.
  c.firmware.supervisor.overrun_limit = 64;
  c.firmware.supervisor.overrun_window_ticks = 1;
  return c;
}

void drain(sim::ClosedLoop& loop) {
  loop::LogRow row;
  while (loop.firmware().log().pop(row)) {
  }
}

void advance(sim::ClosedLoop& loop, hal::TimeUs until) {
  while (loop.now_us() < until) {
    loop.tick();
    if (loop.firmware().ticks() % 256 == 0) drain(loop);
  }
}

}  // namespace

TEST_GROUP(ClosedLoop) {
  std::unique_ptr<sim::ClosedLoop> loop;
  void start(const sim::ClosedLoopConfig& c) {
    loop = std::make_unique<sim::ClosedLoop>(c);
    CHECK_TRUE(loop->config_error() == nullptr);
  }
};

TEST(ClosedLoop, StandsUpAndBalancesAfterTheSensorsReport) {
  start(straight_config(1.0, 0.0));
  advance(*loop, 100000);
  CHECK(loop->firmware().mode() == Mode::StandUp);
  advance(*loop, 1900000);
  CHECK(loop->firmware().mode() == Mode::Balance);
  const auto& t = loop->plant().truth();
  DOUBLES_EQUAL(0.30, t.trunk.position_w.z(), 0.02);
  CHECK_FALSE(t.fell);
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoop, WalksToAFarBoxAndStartsPushingWhenTheHeadTouches) {
  start(straight_config(0.5, 0.0));
  advance(*loop, 2100000);
  CHECK(loop->firmware().mode() == Mode::Approach);
  bool pushed = false;
  while (loop->now_us() < 7 * kSecond && !pushed) {
    advance(*loop, loop->now_us() + 10000);
    pushed = loop->firmware().mode() == Mode::Push;
  }
  CHECK_TRUE(pushed);
  CHECK_TRUE(loop->plant().truth().head.active || loop->firmware().head_on_face());
  CHECK_FALSE(loop->plant().truth().fell);
}

TEST(ClosedLoop, MocapBlackoutHoldsThenResumes) {
  sim::ClosedLoopConfig c = straight_config(1.0, 0.0);
  c.plant.mocap.blackout_from_us = 3 * kSecond;
  c.plant.mocap.blackout_until_us = 3 * kSecond + 200000;
  start(c);
  advance(*loop, 3 * kSecond);
  CHECK(loop->firmware().mode() == Mode::Approach);
  advance(*loop, 3 * kSecond + 150000);
  CHECK(loop->firmware().mode() == Mode::Hold);
  CHECK_EQUAL(1u, loop->firmware().supervisor().fault_count(Fault::MocapStale));
  CHECK_TRUE(loop->all_commands_valid());
  // Samples come back at 3.2 s (+ latency); 100 ms of healthy mocap later the walk resumes.
  advance(*loop, 3 * kSecond + 450000);
  CHECK(loop->firmware().mode() == Mode::Approach || loop->firmware().mode() == Mode::Push);
  CHECK_FALSE(loop->plant().truth().fell);
}

TEST(ClosedLoop, ANaNInTheImuIsRejectedAndCounted) {
  sim::ClosedLoopConfig c = straight_config(1.0, 0.0);
  c.plant.imu.nan_at_us = 2500000;
  start(c);
  advance(*loop, 3 * kSecond);
  CHECK_EQUAL(1u, loop->firmware().counters().imu_rejected);
  CHECK(loop->firmware().mode() != Mode::Damping);
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoop, MissingMotorRepliesForMoreThanTwoMillisecondsDamp) {
  start(straight_config(1.0, 0.0));
  advance(*loop, 2 * kSecond);
  CHECK(loop->firmware().mode() == Mode::Balance || loop->firmware().mode() == Mode::Approach);
  loop->bus().drop_replies(7, loop->now_us() + 10000);  // the RR thigh goes silent
  advance(*loop, loop->now_us() + 2000);
  CHECK(loop->firmware().mode() != Mode::Damping);  // 2 ms is still within the limit
  advance(*loop, loop->now_us() + 3000);
  CHECK(loop->firmware().mode() == Mode::Damping);
  CHECK_EQUAL(1u, loop->firmware().supervisor().fault_count(Fault::MotorTimeout));
  CHECK_TRUE(loop->all_commands_valid());
  for (const hal::JointCommand& j : loop->firmware().commands().joint) {
    DOUBLES_EQUAL(0.0, j.kp, 0.0);
    DOUBLES_EQUAL(0.0, j.tau_ff, 0.0);
  }
}

TEST(ClosedLoop, AnImuStallDamps) {
  sim::ClosedLoopConfig c = straight_config(1.0, 0.0);
  c.plant.imu.stall_from_us = 2500000;
  c.plant.imu.stall_until_us = 2600000;
  start(c);
  advance(*loop, 2500000 + 5000);
  CHECK(loop->firmware().mode() != Mode::Damping);  // 5 ms without a sample is tolerated
  advance(*loop, 2500000 + 8000);
  CHECK(loop->firmware().mode() == Mode::Damping);
  CHECK_EQUAL(1u, loop->firmware().supervisor().fault_count(Fault::ImuStale));
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoop, ANaNMotorReplyIsRejectedAndTheLastGoodOneKept) {
  start(straight_config(1.0, 0.0));
  advance(*loop, 2 * kSecond);
  loop->bus().corrupt_next_reply(5);
  advance(*loop, loop->now_us() + 1000);
  CHECK_EQUAL(1u, loop->firmware().counters().motor_states_rejected);
  advance(*loop, loop->now_us() + 100000);
  CHECK(loop->firmware().mode() != Mode::Damping);  // the next replies are good again
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoop, BusOffDamps) {
  start(straight_config(1.0, 0.0));
  advance(*loop, 2 * kSecond);
  loop->bus().set_bus_off(true);
  advance(*loop, loop->now_us() + 5000);
  CHECK(loop->firmware().mode() == Mode::Damping);
  CHECK_EQUAL(1u, loop->firmware().supervisor().fault_count(Fault::BusOff));
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoop, AMotorErrorFlagDamps) {
  start(straight_config(1.0, 0.0));
  advance(*loop, 2 * kSecond);
  loop->bus().set_motor_fault(4, true);
  advance(*loop, loop->now_us() + 5000);
  CHECK(loop->firmware().mode() == Mode::Damping);
  CHECK_EQUAL(1u, loop->firmware().supervisor().fault_count(Fault::MotorFault));
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoop, ForcedSolverFailuresFallBackThreeTimesThenHold) {
  start(straight_config(0.0, 0.2));
  advance(*loop, 2100000);
  CHECK(loop->firmware().mode() == Mode::Push);
  loop->firmware().inject_solver_failures(3);
  advance(*loop, loop->now_us() + 30000);
  CHECK(loop->firmware().mode() == Mode::Push);  // three shifted plans are allowed
  CHECK_EQUAL(3u, loop->firmware().counters().plan_fallbacks);
  loop->firmware().inject_solver_failures(4);
  advance(*loop, loop->now_us() + 30000);
  CHECK(loop->firmware().mode() == Mode::Hold);
  CHECK_EQUAL(1u, loop->firmware().supervisor().fault_count(Fault::SolverFailed));
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoop, TenThousandTicksOfTheWholeStackAllocateNothing) {
  start(straight_config(0.3, 0.2));
  advance(*loop, 1000000);  // initialisation and the first solves
  locopush::testing::HeapWindow window;
  advance(*loop, 11 * kSecond);  // 10,000 ticks: stand-up, balance, approach, push
  const auto counts = window.counts();
  UNSIGNED_LONGS_EQUAL(0, counts.allocations());
  CHECK_TRUE(loop->firmware().stats(loop::TaskId::Stage2).runs > 3000);
}

TEST(ClosedLoop, IsolatedStageTwoFailuresOnTheWayToTheBoxDoNotAddUpToAHold) {
  // One failed stage-2 solve every 90 ms while walking to a box 1 m away: each is followed by
  // good solves, so none of them is the fourth failure in a row that SPEC's "at most 3" means.
  // Only stage 2 runs while approaching, so only its successes can end a run of failures there.
  start(straight_config(1.0, 0.0));
  advance(*loop, 2100000);
  CHECK(loop->firmware().mode() == Mode::Approach);
  std::uint32_t failed_while_approaching = 0;
  while (loop->now_us() < 12 * kSecond && loop->firmware().mode() == Mode::Approach) {
    const std::uint32_t before = loop->firmware().counters().stage2_failures;
    loop->firmware().force_solver_iteration_cap(true);
    advance(*loop, loop->now_us() + 3000);  // one stage-2 solve at its cap
    loop->firmware().force_solver_iteration_cap(false);
    if (loop->firmware().mode() == Mode::Approach) {
      failed_while_approaching += loop->firmware().counters().stage2_failures - before;
    }
    advance(*loop, loop->now_us() + 87000);
    CHECK(loop->firmware().mode() != Mode::Hold);
  }
  STRCMP_EQUAL("push", loop::to_string(loop->firmware().mode()));
  // More isolated failures than the limit allows in a row, all of them on the walk.
  CHECK_TRUE(failed_while_approaching > static_cast<std::uint32_t>(loop::SupervisorParams{}.max_plan_fallbacks));
  CHECK_EQUAL(0u, loop->firmware().supervisor().fault_count(Fault::SolverFailed));
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoop, TheLowerPushAfterATipNeedsAHeightToLowerTo) {
  // Both knobs must allow it: the supervisor's lower_push_after_tip and a low_push_height_m.
  const struct {
    bool allowed;
    double height_m;
    bool lowers;
  } cases[] = {{true, 0.25, true}, {true, 0.0, false}, {false, 0.25, false}};
  for (const auto& k : cases) {
    sim::ClosedLoopConfig c = straight_config(0.0, 0.3);
    c.firmware.supervisor.lower_push_after_tip = k.allowed;
    c.firmware.robot.low_push_height_m = k.height_m;
    sim::ClosedLoop l(c);
    CHECK_TRUE(l.config_error() == nullptr);
    CHECK_EQUAL(k.lowers, l.firmware().supervisor().params().lower_push_after_tip);
  }
}

TEST(ClosedLoop, ANegativeOrNonFiniteOffsetRateIsRefusedAtConfiguration) {
  for (double rate : {-0.1, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    sim::ClosedLoopConfig c = straight_config(0.0, 0.3);
    c.firmware.stage1.d_rate_max_mps = rate;
    sim::ClosedLoop l(c);
    CHECK_TRUE(l.config_error() != nullptr);
  }
  sim::ClosedLoopConfig c = straight_config(0.0, 0.3);
  c.firmware.stage1.d_rate_max_mps = 0.0;  // off is allowed
  sim::ClosedLoop l(c);
  CHECK_TRUE(l.config_error() == nullptr);
}
