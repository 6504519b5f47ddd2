// The mode machine and the fault reactions of SPEC section 5, as a pure class: it reads what
// the estimators, the HAL and the controllers report this tick and decides the mode, and
// entry_actions() says what entering each mode does. The executive does what the mode and
// its entry actions say; nothing else switches modes.
//
//   Boot -> WaitSensors -> StandUp -> Balance -> Push <-> Hold -> Approach -> Push
//   any -> Damping (terminal)
#pragma once

#include <cstdint>

#include "hal/types.hpp"

namespace locopush::loop {

enum class Mode : std::uint8_t { Boot, WaitSensors, StandUp, Balance, Push, Hold, Approach, Damping };
inline constexpr int kModeCount = 8;
const char* to_string(Mode m);

/// Why the supervisor left a mode; each is counted.
enum class Fault : std::uint8_t {
  MocapStale,       ///< -> Hold; back after mocap_resume_us healthy
  ContactLost,      ///< -> Hold, then Approach behind the box
  SolverFailed,     ///< more than max_plan_fallbacks plans in a row -> Hold
  Overruns,         ///< repeated deadline overruns -> Hold
  MotorTimeout,     ///< a reply older than motor_timeout_us -> Damping
  MotorFault,       ///< an actuator flagged an error -> Damping
  BusOff,           ///< the bus reported a device error -> Damping
  ImuStale,         ///< -> Damping
  JointLimit,       ///< -> Damping
  Tilt,             ///< -> Damping
  NonFiniteOutput,  ///< a NaN/Inf computed for the motors -> Damping
  Stop,             ///< the operator asked to stop -> Hold
  PathDone,         ///< the box reached the end of the path -> Hold
  CommandRefused,   ///< the motor bus refused a command set (invalid, interface down) -> Damping
  LegControl,       ///< leg control was handed non-finite inputs (its output was damping) -> Damping
  Stall,            ///< no progress along the path for a while -> Hold, then Approach
  PushUnsafe,       ///< the trunk tilts or the feet cannot hold the push -> Hold, then Approach
  BoxTips,          ///< the box leans under the push: pushed on, it turns over -> Hold; once pushed
                    ///< lower (lower_push_after_tip), then for the operator
};
inline constexpr int kFaultCount = 18;
const char* to_string(Fault f);

struct SupervisorParams {
  hal::TimeUs mocap_resume_us = 100000;
  hal::TimeUs motor_timeout_us = 2000;
  hal::TimeUs imu_timeout_us = 5000;
  double tilt_max_rad = 30.0 * 3.14159265358979323846 / 180.0;
  int max_plan_fallbacks = 3;
  int overrun_limit = 5;                  ///< overruns within overrun_window_ticks -> Hold
  int overrun_window_ticks = 1000;
  hal::TimeUs stand_up_us = 1500000;
  hal::TimeUs balance_settle_us = 500000;
  hal::TimeUs hold_before_approach_us = 300000;
  hal::TimeUs contact_lost_after_us = 100000;
  /// Recoveries (a hold for lost contact, a stall or an unsafe push, then a new approach) in one
  /// run; beyond this the robot holds for good and waits for the operator.
  int max_recoveries = 20;
  /// A box that tips at the head's height is pushed once more with the trunk lowered (the
  /// executive keeps this only with a RobotParams::low_push_height_m to lower to). The hold
  /// lets the box go, waits box_settle_us and until the box stands upright, then approaches
  /// again; a second tip holds for the operator. Off: every tip holds for the operator.
  bool lower_push_after_tip = true;
  hal::TimeUs box_settle_us = 1000000;
  bool auto_push = true;                  ///< Balance -> Push without an operator command
};

/// What the supervisor sees each tick.
struct SupervisorInput {
  hal::TimeUs now_us = 0;
  bool imu_valid = false;
  hal::TimeUs imu_age_us = -1;
  bool robot_mocap_valid = false;
  bool box_mocap_valid = false;
  bool mocap_stale = true;               ///< robot or box mocap older than the stale limit
  bool motors_all_replied = false;       ///< every joint has replied at least once
  hal::TimeUs oldest_motor_reply_us = -1;///< age of the oldest joint reply
  bool motor_fault = false;
  bool bus_error = false;
  bool joints_within_limits = true;
  double tilt_rad = 0.0;                 ///< angle between body z and world z
  bool head_on_face = true;              ///< head touching the box's rear face, within it
  bool aligned = true;                   ///< trunk heading within the approach's tolerance of the pushed face's normal
  bool plan_failed = false;              ///< this tick's MPC gave no plan
  bool plan_ok = false;                  ///< this tick's MPC solved
  bool overrun = false;                  ///< a task overran its budget this tick
  bool output_nonfinite = false;
  bool command_refused = false;          ///< the bus refused the last command set (not WouldBlock)
  bool contact_lost_now = false;         ///< the push monitor: the box jumped, turned away or does not follow
  bool stalled = false;                  ///< the push monitor: no progress along the path
  bool push_unsafe = false;              ///< the push monitor: tilt or overload
  bool box_tipping = false;              ///< the push monitor: the box leans under the push
  bool box_upright = false;              ///< the box stands level again (its lean within kBoxUpright_rad)
  bool leg_control_failed = false;       ///< leg control reported bad input last tick
  bool path_done = false;
  bool stop_requested = false;
};

/// What entering a mode does (the transitions own their entry actions, in this one place;
/// the executive applies them in the tick the mode is entered, before leg control).
struct EntryActions {
  bool capture_stand_start = false;  ///< the stand-up blend starts from the joints' angles now
  bool hold_here = false;            ///< stage 2 holds the trunk where it is now
  bool stand_gait = false;           ///< four feet down
  bool trot_gait = false;
  bool restart_reference = false;    ///< the push reference restarts at the box, from rest
  bool reset_stage1 = false;         ///< stage 1 starts cold (its linearisation point is stale)
  bool choose_face = false;          ///< pick the box's face to push anew (the box may have turned)
  bool release_box = false;          ///< the hold is kBoxRelease_m behind the trunk: the head lets go
};

/// `trunk_moving`: the trunk is faster than kHoldStandSpeed_mps. A hold entered so keeps
/// trotting in place: four feet put down at once under a moving trunk cannot stop it (a
/// recovery at 0.66 m/s rolled over that way).
inline constexpr double kHoldStandSpeed_mps = 0.25;
/// A box that leans on the head is let go: the hold is 6 cm behind the trunk (which clears the
/// face of a box leaning 5 degrees at the head's 0.3 m height, 2.6 cm), and the robot trots in
/// place there. Held pressed against the head, the standing robot fell in 8 of 15 such holds on
/// the multibody plant; let go on four feet put down where the push left them, 20-30 s later.
inline constexpr double kBoxRelease_m = 0.06;
/// A box let go stands again once it leans less than this (a quarter of the tip guard's 4 degrees).
inline constexpr double kBoxUpright_rad = 1.0 * 3.14159265358979323846 / 180.0;
/// `why`: the fault that ends the mode (the supervisor's last_fault()), for a hold.
constexpr EntryActions entry_actions(Mode from, Mode to, bool trunk_moving = false, Fault why = Fault::Stop) {
  EntryActions a;
  if (from == to) return a;
  const bool moving_to = to == Mode::Push || to == Mode::Approach;
  const bool moving_from = from == Mode::Push || from == Mode::Approach;
  a.capture_stand_start = to == Mode::StandUp;
  a.hold_here = to == Mode::Balance || to == Mode::Hold;
  a.release_box = to == Mode::Hold && why == Fault::BoxTips;
  a.stand_gait = to == Mode::Balance || (to == Mode::Hold && !trunk_moving && !a.release_box);
  a.trot_gait = moving_to || (to == Mode::Hold && (trunk_moving || a.release_box));
  a.restart_reference = moving_to && !moving_from;
  a.reset_stage1 = to == Mode::Push;
  a.choose_face = to == Mode::Approach;
  return a;
}

/// What the joint readings say about the motors, for the supervisor.
struct JointHealth {
  bool all_replied = false;       ///< every joint has replied at least once
  hal::TimeUs oldest_reply_us = -1;  ///< age of the oldest reply (-1 until all replied)
  bool fault = false;             ///< an actuator flagged an error
  bool within_limits = true;      ///< every angle within its range (plus kJointLimitSlack_rad)
};
inline constexpr double kJointLimitSlack_rad = 0.05;
JointHealth joint_health(const hal::MotorStates& joints, hal::TimeUs now_us);

class Supervisor {
 public:
  void configure(const SupervisorParams& p) { params_ = p; }
  const SupervisorParams& params() const { return params_; }

  /// Decides this tick's mode.
  Mode update(const SupervisorInput& in);
  /// The program is ending: the next update() goes to Damping, from any mode (not a fault).
  void request_damping() { damping_requested_ = true; }

  Mode mode() const { return mode_; }
  /// The mode before the last update, and whether that update changed it.
  Mode previous_mode() const { return previous_; }
  bool entered() const { return previous_ != mode_; }
  hal::TimeUs mode_since_us() const { return mode_since_us_; }
  /// Consecutive MPC failures: the executive shifts the previous plan while this is within
  /// max_plan_fallbacks.
  int plan_fallbacks() const { return plan_fallbacks_; }
  Fault last_fault() const { return last_fault_; }
  /// New approaches after a hold for lost contact, a stall, an unsafe push, failed plans or a
  /// box that tipped.
  int recoveries() const { return recoveries_; }
  /// The push is to be made with the trunk lowered: set when a box tipped and
  /// lower_push_after_tip allows one lower push; it stays set for the rest of the run.
  bool push_lowered() const { return push_lowered_; }
  bool has_fault() const { return has_fault_; }
  std::uint32_t fault_count(Fault f) const { return fault_counts_[static_cast<int>(f)]; }

 private:
  void enter(Mode m, hal::TimeUs now);
  void fault(Fault f, Mode next, hal::TimeUs now);
  bool damping_fault(const SupervisorInput& in);

  SupervisorParams params_{};
  Mode mode_ = Mode::Boot;
  Mode previous_ = Mode::Boot;
  hal::TimeUs mode_since_us_ = 0;
  Fault last_fault_ = Fault::Stop;
  bool has_fault_ = false;
  bool armed_ = false;  ///< motors and IMU have been seen: their timeouts count from now on
  bool damping_requested_ = false;
  int plan_fallbacks_ = 0;
  hal::TimeUs mocap_healthy_since_us_ = -1;
  hal::TimeUs off_face_since_us_ = -1;
  std::uint16_t overrun_ticks_[64] = {};  ///< ring of recent overrun times (tick numbers mod 2^16)
  int overrun_head_ = 0;
  std::uint32_t tick_ = 0;
  Fault hold_reason_ = Fault::Stop;
  int recoveries_ = 0;
  bool push_lowered_ = false;
  bool tip_retry_ = false;  ///< the BoxTips hold ends in the lower push's approach
  std::uint32_t fault_counts_[kFaultCount] = {};
};

}  // namespace locopush::loop
