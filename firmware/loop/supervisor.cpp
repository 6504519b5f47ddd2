#include "firmware/loop/supervisor.hpp"

#include "firmware/model/a1_params.hpp"

namespace locopush::loop {

JointHealth joint_health(const hal::MotorStates& joints, hal::TimeUs now_us) {
  JointHealth h;
  h.all_replied = true;
  hal::TimeUs oldest = 0;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const hal::JointState& s = joints.joint[j];
    if (s.stamp_us < 0) {
      h.all_replied = false;
    } else if (now_us - s.stamp_us > oldest) {
      oldest = now_us - s.stamp_us;
    }
    h.fault = h.fault || s.fault;
    const model::JointLimits lim = model::a1::kJointLimits[j % model::kJointsPerLeg];
    if (!(s.q >= lim.min_rad - kJointLimitSlack_rad && s.q <= lim.max_rad + kJointLimitSlack_rad)) {
      h.within_limits = false;
    }
  }
  h.oldest_reply_us = h.all_replied ? oldest : -1;
  return h;
}

const char* to_string(Mode m) {
  switch (m) {
    case Mode::Boot: return "boot";
    case Mode::WaitSensors: return "wait_sensors";
    case Mode::StandUp: return "stand_up";
    case Mode::Balance: return "balance";
    case Mode::Push: return "push";
    case Mode::Hold: return "hold";
    case Mode::Approach: return "approach";
    case Mode::Damping: return "damping";
  }
  return "unknown";
}

const char* to_string(Fault f) {
  switch (f) {
    case Fault::MocapStale: return "mocap_stale";
    case Fault::ContactLost: return "contact_lost";
    case Fault::SolverFailed: return "solver_failed";
    case Fault::Overruns: return "overruns";
    case Fault::MotorTimeout: return "motor_timeout";
    case Fault::MotorFault: return "motor_fault";
    case Fault::BusOff: return "bus_off";
    case Fault::ImuStale: return "imu_stale";
    case Fault::JointLimit: return "joint_limit";
    case Fault::Tilt: return "tilt";
    case Fault::NonFiniteOutput: return "nonfinite_output";
    case Fault::Stop: return "stop";
    case Fault::PathDone: return "path_done";
    case Fault::CommandRefused: return "command_refused";
    case Fault::LegControl: return "leg_control";
    case Fault::Stall: return "stall";
    case Fault::PushUnsafe: return "push_unsafe";
    case Fault::BoxTips: return "box_tips";
  }
  return "unknown";
}

void Supervisor::enter(Mode m, hal::TimeUs now) {
  if (m == mode_) return;
  mode_ = m;
  mode_since_us_ = now;
  if (m == Mode::Push || m == Mode::Approach) plan_fallbacks_ = 0;
  off_face_since_us_ = -1;
}

void Supervisor::fault(Fault f, Mode next, hal::TimeUs now) {
  ++fault_counts_[static_cast<int>(f)];
  last_fault_ = f;
  has_fault_ = true;
  if (next == Mode::Hold) hold_reason_ = f;
  enter(next, now);
}

bool Supervisor::damping_fault(const SupervisorInput& in) {
  if (in.output_nonfinite) return fault(Fault::NonFiniteOutput, Mode::Damping, in.now_us), true;
  if (in.leg_control_failed) return fault(Fault::LegControl, Mode::Damping, in.now_us), true;
  if (!armed_) return false;
  if (in.command_refused) return fault(Fault::CommandRefused, Mode::Damping, in.now_us), true;
  if (in.bus_error) return fault(Fault::BusOff, Mode::Damping, in.now_us), true;
  if (in.motor_fault) return fault(Fault::MotorFault, Mode::Damping, in.now_us), true;
  if (!in.motors_all_replied || in.oldest_motor_reply_us > params_.motor_timeout_us) {
    return fault(Fault::MotorTimeout, Mode::Damping, in.now_us), true;
  }
  if (!in.imu_valid || in.imu_age_us > params_.imu_timeout_us) {
    return fault(Fault::ImuStale, Mode::Damping, in.now_us), true;
  }
  if (!in.joints_within_limits) return fault(Fault::JointLimit, Mode::Damping, in.now_us), true;
  if (!(in.tilt_rad <= params_.tilt_max_rad)) return fault(Fault::Tilt, Mode::Damping, in.now_us), true;
  return false;
}

Mode Supervisor::update(const SupervisorInput& in) {
  ++tick_;
  previous_ = mode_;
  if (mode_ == Mode::Damping) return mode_;
  if (damping_fault(in)) return mode_;
  if (damping_requested_) {
    enter(Mode::Damping, in.now_us);
    return mode_;
  }

  // Mocap health: how long it has been fresh without a break.
  if (in.mocap_stale) {
    mocap_healthy_since_us_ = -1;
  } else if (mocap_healthy_since_us_ < 0) {
    mocap_healthy_since_us_ = in.now_us;
  }
  const bool mocap_resumed =
      mocap_healthy_since_us_ >= 0 && in.now_us - mocap_healthy_since_us_ >= params_.mocap_resume_us;

  // Repeated overruns: the overrun_limit-th most recent one within the window.
  bool overrun_fault = false;
  if (in.overrun) {
    const int limit = params_.overrun_limit < 1 ? 1 : (params_.overrun_limit > 64 ? 64 : params_.overrun_limit);
    overrun_ticks_[overrun_head_] = static_cast<std::uint16_t>(tick_);
    const int oldest = (overrun_head_ - (limit - 1) + 64) % 64;
    const std::uint16_t span = static_cast<std::uint16_t>(static_cast<std::uint16_t>(tick_) - overrun_ticks_[oldest]);
    overrun_head_ = (overrun_head_ + 1) % 64;
    overrun_fault = overrun_ticks_[oldest] != 0 && span < params_.overrun_window_ticks;
  }

  const hal::TimeUs in_mode = in.now_us - mode_since_us_;
  switch (mode_) {
    case Mode::Boot:
      enter(Mode::WaitSensors, in.now_us);
      break;
    case Mode::WaitSensors:
      if (in.imu_valid && in.imu_age_us >= 0 && in.imu_age_us <= params_.imu_timeout_us &&
          in.motors_all_replied && in.oldest_motor_reply_us <= params_.motor_timeout_us &&
          in.robot_mocap_valid && in.box_mocap_valid && !in.mocap_stale) {
        armed_ = true;
        enter(Mode::StandUp, in.now_us);
      }
      break;
    case Mode::StandUp:
      if (in_mode >= params_.stand_up_us) enter(Mode::Balance, in.now_us);
      break;
    case Mode::Balance:
      if (in.stop_requested) break;
      if (params_.auto_push && in_mode >= params_.balance_settle_us && !in.mocap_stale) {
        enter(in.head_on_face ? Mode::Push : Mode::Approach, in.now_us);
      }
      break;
    case Mode::Push:
    case Mode::Approach: {
      if (in.stop_requested) { fault(Fault::Stop, Mode::Hold, in.now_us); break; }
      if (in.path_done) { fault(Fault::PathDone, Mode::Hold, in.now_us); break; }
      if (in.mocap_stale) { fault(Fault::MocapStale, Mode::Hold, in.now_us); break; }
      if (overrun_fault) { fault(Fault::Overruns, Mode::Hold, in.now_us); break; }
      if (in.push_unsafe) { fault(Fault::PushUnsafe, Mode::Hold, in.now_us); break; }
      if (in.box_tipping) {
        // The first tip lowers the push (when allowed); the hold waits for the box to stand.
        tip_retry_ = params_.lower_push_after_tip && !push_lowered_;
        if (tip_retry_) push_lowered_ = true;
        fault(Fault::BoxTips, Mode::Hold, in.now_us);
        break;
      }
      if (in.plan_failed) {
        if (++plan_fallbacks_ > params_.max_plan_fallbacks) {
          fault(Fault::SolverFailed, Mode::Hold, in.now_us);
          break;
        }
      } else if (in.plan_ok) {
        plan_fallbacks_ = 0;
      }
      if (mode_ == Mode::Approach) {
        if (in.head_on_face && in.aligned) enter(Mode::Push, in.now_us);
        break;
      }
      if (in.contact_lost_now) { fault(Fault::ContactLost, Mode::Hold, in.now_us); break; }
      if (in.stalled) { fault(Fault::Stall, Mode::Hold, in.now_us); break; }
      if (in.head_on_face) {
        off_face_since_us_ = -1;
      } else if (off_face_since_us_ < 0) {
        off_face_since_us_ = in.now_us;
      } else if (in.now_us - off_face_since_us_ >= params_.contact_lost_after_us) {
        fault(Fault::ContactLost, Mode::Hold, in.now_us);
      }
      break;
    }
    case Mode::Hold:
      if (in.stop_requested) break;  // a stop holds, whatever the hold was for
      switch (hold_reason_) {
        case Fault::Stop:
        case Fault::PathDone:
          break;  // stays until the operator acts
        case Fault::BoxTips:
          // Pushed again at the same height it tips again: once lower, then for the operator.
          if (tip_retry_ && in_mode >= params_.box_settle_us && in.box_upright && !in.mocap_stale &&
              !overrun_fault && recoveries_ < params_.max_recoveries) {
            tip_retry_ = false;
            ++recoveries_;
            enter(Mode::Approach, in.now_us);
          }
          break;
        case Fault::MocapStale:
          if (mocap_resumed) enter(in.head_on_face ? Mode::Push : Mode::Approach, in.now_us);
          break;
        default:  // contact lost, stalls, unsafe pushes, solver failures, overruns: settle, then re-approach
          if (in_mode >= params_.hold_before_approach_us && !in.mocap_stale && !overrun_fault &&
              recoveries_ < params_.max_recoveries) {
            ++recoveries_;
            enter(Mode::Approach, in.now_us);
          }
          break;
      }
      break;
    case Mode::Damping:
      break;
  }
  return mode_;
}

}  // namespace locopush::loop
