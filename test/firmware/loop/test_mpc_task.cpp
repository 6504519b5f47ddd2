// The MPC task as the schedule runs it: stage 1 in the period's first frame, stage 2 sliced
// over the period, its plan released only at the period's end and planned from the state
// predicted over the delay; fallbacks, outcomes for the supervisor, and the hold plan.
#include "firmware/loop/mpc_task.hpp"

#include <CppUTest/TestHarness.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <memory>

#include "alloc_counter.hpp"
#include "firmware/control/stand_up.hpp"
#include "firmware/model/leg_kinematics.hpp"

using namespace locopush;
using loop::Mode;
using Task = loop::MpcTask<control::Stage1Qp, control::Stage2Qp>;

TEST_GROUP(MpcTask) {
  loop::FirmwareCounters counters;
  std::unique_ptr<Task> task = std::make_unique<Task>(counters);
  loop::FirmwareConfig config;
  control::Path path;
  control::GaitScheduler gait;
  estimation::RobotEstimate robot;
  estimation::BoxEstimate box;
  hal::MotorStates joints{};

  void setup() override {
    const control::Waypoint w[2] = {{0.48, 0.0, 0.3}, {4.0, 0.0, 0.0}};
    CHECK(path.set(w, 2) == control::PathStatus::Ok);
    task->configure(config, path);
    CHECK(gait.configure(config.gait) == control::GaitStatus::Ok);
    gait.request(control::GaitType::Stand);
    double q[hal::kNumJoints];
    CHECK_TRUE(control::stand_pose_joints(config.robot.stand_height_m, q));
    for (int j = 0; j < hal::kNumJoints; ++j) joints.joint[j].q = q[j];
    robot.position_m = Eigen::Vector3d(0.0, 0.0, config.robot.stand_height_m);
    robot.position_valid = robot.imu_valid = true;
    box.x_m = 0.5 * config.box.depth_m + config.robot.head_reach_m;
    box.valid = true;
  }
  loop::MpcSnapshot snapshot(Mode m, hal::TimeUs t) {
    const control::HeadOnFace head = control::head_on_rear_face(robot.position_m, robot.R_world_body,
        config.robot.head_reach_m, loop::planar(box), config.box.depth_m, config.box.width_m, 0.05);
    return loop::make_snapshot(m, t, robot, box, control::BoxFace{}, head, joints, 0);
  }
  // One MPC period from tick `t`: stage 1, then stage 2's three slices.
  void period(Mode m, hal::TimeUs t) {
    task->run_stage1(snapshot(m, t), gait);
    for (std::uint32_t f = 0; f < loop::kMpcPeriodTicks; ++f) task->run_stage2(f);
  }
};

TEST(MpcTask, ThePlanIsReleasedOnlyAtTheEndOfThePeriodFromTheStateAtItsStart) {
  task->hold_at({0.0, 0.0, 0.0});
  task->run_stage1(snapshot(Mode::Balance, 5000), gait);
  task->run_stage2(0);
  task->run_stage2(1);
  CHECK_FALSE(task->released().valid);
  task->run_stage2(2);
  CHECK_TRUE(task->released().valid);
  LONGS_EQUAL(5000, task->released().state_time_us);
  CHECK_TRUE(task->released().out.qp.status == mpc::QpStatus::Solved);
  LONGS_EQUAL(1, counters.stage2_solves);
}

TEST(MpcTask, StageTwoPlansFromTheTrunkPredictedOverTheDelay) {
  robot.velocity_mps = Eigen::Vector3d(0.2, -0.1, 0.0);
  robot.omega_world_radps = Eigen::Vector3d(0.0, 0.0, 0.5);
  task->hold_at({0.0, 0.0, 0.0});
  period(Mode::Balance, 0);
  const double delay = loop::kPlanDelayTicks * 1e-3;
  const auto& x0 = task->stage2_mpc().problem().x0;
  using S = control::Stage2Qp::State;
  DOUBLES_EQUAL(0.2 * delay, x0(S::px), 1e-12);
  DOUBLES_EQUAL(-0.1 * delay, x0(S::py), 1e-12);
  DOUBLES_EQUAL(0.5 * delay, x0(S::yaw), 1e-12);
}

TEST(MpcTask, ALoweredPushTakesTheTrunksReferenceDownAtItsRateAndStopsAtTheLowHeight) {
  task->hold_at({0.0, 0.0, 0.0});
  period(Mode::Hold, 0);
  using S = control::Stage2Qp::State;
  DOUBLES_EQUAL(config.robot.stand_height_m, task->released().out.reference[1](S::pz), 1e-12);
  task->lower_push();
  const double per_period = Task::kTrunkLowerRate_mps * loop::kMpcPeriodTicks * loop::kTickUs * 1e-6;
  const double drop = config.robot.stand_height_m - config.robot.low_push_height_m;
  CHECK_TRUE(drop > 0.04);
  for (int i = 1; i <= 10; ++i) {
    period(Mode::Hold, 3000 * i);
    DOUBLES_EQUAL(config.robot.stand_height_m - i * per_period, task->trunk_height_m(), 1e-12);
    DOUBLES_EQUAL(task->trunk_height_m(), task->released().out.reference[1](S::pz), 1e-12);
  }
  const int periods = static_cast<int>(std::ceil(drop / per_period));
  for (int i = 11; i <= periods + 5; ++i) period(Mode::Hold, 3000 * i);
  DOUBLES_EQUAL(config.robot.low_push_height_m, task->trunk_height_m(), 1e-12);
  DOUBLES_EQUAL(config.robot.low_push_height_m, task->released().out.reference[Task::N](S::pz), 1e-12);
}

TEST(MpcTask, APushPeriodPlansTheBoxWithStageOneAndReportsAFreshPlan) {
  task->restart_reference(loop::planar(box));
  period(Mode::Push, 0);
  CHECK_TRUE(task->stage1_ran());
  LONGS_EQUAL(1, counters.stage1_solves);
  const loop::PlanOutcome o = task->take_outcome();
  CHECK_TRUE(o.ok);
  CHECK_FALSE(o.failed);
  // Read once.
  CHECK_FALSE(task->take_outcome().ok);
  // Stage 1 also planned from the box predicted over the delay (here at rest: unchanged).
  DOUBLES_EQUAL(box.x_m, task->stage1_optimizer().problem().x0(control::Stage1Qp::State::px), 1e-12);
}

TEST(MpcTask, AFailedPlanShiftsTheLastOneAndIsReported) {
  task->restart_reference(loop::planar(box));
  period(Mode::Push, 0);
  task->take_outcome();
  const control::BoxPlanForRobot<Task::N> before = task->box_plan();
  task->inject_failures(1);
  period(Mode::Push, 3000);
  const loop::PlanOutcome o = task->take_outcome();
  CHECK_TRUE(o.failed);
  CHECK_FALSE(o.ok);
  LONGS_EQUAL(1, counters.stage1_failures);
  LONGS_EQUAL(1, counters.plan_fallbacks);
  CHECK_TRUE(task->box_plan().box[0].x_m > before.box[0].x_m);  // moved on along the push
}

TEST(MpcTask, AtTheCapPathStageTwoRunsItsSlicesToTheCapAndReleasesNothing) {
  task->hold_at({0.0, 0.0, 0.0});
  period(Mode::Balance, 0);  // a good plan first
  const hal::TimeUs first = task->released().state_time_us;
  task->force_cap_path(true);
  period(Mode::Balance, 3000);
  LONGS_EQUAL(1, counters.stage2_failures);  // IterationCap is not a plan
  LONGS_EQUAL(first, task->released().state_time_us);  // the last good one stays
  CHECK_TRUE(task->take_outcome().failed);
}

TEST(MpcTask, ARunOfPeriodsAllocatesNothing) {
  task->restart_reference(loop::planar(box));
  period(Mode::Push, 0);
  locopush::testing::HeapWindow window;
  for (int i = 1; i < 50; ++i) period(i % 10 == 0 ? Mode::Hold : Mode::Push, 3000 * i);
  UNSIGNED_LONGS_EQUAL(0, window.counts().allocations());
}

TEST(MpcTask, ThePushOnTheBoxIsTheStanceFeetsMeasuredForcesLessTheTrunksInertia) {
  // All four feet in stance, each receiving a known ground force (world), the motors reporting
  // the torques that transmit it, the trunk turned 0.7 rad and accelerating: the head pushes the
  // box with the sum of the ground forces less m a (horizontal).
  const Eigen::Vector3d grf[4] = {{12.0, -3.0, 30.0}, {9.0, 2.0, 28.0}, {4.0, -1.0, 31.0}, {6.0, 1.5, 29.0}};
  const double yaw = 0.7;
  robot.R_world_body = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  robot.accel_world_mps2 = Eigen::Vector3d(0.5, -0.25, 0.3);
  for (int leg = 0; leg < 4; ++leg) {
    hal::JointState* j = &joints.joint[3 * leg];
    const Eigen::Vector3d q(j[0].q, j[1].q, j[2].q);
    const Eigen::Vector3d tau = model::stance_torque_from_grf(static_cast<model::Leg>(leg), q,
                                                              robot.R_world_body.transpose() * grf[leg]);
    for (int k = 0; k < 3; ++k) j[k].tau = tau(k);
  }
  for (int t = 0; t < 400; ++t) gait.advance(1e-3);  // the stand has settled: all feet down
  bool valid = false;
  const double m = config.robot.mass_kg;
  const Eigen::Vector2d f = loop::push_force_on_box(joints, gait, robot, m, valid);
  CHECK_TRUE(valid);
  DOUBLES_EQUAL(12.0 + 9.0 + 4.0 + 6.0 - m * 0.5, f.x(), 1e-9);
  DOUBLES_EQUAL(-3.0 + 2.0 - 1.0 + 1.5 + m * 0.25, f.y(), 1e-9);

  // A torque reading that is not finite: no force.
  joints.joint[4].tau = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector2d g = loop::push_force_on_box(joints, gait, robot, m, valid);
  CHECK_FALSE(valid);
  DOUBLES_EQUAL(0.0, g.norm(), 0.0);
  // A straight leg (a singular Jacobian): no force either.
  joints.joint[4].tau = 0.0;
  joints.joint[5].q = 0.0;
  joints.joint[4].q = 0.0;
  loop::push_force_on_box(joints, gait, robot, m, valid);
  CHECK_FALSE(valid);
}
