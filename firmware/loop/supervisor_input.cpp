#include "firmware/loop/supervisor_input.hpp"

namespace locopush::loop {

SupervisorInput supervisor_input(hal::TimeUs now_us, const estimation::RobotEstimate& robot,
                                 const estimation::BoxEstimate& box, const JointHealth& joints, double tilt_rad,
                                 const PushObservation& push, const PlanOutcome& plan, const ExecutiveFlags& flags) {
  SupervisorInput in;
  in.now_us = now_us;
  in.imu_valid = robot.imu_valid && flags.imu_status != hal::Status::DeviceError;
  in.imu_age_us = robot.imu_age_us;
  in.robot_mocap_valid = robot.position_valid;
  in.box_mocap_valid = box.valid;
  in.mocap_stale = robot.mocap_stale || box.stale;
  in.motors_all_replied = joints.all_replied;
  in.oldest_motor_reply_us = joints.oldest_reply_us;
  in.motor_fault = joints.fault;
  in.joints_within_limits = joints.within_limits;
  in.bus_error = flags.bus_status == hal::Status::DeviceError;
  in.tilt_rad = tilt_rad;
  in.head_on_face = push.head.on_face;
  in.aligned = push.aligned;
  in.contact_lost_now = push.verdict.contact != ContactLoss::None;
  in.stalled = push.verdict.stalled;
  in.push_unsafe = push.verdict.unsafe;
  in.box_tipping = push.verdict.box_tipping;
  in.box_upright = box.valid && box.tilt_rad <= kBoxUpright_rad;
  in.plan_failed = plan.failed;
  in.plan_ok = plan.ok;
  in.overrun = flags.overrun;
  in.output_nonfinite = flags.output_nonfinite;
  in.command_refused = flags.command_refused;
  in.leg_control_failed = flags.leg_control_failed;
  in.path_done = push.path_done;
  in.stop_requested = flags.stop_requested;
  return in;
}

}  // namespace locopush::loop
