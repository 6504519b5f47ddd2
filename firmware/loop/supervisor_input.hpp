// The supervisor's input for one tick, gathered from what the tick's tasks produced: the
// estimates, the joints' health, the push observation, the released plan's outcome, and the
// executive's own flags (HAL statuses, overruns, refused or non-finite commands). Every fault
// source docs/faults.md lists reaches the supervisor through exactly one field here.
#pragma once

#include "firmware/estimation/estimator.hpp"
#include "firmware/loop/mpc_task.hpp"
#include "firmware/loop/supervisor.hpp"
#include "hal/interfaces.hpp"

namespace locopush::loop {

/// What the executive itself saw: the HAL's statuses of this tick's reads, and what went wrong
/// in its own rows (a leg-control or write flag is last tick's when safety runs: those rows
/// run after it).
struct ExecutiveFlags {
  hal::Status imu_status = hal::Status::Ok;
  hal::Status bus_status = hal::Status::Ok;  ///< the motor bus's receive
  bool overrun = false;                      ///< a row overran its budget (this tick's rows so far, or last tick's)
  bool output_nonfinite = false;             ///< the last command set had a non-finite value (damped instead)
  bool command_refused = false;              ///< the bus refused the last command set (not WouldBlock)
  bool leg_control_failed = false;           ///< leg control reported bad input last tick
  bool stop_requested = false;
};

/// The supervisor's input. An IMU that the HAL reports as a device error is invalid whatever
/// its last estimate; the box stands upright only when its estimate is valid and leans within
/// kBoxUpright_rad.
SupervisorInput supervisor_input(hal::TimeUs now_us, const estimation::RobotEstimate& robot,
                                 const estimation::BoxEstimate& box, const JointHealth& joints, double tilt_rad,
                                 const PushObservation& push, const PlanOutcome& plan, const ExecutiveFlags& flags);

}  // namespace locopush::loop
