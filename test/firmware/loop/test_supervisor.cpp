#include "firmware/loop/config.hpp"
#include "firmware/loop/log_ring.hpp"
#include "firmware/loop/schedule.hpp"
#include "firmware/loop/supervisor.hpp"
#include "firmware/loop/supervisor_input.hpp"

#include <CppUTest/TestHarness.h>

#include <limits>

using namespace locopush::loop;
using locopush::hal::TimeUs;

namespace {

// Every sensor healthy, the head on the box: the inputs of a robot that may push.
SupervisorInput healthy(TimeUs now) {
  SupervisorInput in;
  in.now_us = now;
  in.imu_valid = true;
  in.imu_age_us = 0;
  in.robot_mocap_valid = true;
  in.box_mocap_valid = true;
  in.mocap_stale = false;
  in.motors_all_replied = true;
  in.oldest_motor_reply_us = 0;
  in.head_on_face = true;
  in.plan_ok = true;
  return in;
}

}  // namespace

TEST_GROUP(Supervisor) {
  Supervisor sup;
  TimeUs now = 0;
  Mode step(SupervisorInput in) {
    now += 1000;
    in.now_us = now;
    return sup.update(in);
  }
  Mode run_healthy(TimeUs for_us) {
    const TimeUs end = now + for_us;
    Mode m = sup.mode();
    while (now < end) m = step(healthy(now));
    return m;
  }
  void reach_push() {
    run_healthy(3000000);
    CHECK(sup.mode() == Mode::Push);
  }
};

TEST(Supervisor, WaitsForEverySensorBeforeStandingUp) {
  SupervisorInput in = healthy(0);
  in.box_mocap_valid = false;
  for (int i = 0; i < 100; ++i) step(in);
  CHECK(sup.mode() == Mode::WaitSensors);
  CHECK(step(healthy(0)) == Mode::StandUp);
}

TEST(Supervisor, StandsUpBalancesThenPushes) {
  step(healthy(0));
  step(healthy(0));
  CHECK(sup.mode() == Mode::StandUp);
  run_healthy(sup.params().stand_up_us);
  CHECK(sup.mode() == Mode::Balance);
  run_healthy(sup.params().balance_settle_us + 1000);
  CHECK(sup.mode() == Mode::Push);
}

TEST(Supervisor, StaleMocapHoldsAndResumesAfterAHundredHealthyMilliseconds) {
  reach_push();
  SupervisorInput stale = healthy(0);
  stale.mocap_stale = true;
  CHECK(step(stale) == Mode::Hold);
  for (int i = 0; i < 200; ++i) step(stale);
  CHECK(sup.mode() == Mode::Hold);
  run_healthy(99000);
  CHECK(sup.mode() == Mode::Hold);
  run_healthy(2000);
  CHECK(sup.mode() == Mode::Push);
  CHECK_EQUAL(1u, sup.fault_count(Fault::MocapStale));
}

TEST(Supervisor, AStopDuringAMocapHoldKeepsHoldingWhenTheMocapComesBack) {
  reach_push();
  SupervisorInput stale = healthy(0);
  stale.mocap_stale = true;
  CHECK(step(stale) == Mode::Hold);
  SupervisorInput stop = healthy(0);
  stop.stop_requested = true;
  // Mocap healthy again for 500 ms, but stopping: not one tick back in Push.
  for (int i = 0; i < 500; ++i) CHECK(step(stop) == Mode::Hold);
  CHECK_EQUAL(0u, sup.fault_count(Fault::Stop));
}

TEST(Supervisor, LostContactHoldsThenReapproaches) {
  reach_push();
  SupervisorInput off = healthy(0);
  off.head_on_face = false;
  for (int i = 0; i < 99; ++i) step(off);
  CHECK(sup.mode() == Mode::Push);  // a brief loss is tolerated
  for (int i = 0; i < 2; ++i) step(off);
  CHECK(sup.mode() == Mode::Hold);
  for (int i = 0; i < 301; ++i) step(off);
  CHECK(sup.mode() == Mode::Approach);
  CHECK(step(healthy(0)) == Mode::Push);
}

TEST(Supervisor, ThreeFailedPlansAreToleratedTheFourthHolds) {
  reach_push();
  SupervisorInput fail = healthy(0);
  fail.plan_ok = false;
  fail.plan_failed = true;
  for (int i = 0; i < 3; ++i) CHECK(step(fail) == Mode::Push);
  CHECK_EQUAL(3, sup.plan_fallbacks());
  CHECK(step(fail) == Mode::Hold);
  CHECK_EQUAL(1u, sup.fault_count(Fault::SolverFailed));
}

TEST(Supervisor, ASolvedPlanResetsTheFallbackCount) {
  reach_push();
  SupervisorInput fail = healthy(0);
  fail.plan_ok = false;
  fail.plan_failed = true;
  for (int i = 0; i < 3; ++i) step(fail);
  step(healthy(0));
  for (int i = 0; i < 3; ++i) CHECK(step(fail) == Mode::Push);
}

TEST(Supervisor, RepeatedOverrunsHold) {
  reach_push();
  SupervisorInput late = healthy(0);
  late.overrun = true;
  for (int i = 0; i < sup.params().overrun_limit - 1; ++i) {
    CHECK(step(late) == Mode::Push);
    run_healthy(50000);
  }
  CHECK(step(late) == Mode::Hold);
  CHECK_EQUAL(1u, sup.fault_count(Fault::Overruns));
}

TEST(Supervisor, SparseOverrunsDoNotHold) {
  reach_push();
  SupervisorInput late = healthy(0);
  late.overrun = true;
  for (int i = 0; i < 20; ++i) {
    CHECK(step(late) == Mode::Push);
    run_healthy(400000);  // one every 0.4 s: fewer than 5 per second
  }
}

TEST(Supervisor, HardwareFaultsDampForGood) {
  struct Case {
    Fault fault;
    void (*spoil)(SupervisorInput&);
  };
  const Case cases[] = {
      {Fault::MotorTimeout, [](SupervisorInput& in) { in.oldest_motor_reply_us = 2001; }},
      {Fault::MotorFault, [](SupervisorInput& in) { in.motor_fault = true; }},
      {Fault::BusOff, [](SupervisorInput& in) { in.bus_error = true; }},
      {Fault::ImuStale, [](SupervisorInput& in) { in.imu_age_us = 6000; }},
      {Fault::JointLimit, [](SupervisorInput& in) { in.joints_within_limits = false; }},
      {Fault::Tilt, [](SupervisorInput& in) { in.tilt_rad = 0.55; }},
      {Fault::NonFiniteOutput, [](SupervisorInput& in) { in.output_nonfinite = true; }},
      {Fault::CommandRefused, [](SupervisorInput& in) { in.command_refused = true; }},
      {Fault::LegControl, [](SupervisorInput& in) { in.leg_control_failed = true; }},
  };
  for (const Case& c : cases) {
    sup = Supervisor{};
    now = 0;
    reach_push();
    SupervisorInput bad = healthy(0);
    c.spoil(bad);
    CHECK(step(bad) == Mode::Damping);
    CHECK_EQUAL(1u, sup.fault_count(c.fault));
    CHECK(run_healthy(1000000) == Mode::Damping);  // terminal
  }
}

TEST(Supervisor, MotorRepliesJustInsideTheLimitAreFine) {
  reach_push();
  SupervisorInput in = healthy(0);
  in.oldest_motor_reply_us = 2000;
  in.tilt_rad = 0.5;  // 28.6 degrees
  CHECK(step(in) == Mode::Push);
}

TEST(Supervisor, StopAndPathEndHoldUntilTheOperatorActs) {
  reach_push();
  SupervisorInput done = healthy(0);
  done.path_done = true;
  CHECK(step(done) == Mode::Hold);
  CHECK(run_healthy(2000000) == Mode::Hold);
  CHECK_EQUAL(1u, sup.fault_count(Fault::PathDone));
}

TEST(Supervisor, ABoxTippingUnderThePushHoldsUntilTheOperatorActs) {
  // Without a lower push: pushed again at the head's height it would tip again, so no new
  // approach after the hold's settling time (a lost contact re-approaches after 300 ms), even
  // once the box stands again.
  SupervisorParams p;
  p.lower_push_after_tip = false;
  sup.configure(p);
  reach_push();
  SupervisorInput leaning = healthy(0);
  leaning.box_tipping = true;
  CHECK(step(leaning) == Mode::Hold);
  CHECK(sup.last_fault() == Fault::BoxTips);
  SupervisorInput standing = healthy(0);
  standing.box_upright = true;
  for (int i = 0; i < 2000; ++i) CHECK(step(standing) == Mode::Hold);
  CHECK_EQUAL(1u, sup.fault_count(Fault::BoxTips));
  CHECK_EQUAL(0, sup.recoveries());
  CHECK_FALSE(sup.push_lowered());
}

TEST(Supervisor, ABoxThatTippedIsPushedOnceLowerAfterItStandsAgainThenHeldForTheOperator) {
  reach_push();  // the default parameters lower the push
  CHECK_FALSE(sup.push_lowered());
  SupervisorInput leaning = healthy(0);
  leaning.box_tipping = true;
  CHECK(step(leaning) == Mode::Hold);
  CHECK_TRUE(sup.push_lowered());
  // Still leaning on the floor's edge: no approach, however long the hold.
  for (int i = 0; i < 2000; ++i) CHECK(step(healthy(0)) == Mode::Hold);
  SupervisorInput standing = healthy(0);
  standing.box_upright = true;
  CHECK(step(standing) == Mode::Approach);
  CHECK_EQUAL(1, sup.recoveries());
  CHECK(step(standing) == Mode::Push);  // head on the face, aligned
  // Pushed low it tips again: this hold waits for the operator.
  CHECK(step(leaning) == Mode::Hold);
  for (int i = 0; i < 3000; ++i) CHECK(step(standing) == Mode::Hold);
  CHECK_EQUAL(2u, sup.fault_count(Fault::BoxTips));
  CHECK_EQUAL(1, sup.recoveries());
  CHECK_TRUE(sup.push_lowered());
}

TEST(Supervisor, TheLowerPushWaitsTheBoxsSettlingTimeEvenWhenItStandsAtOnce) {
  SupervisorParams p;
  p.box_settle_us = 800000;
  sup.configure(p);
  reach_push();
  SupervisorInput leaning = healthy(0);
  leaning.box_tipping = true;
  CHECK(step(leaning) == Mode::Hold);
  const TimeUs held_at = now;
  SupervisorInput standing = healthy(0);
  standing.box_upright = true;
  while (step(standing) == Mode::Hold) {
  }
  CHECK(sup.mode() == Mode::Approach);
  CHECK_EQUAL(800000, now - held_at);
}

TEST_GROUP(Schedule){};

TEST(Schedule, EveryMinorFrameFitsSeventyPercentOfItsMillisecond) {
  for (std::uint32_t f = 0; f < kHyperperiodTicks; ++f) {
    CHECK_TRUE(frame_budget_us(f) <= kFrameLimitUs);
    CHECK_TRUE(frame_budget_us(f) <= 7 * kTickUs / 10);
  }
}

TEST(Schedule, StageOneOncePerPeriodAndStageTwoSlicedOverEveryFrameUpToItsCap) {
  int stage1_ticks = 0, stage2_ticks = 0, stage2_iterations = 0;
  for (std::uint32_t t = 0; t < 300; ++t) {
    const bool s1 = runs_in(task_spec(TaskId::Stage1), t);
    const bool s2 = runs_in(task_spec(TaskId::Stage2), t);
    CHECK_EQUAL(t % kMpcPeriodTicks == 0, s1);
    CHECK_TRUE(s2);
    stage1_ticks += s1;
    stage2_ticks += s2;
    if (t < kMpcPeriodTicks) stage2_iterations += kStage2SliceIterations[t];
  }
  LONGS_EQUAL(100, stage1_ticks);
  LONGS_EQUAL(300, stage2_ticks);
  CHECK_TRUE(stage2_iterations >= kStage2Cap);
  for (TaskId id : {TaskId::ReadInputs, TaskId::Estimate, TaskId::LegControl, TaskId::WriteMotors,
                    TaskId::Safety, TaskId::Log}) {
    for (std::uint32_t t = 0; t < 3; ++t) CHECK_TRUE(runs_in(task_spec(id), t));
  }
}

TEST(Schedule, TheOneKilohertzTasksComeFirstAndSafetyDecidesBeforeTheMotorsAreWritten) {
  int index[kTaskCount] = {};
  for (int i = 0; i < kTaskCount; ++i) index[static_cast<int>(kSchedule[i].id)] = i;
  auto at = [&index](TaskId id) { return index[static_cast<int>(id)]; };
  for (TaskId fast : {TaskId::ReadInputs, TaskId::Estimate, TaskId::Safety, TaskId::LegControl,
                      TaskId::WriteMotors, TaskId::Log}) {
    CHECK_TRUE(at(fast) < at(TaskId::Stage1));
    CHECK_TRUE(at(fast) < at(TaskId::Stage2));
  }
  CHECK_TRUE(at(TaskId::Safety) < at(TaskId::LegControl));
  CHECK_TRUE(at(TaskId::LegControl) < at(TaskId::WriteMotors));
  CHECK_TRUE(at(TaskId::Stage1) < at(TaskId::Stage2));
}

TEST(Schedule, EnteringAModeDoesWhatItsTransitionSays) {
  const EntryActions stand = entry_actions(Mode::WaitSensors, Mode::StandUp);
  CHECK_TRUE(stand.capture_stand_start);
  CHECK_FALSE(stand.trot_gait);
  const EntryActions push = entry_actions(Mode::Balance, Mode::Push);
  CHECK_TRUE(push.trot_gait && push.restart_reference && push.reset_stage1);
  CHECK_FALSE(push.hold_here);
  // From the approach into the push the reference goes on where it is.
  const EntryActions resumed = entry_actions(Mode::Approach, Mode::Push);
  CHECK_FALSE(resumed.restart_reference);
  CHECK_TRUE(resumed.reset_stage1);
  const EntryActions hold = entry_actions(Mode::Push, Mode::Hold);
  CHECK_TRUE(hold.hold_here && hold.stand_gait);
  CHECK_FALSE(hold.release_box);
  // A hold for a box that leans on the head lets it go, stepping; one for a lost contact does not.
  const EntryActions release = entry_actions(Mode::Push, Mode::Hold, false, Fault::BoxTips);
  CHECK_TRUE(release.release_box && release.hold_here && release.trot_gait);
  CHECK_FALSE(release.stand_gait);
  CHECK_FALSE(entry_actions(Mode::Push, Mode::Hold, false, Fault::ContactLost).release_box);
  CHECK_FALSE(hold.trot_gait);
  // A hold entered while the trunk still moves keeps trotting in place.
  const EntryActions fast_hold = entry_actions(Mode::Push, Mode::Hold, true);
  CHECK_TRUE(fast_hold.hold_here && fast_hold.trot_gait);
  CHECK_FALSE(fast_hold.stand_gait);
  const EntryActions approach = entry_actions(Mode::Hold, Mode::Approach);
  CHECK_TRUE(approach.restart_reference && approach.trot_gait);
  CHECK_FALSE(approach.reset_stage1);
  const EntryActions none = entry_actions(Mode::Push, Mode::Push);
  CHECK_FALSE(none.hold_here || none.trot_gait || none.restart_reference || none.reset_stage1);
}

TEST_GROUP(LogRing){};

TEST(LogRing, KeepsOrderDropsWhenFullAndCounts) {
  static LogRing<8> ring;
  for (int i = 0; i < 10; ++i) {
    LogRow r;
    r.t_us = i;
    CHECK_EQUAL(i < 8, ring.push(r));
  }
  LONGS_EQUAL(2, ring.dropped());
  LogRow r;
  for (int i = 0; i < 8; ++i) {
    CHECK_TRUE(ring.pop(r));
    LONGS_EQUAL(i, r.t_us);
  }
  CHECK_FALSE(ring.pop(r));
}

TEST_GROUP(ConfigCheck){};

TEST(ConfigCheck, TheFirmwareRefusesAConfigurationItCannotRun) {
  const FirmwareConfig ok;
  CHECK(check(ok, 2) == ConfigStatus::Ok);
  CHECK(check(ok, 1) == ConfigStatus::BadPath);
  FirmwareConfig c = ok;
  c.box.mass_kg = 0.0;
  CHECK(check(c, 2) == ConfigStatus::BadParams);
  c = ok;
  c.box.width_m = 0.1;  // no room on the face for the head
  CHECK(check(c, 2) == ConfigStatus::BadParams);
  c = ok;
  c.stage1.d_rate_max_mps = std::numeric_limits<double>::quiet_NaN();
  CHECK(check(c, 2) == ConfigStatus::BadParams);
  c = ok;
  c.mpc_dt_s = 0.2;  // longer than 0.1 s
  CHECK(check(c, 2) == ConfigStatus::BadParams);
  c.mpc_dt_s = 0.001;  // shorter than the solve period
  CHECK(check(c, 2) == ConfigStatus::BadParams);
  // The lower push: none (0), or below the stand height and within the legs' reach.
  c = ok;
  c.robot.low_push_height_m = 0.0;
  CHECK(check(c, 2) == ConfigStatus::Ok);
  c.robot.low_push_height_m = 0.22;
  CHECK(check(c, 2) == ConfigStatus::Ok);
  c.robot.low_push_height_m = 0.32;  // above the 0.30 m stand
  CHECK(check(c, 2) == ConfigStatus::BadParams);
  c.robot.low_push_height_m = 0.01;  // the legs cannot fold that far
  CHECK(check(c, 2) == ConfigStatus::BadParams);
  c.robot.low_push_height_m = -0.2;
  CHECK(check(c, 2) == ConfigStatus::BadParams);
  c.robot.low_push_height_m = std::numeric_limits<double>::quiet_NaN();
  CHECK(check(c, 2) == ConfigStatus::BadParams);
}

// ---- the supervisor's input, gathered from the tick's data ------------------------------------

namespace {

struct TickData {
  locopush::estimation::RobotEstimate robot{};
  locopush::estimation::BoxEstimate box{};
  JointHealth joints{};
  PushObservation push{};
  PlanOutcome plan{};
  ExecutiveFlags flags{};
  TickData() {
    robot.imu_valid = robot.position_valid = true;
    robot.mocap_stale = false;
    box.valid = true;
    box.stale = false;
    joints.all_replied = true;
    joints.oldest_reply_us = 0;
  }
  SupervisorInput gather() const { return supervisor_input(1000, robot, box, joints, 0.1, push, plan, flags); }
};

}  // namespace

TEST_GROUP(SupervisorInputGathering){};

TEST(SupervisorInputGathering, AnImuTheHalReportsBrokenIsInvalidWhateverItsLastEstimate) {
  TickData d;
  CHECK_TRUE(d.gather().imu_valid);
  d.flags.imu_status = locopush::hal::Status::NoData;  // no new sample this tick: the estimate decides
  CHECK_TRUE(d.gather().imu_valid);
  d.flags.imu_status = locopush::hal::Status::DeviceError;
  CHECK_FALSE(d.gather().imu_valid);
}

TEST(SupervisorInputGathering, OnlyADeviceErrorOfTheMotorBusIsABusError) {
  TickData d;
  for (const auto st : {locopush::hal::Status::Ok, locopush::hal::Status::NoData, locopush::hal::Status::WouldBlock}) {
    d.flags.bus_status = st;
    CHECK_FALSE(d.gather().bus_error);
  }
  d.flags.bus_status = locopush::hal::Status::DeviceError;
  CHECK_TRUE(d.gather().bus_error);
}

TEST(SupervisorInputGathering, EitherBodysStaleMocapIsStaleMocap) {
  TickData d;
  CHECK_FALSE(d.gather().mocap_stale);
  d.box.stale = true;
  CHECK_TRUE(d.gather().mocap_stale);
  d.box.stale = false;
  d.robot.mocap_stale = true;
  CHECK_TRUE(d.gather().mocap_stale);
}

TEST(SupervisorInputGathering, TheBoxStandsUprightOnlyWhenItsEstimateIsValidAndLevel) {
  TickData d;
  d.box.tilt_rad = 0.5 * kBoxUpright_rad;
  CHECK_TRUE(d.gather().box_upright);
  d.box.tilt_rad = 2.0 * kBoxUpright_rad;
  CHECK_FALSE(d.gather().box_upright);
  d.box.tilt_rad = 0.0;
  d.box.valid = false;  // a lost box reads level: it must not count as standing again
  CHECK_FALSE(d.gather().box_upright);
}

TEST(SupervisorInputGathering, EveryKindOfContactLossIsContactLost) {
  TickData d;
  CHECK_FALSE(d.gather().contact_lost_now);
  for (const ContactLoss c : {ContactLoss::Jumped, ContactLoss::TurnedAway, ContactLoss::NotFollowing}) {
    d.push.verdict.contact = c;
    CHECK_TRUE(d.gather().contact_lost_now);
  }
}

TEST(SupervisorInputGathering, TheExecutivesOwnFlagsAndThePlansOutcomeReachTheirFields) {
  TickData d;
  const SupervisorInput quiet = d.gather();
  CHECK_FALSE(quiet.overrun || quiet.output_nonfinite || quiet.command_refused || quiet.leg_control_failed ||
              quiet.stop_requested || quiet.plan_failed || quiet.plan_ok);
  // Each flag alone sets its own field and no other.
  struct Pair {
    bool ExecutiveFlags::*flag;
    bool SupervisorInput::*field;
  };
  const Pair pairs[] = {{&ExecutiveFlags::overrun, &SupervisorInput::overrun},
                        {&ExecutiveFlags::output_nonfinite, &SupervisorInput::output_nonfinite},
                        {&ExecutiveFlags::command_refused, &SupervisorInput::command_refused},
                        {&ExecutiveFlags::leg_control_failed, &SupervisorInput::leg_control_failed},
                        {&ExecutiveFlags::stop_requested, &SupervisorInput::stop_requested}};
  for (const Pair& set : pairs) {
    d.flags = ExecutiveFlags{};
    d.flags.*set.flag = true;
    const SupervisorInput in = d.gather();
    for (const Pair& other : pairs) CHECK_EQUAL(other.field == set.field, in.*other.field);
  }
  d.flags = ExecutiveFlags{};
  d.plan.failed = true;
  CHECK_TRUE(d.gather().plan_failed);
  CHECK_FALSE(d.gather().plan_ok);
  d.plan = PlanOutcome{};
  d.plan.ok = true;
  CHECK_TRUE(d.gather().plan_ok);
  CHECK_FALSE(d.gather().plan_failed);
}

TEST(SupervisorInputGathering, TheJointsHealthAndThePushObservationPassThrough) {
  TickData d;
  d.joints.fault = true;
  d.joints.within_limits = false;
  d.joints.oldest_reply_us = 1234;
  d.push.head.on_face = false;
  d.push.aligned = true;
  d.push.path_done = true;
  d.push.verdict.stalled = true;
  d.push.verdict.box_tipping = true;
  const SupervisorInput in = d.gather();
  CHECK_TRUE(in.motor_fault);
  CHECK_FALSE(in.joints_within_limits);
  LONGS_EQUAL(1234, in.oldest_motor_reply_us);
  CHECK_FALSE(in.head_on_face);
  CHECK_TRUE(in.aligned && in.path_done && in.stalled && in.box_tipping);
  CHECK_FALSE(in.push_unsafe);
  DOUBLES_EQUAL(0.1, in.tilt_rad, 0.0);
  LONGS_EQUAL(1000, in.now_us);
}
