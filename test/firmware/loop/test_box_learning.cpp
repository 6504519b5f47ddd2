// The glue between the loop and the box-parameter estimator: it learns from a central push of
// a sliding box, and not from a push at the face's edge or of a box that spins.
#include "firmware/loop/box_learning.hpp"

#include <CppUTest/TestHarness.h>

#include <limits>

#include "firmware/control/stand_up.hpp"
#include "firmware/model/leg_kinematics.hpp"

using namespace locopush;

TEST_GROUP(BoxLearning) {
  loop::BoxLearning learning;
  control::GaitScheduler gait;
  estimation::RobotEstimate robot;
  estimation::BoxEstimate box;
  control::HeadOnFace head;
  hal::MotorStates joints{};
  control::BoxParams told;

  void setup() override {
    CHECK_TRUE(learning.configure(loop::BoxLearningParams{}, told, 0.003));
    CHECK(gait.configure(control::GaitParams{}) == control::GaitStatus::Ok);
    gait.request(control::GaitType::Stand);
    for (int t = 0; t < 400; ++t) gait.advance(1e-3);
    double q[hal::kNumJoints];
    CHECK_TRUE(control::stand_pose_joints(0.3, q));
    // Each foot receives a quarter of the steady push backwards: the head pushes with 24.5 N
    // along +x, what mu m g is for the told box (5 kg, 0.5).
    const Eigen::Vector3d grf(0.25 * 0.5 * 5.0 * 9.81, 0.0, 30.0);
    for (int leg = 0; leg < 4; ++leg) {
      hal::JointState* j = &joints.joint[3 * leg];
      for (int k = 0; k < 3; ++k) j[k].q = q[3 * leg + k];
      const Eigen::Vector3d tau = model::stance_torque_from_grf(static_cast<model::Leg>(leg),
                                                                Eigen::Vector3d(q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]), grf);
      for (int k = 0; k < 3; ++k) j[k].tau = tau(k);
    }
    robot.imu_valid = true;
    head.known = head.on_face = true;
  }
  // Two seconds of pushing a box sliding at 0.2 m/s along x, mocap every 10 ms, 10 ms late.
  void push(double across_m, double yaw_rate_radps) {
    head.across_m = across_m;
    box.yaw_rate_radps = yaw_rate_radps;
    for (std::uint32_t tick = 0; tick < 2000; ++tick) {
      const hal::TimeUs now = 1000000 + 1000 * static_cast<hal::TimeUs>(tick);
      if (tick % 10 == 0 && tick >= 10) {
        hal::MocapPose pose;
        pose.body = hal::MocapBody::Box;
        pose.sample_time_us = now - 10000;
        pose.arrival_us = now;
        pose.position[0] = 0.2 * static_cast<double>(pose.sample_time_us) * 1e-6;
        learning.on_box_sample(pose, false);
      }
      learning.on_tick(now, true, joints, gait, robot, box, head, told.d_max_m(), 12.0);
    }
  }
};

TEST(BoxLearning, ACentralPushOfASlidingBoxIsData) {
  push(0.0, 0.0);
  DOUBLES_EQUAL(0.25 * 4 * 0.5 * 5.0 * 9.81, learning.push_force_N().x(), 1e-6);
  CHECK_TRUE(learning.counters().updates > 100);
}

TEST(BoxLearning, APushAtTheFacesEdgeIsNot) {
  push(0.9 * told.d_max_m(), 0.0);
  LONGS_EQUAL(0, learning.counters().updates);
  CHECK_TRUE(learning.counters().skipped_no_contact > 0);
}

TEST(BoxLearning, NorIsAPushThatSpinsTheBox) {
  push(0.0, 0.8);
  LONGS_EQUAL(0, learning.counters().updates);
  DOUBLES_EQUAL(5.0, learning.estimate().mass_kg, 1e-12);  // the prior, untouched
}

TEST(BoxLearning, ABalanceModelThatIsNotARobotIsRefused) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  loop::BoxLearningParams p;
  p.balance = loop::BalanceModel::a1();
  CHECK_TRUE(learning.configure(p, told, 0.003));
  loop::BoxLearningParams bad = p;
  bad.balance.robot_mass_kg = -1.0;
  CHECK_FALSE(learning.configure(bad, told, 0.003));
  bad = p;
  bad.balance.robot_mass_kg = nan;
  CHECK_FALSE(learning.configure(bad, told, 0.003));
  bad = p;
  bad.balance.joint_friction_Nm = -0.2;
  CHECK_FALSE(learning.configure(bad, told, 0.003));
  bad = p;
  bad.balance.friction_rate_radps = 0.0;
  CHECK_FALSE(learning.configure(bad, told, 0.003));
  bad = p;
  bad.balance.observer_gain_per_s = 2000.0;  // K dt = 2 at 1 ms
  CHECK_FALSE(learning.configure(bad, told, 0.003));
}
