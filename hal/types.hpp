// The plain frames that cross the hardware abstraction layer. Everything the firmware reads
// from the robot, and everything it writes to it, is one of these. No I/O here.
//
// Frames and units: joint angles [rad], rates [rad/s], torques [N·m]; positions [m];
// the firmware's world frame is x forward at start, y left, z up (the mocap backend converts
// from NED). Time stamps are microseconds of the HAL clock (monotonic, starts near 0).
#pragma once

#include <cstdint>

namespace locopush::hal {

using TimeUs = std::int64_t;  ///< monotonic microseconds

constexpr int kNumLegs = 4;
constexpr int kJointsPerLeg = 3;
constexpr int kNumJoints = kNumLegs * kJointsPerLeg;  ///< FR, FL, RR, RL x (hip, thigh, calf)

/// One actuator set point, the fields of the Mini-Cheetah command frame:
/// tau = kp (q - q_meas) + kd (dq - dq_meas) + tau_ff, evaluated in the motor driver.
struct JointCommand {
  double q = 0.0;       ///< position set point [rad]
  double dq = 0.0;      ///< velocity set point [rad/s]
  double kp = 0.0;      ///< position gain [N·m/rad]
  double kd = 0.0;      ///< velocity gain [N·m·s/rad]
  double tau_ff = 0.0;  ///< feed-forward torque [N·m]
};

struct MotorCommands {
  JointCommand joint[kNumJoints];
};

/// What one actuator reported, with the time its reply arrived.
struct JointState {
  double q = 0.0;    ///< [rad]
  double dq = 0.0;   ///< [rad/s]
  double tau = 0.0;  ///< measured torque (or scaled current) [N·m]
  TimeUs stamp_us = -1;  ///< arrival time of the last reply; -1 = never
  bool fault = false;    ///< the actuator flagged an error
};

struct MotorStates {
  JointState joint[kNumJoints];
};

/// One IMU sample in the trunk frame.
struct ImuSample {
  double quat_wxyz[4] = {1.0, 0.0, 0.0, 0.0};  ///< orientation, body to world
  double gyro[3] = {0.0, 0.0, 0.0};            ///< angular rate, body frame [rad/s]
  double accel[3] = {0.0, 0.0, 0.0};           ///< specific force, body frame [m/s^2]
  TimeUs stamp_us = -1;
};

enum class MocapBody : std::uint8_t { Robot = 0, Box = 1 };
constexpr int kNumMocapBodies = 2;

/// One motion-capture pose, already in the firmware's world frame.
struct MocapPose {
  MocapBody body = MocapBody::Robot;
  double position[3] = {0.0, 0.0, 0.0};        ///< [m]
  double quat_wxyz[4] = {1.0, 0.0, 0.0, 0.0};  ///< body to world
  TimeUs sample_time_us = -1;  ///< when the mocap system took the sample (sender's clock mapped to ours)
  TimeUs arrival_us = -1;      ///< when the frame was accepted
};

}  // namespace locopush::hal
