#include "hal/interfaces.hpp"

#include <CppUTest/TestHarness.h>

#include <limits>

using namespace locopush::hal;

TEST_GROUP(MotorCommandCheck) {
  JointLimits limits = a1_joint_limits();
  JointCommand stand;  // a plausible thigh command
  void setup() override {
    stand.q = 0.8;
    stand.dq = 0.0;
    stand.kp = 40.0;
    stand.kd = 1.0;
    stand.tau_ff = 2.0;
  }
};

TEST(MotorCommandCheck, AcceptsAPlausibleThighCommand) {
  CHECK_TRUE(command_is_valid(stand, limits, 1));
}

TEST(MotorCommandCheck, RejectsNonFiniteFields) {
  double* fields[] = {&stand.q, &stand.dq, &stand.kp, &stand.kd, &stand.tau_ff};
  for (double* f : fields) {
    const double saved = *f;
    *f = std::numeric_limits<double>::quiet_NaN();
    CHECK_FALSE(command_is_valid(stand, limits, 1));
    *f = std::numeric_limits<double>::infinity();
    CHECK_FALSE(command_is_valid(stand, limits, 1));
    *f = saved;
  }
  CHECK_TRUE(command_is_valid(stand, limits, 1));
}

TEST(MotorCommandCheck, RejectsAPositionOutsideTheJointRange) {
  stand.q = 0.8;
  CHECK_FALSE(command_is_valid(stand, limits, 2));  // a calf must be bent backward (q < 0)
  stand.q = -1.5;
  CHECK_TRUE(command_is_valid(stand, limits, 2));
  stand.q = 0.9;
  CHECK_FALSE(command_is_valid(stand, limits, 0));  // hip abduction limit is 0.8029 rad
}

TEST(MotorCommandCheck, AcceptsPositionsAtTheEndsOfTheA1Ranges) {
  // The URDF's ranges in degrees; a command clamped to a range end is still a command.
  const double pi = 3.14159265358979323846;
  const double ends[3][2] = {{-46.0, 46.0}, {-60.0, 240.0}, {-154.5, -52.5}};
  stand.kp = 0.0;
  for (int j = 0; j < kNumJoints; ++j) {
    for (double deg : ends[j % 3]) {
      stand.q = deg * (pi / 180.0);
      CHECK_TRUE(command_is_valid(stand, limits, j));
    }
    stand.q = ends[j % 3][0] * (pi / 180.0) - 1e-6;
    CHECK_FALSE(command_is_valid(stand, limits, j));
    stand.q = ends[j % 3][1] * (pi / 180.0) + 1e-6;
    CHECK_FALSE(command_is_valid(stand, limits, j));
  }
}

TEST(MotorCommandCheck, RejectsNegativeGainsAndExcessTorque) {
  stand.kp = -1.0;
  CHECK_FALSE(command_is_valid(stand, limits, 1));
  stand.kp = 40.0;
  stand.tau_ff = 40.0;
  CHECK_FALSE(command_is_valid(stand, limits, 1));
}

TEST(MotorCommandCheck, ChecksAllTwelveJointsOfASet) {
  MotorCommands set;
  for (int j = 0; j < kNumJoints; ++j) {
    set.joint[j].q = (j % 3 == 2) ? -1.6 : 0.0;
  }
  CHECK_TRUE(commands_are_valid(set, limits));
  set.joint[11].tau_ff = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(commands_are_valid(set, limits));
}
