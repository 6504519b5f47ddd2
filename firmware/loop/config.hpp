// What the firmware is configured with: the controller choice, the box, the robot and every
// stage's parameters, and the counters of what it rejected or fell back on.
#pragma once

#include <cstdint>

#include "firmware/control/box_planner.hpp"
#include "firmware/control/contact_optimizer.hpp"
#include "firmware/control/gait.hpp"
#include "firmware/control/leg_control.hpp"
#include "firmware/control/loco_mpc.hpp"
#include "firmware/estimation/estimator.hpp"
#include "firmware/loop/box_learning.hpp"
#include "firmware/loop/push_monitor.hpp"
#include "firmware/loop/supervisor.hpp"

namespace locopush::loop {

using hal::kNumLegs;

// Which box plan stage 2 follows while pushing is the run-time controller choice:
//   FixedContact  baseline (a): the path's motion from where the box is, contact at the centre
//   Heuristic     baseline (b): (a) plus a sideways velocity v_y,des * deadband(yaw error)
//   Hmpc          (c): stage 1's optimised force and contact offset
// In Balance and Hold stage 2 keeps the trunk where it is: the plan is a box that does not move,
// pushed with no force, placed so that the trunk's reference is its current pose.
enum class ControllerKind : std::uint8_t { FixedContact, Heuristic, Hmpc };
const char* to_string(ControllerKind c);

struct FirmwareConfig {
  ControllerKind controller = ControllerKind::Hmpc;
  control::BoxParams box{};
  control::RobotParams robot{};
  control::ContactOptimizerParams stage1{};
  control::LocoMpcParams stage2{};
  control::LegControlParams legs{};
  control::GaitParams gait{};
  control::BoxPlannerParams planner{};
  PushMonitorParams push_monitor{};
  estimation::EstimatorParams estimator{};
  /// Online estimate of the box's mass and friction (hmpc only): on, stage 1 plans with it;
  /// off, with `box` as told, which is the estimate's prior either way.
  bool box_estimation = true;
  BoxLearningParams box_learning{};
  SupervisorParams supervisor{};
  /// Prediction step of both MPCs [s]; configure() gives it to both stages (their own dt_s
  /// is overwritten). 0.03 by default, 0.003 is the paper's literal reading.
  double mpc_dt_s = control::Stage1Qp::kDt;
  double stand_kp = 60.0, stand_kd = 3.0;  ///< joint PD while standing up
  double head_face_tolerance_m = 0.05;     ///< head this far off the face still counts as on it
  double approach_yaw_tolerance_rad = 0.2;  ///< an approach ends in a push only this well aligned
};

enum class ConfigStatus : std::uint8_t { Ok, BadGait, BadPath, BadParams };
const char* to_string(ConfigStatus s);
/// The checks Firmware::configure makes before it takes a configuration: a path of two
/// waypoints or more, a box the head can push (positive sizes and mass, mu >= 0, room on the
/// face), a finite offset rate, an MPC step between the solve period and 0.1 s, and a lower
/// push height (if any) below the stand height that the legs reach.
ConfigStatus check(const FirmwareConfig& config, int path_waypoints);

/// Counters of everything the firmware rejected or fell back on.
struct FirmwareCounters {
  std::uint32_t imu_rejected = 0;
  std::uint32_t mocap_rejected = 0;
  std::uint32_t motor_states_rejected = 0;  ///< non-finite joint readings
  std::uint32_t stage1_solves = 0;         ///< plans stage 1 solved
  std::uint32_t stage2_solves = 0;         ///< force sets stage 2 solved
  std::uint32_t stage1_failures = 0;
  std::uint32_t stage2_failures = 0;
  std::uint32_t plan_fallbacks = 0;         ///< previous plan shifted in place of a fresh one
  std::uint32_t commands_refused = 0;       ///< the bus refused a command set (or its queue was full)
  std::uint32_t nonfinite_outputs = 0;
  std::uint32_t leg_control_rejected = 0;   ///< leg control refused its inputs (non-finite)
  std::uint32_t face_changes = 0;           ///< the robot chose another face of the box to push
  std::uint32_t log_dropped = 0;
};

}  // namespace locopush::loop
