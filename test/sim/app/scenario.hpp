// Scenario runs of the closed loop: the paper's four scenarios (or a user's path), a box, a
// controller and sensor settings in; one simulated push, its per-tick log and its metrics out.
// Host code (the standard library is fine here); docs/simulator.md defines every metric.
//
//   app::RunSpec spec;                       // S3, hierarchical MPC, 5 kg box, mu 0.5
//   spec.scenario = app::Scenario::Straight;
//   spec.controller = loop::ControllerKind::FixedContact;
//   const app::RunResult r = app::run(spec);
//   if (!r.ok) ... r.error ...;  else ... r.metrics.rms_pos_err_m ...
//
// Placement: the box starts with its centre on the path's first waypoint, its rear face
// across the first segment; the robot stands behind it, head box_gap_m from the rear face.
// The built-in scenarios start at the box centre with the robot at the world origin, facing +x.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "firmware/control/path.hpp"
#include "firmware/control/path_conditioning.hpp"
#include "firmware/control/push_limits.hpp"
#include "firmware/loop/firmware.hpp"
#include "firmware/loop/log_ring.hpp"
#include "test/sim/closed_loop.hpp"
#include "test/sim/plant_geometry.hpp"

namespace locopush::app {

enum class Scenario : std::uint8_t { Straight, SpeedSteps, QuarterCircle, Obstacles, Custom };
inline constexpr Scenario kBuiltinScenarios[4] = {Scenario::Straight, Scenario::SpeedSteps,
                                                  Scenario::QuarterCircle, Scenario::Obstacles};

/// "straight", "speed_steps", "quarter_circle", "obstacles", "custom".
const char* to_string(Scenario s);
bool scenario_from_string(const std::string& name, Scenario& out);
/// "fixed", "heuristic", "hmpc" (the command line's names for the three controllers).
const char* controller_name(loop::ControllerKind c);
bool controller_from_string(const std::string& name, loop::ControllerKind& out);

/// A built-in scenario: its path and obstacles in world coordinates, how long to run it, and
/// the corner blend of its path (control::Path::set).
struct ScenarioDef {
  std::vector<control::Waypoint> path;
  std::vector<sim::Obstacle> obstacles;
  double duration_s = 0.0;
  double corner_blend_m = 0.1;
};

/// The built-in scenario `s` (not Custom) for a path that starts at (start_x_m, 0), heading +x.
ScenarioDef make_scenario(Scenario s, double start_x_m);

/// Where the box centre sits ahead of the robot's trunk at the start, for a box of depth
/// `box_depth_m` and a head-to-box gap (the plant's head geometry).
double box_start_ahead_m(double box_depth_m, double box_gap_m);

struct RunSpec {
  Scenario scenario = Scenario::QuarterCircle;
  /// Custom: the user's waypoints (world frame). Ignored for the built-in scenarios.
  std::vector<control::Waypoint> path;
  std::string path_label;  ///< shown in outputs for a Custom path (e.g. the file name)
  /// The file line of each waypoint of a Custom path (empty: none), for conditioning errors.
  std::vector<int> path_lines;
  /// When true, `obstacles` replace the scenario's own (a Custom path has none by default).
  bool obstacles_set = false;
  std::vector<sim::Obstacle> obstacles;

  loop::ControllerKind controller = loop::ControllerKind::Hmpc;
  /// Which plant: "srbd" (sim::Plant) or "mujoco" (sim::MujocoPlant, with `model_file` or,
  /// empty, the project's own A1 model).
  std::string plant = "srbd";
  std::string model_file;
  // The true box (the plant's). The firmware is told the same unless assumed_* are set.
  double box_mass_kg = 5.0;
  double box_depth_m = 0.4;  ///< along the push (A in --box-size AxB)
  double box_width_m = 0.4;  ///< across it, the face the head pushes (B)
  double box_mu = 0.5;
  double box_height_m = 0.4;
  /// What the firmware is told about the box's mass and friction (< 0: the truth above). Its
  /// path conditioning and pushability check use what it is told, as on the robot.
  double assumed_box_mass_kg = -1.0;
  double assumed_box_mu = -1.0;
  double told_box_mass_kg() const { return assumed_box_mass_kg >= 0.0 ? assumed_box_mass_kg : box_mass_kg; }
  double told_box_mu() const { return assumed_box_mu >= 0.0 ? assumed_box_mu : box_mu; }
  /// The firmware's online estimate of mass and friction (loop::FirmwareConfig::box_estimation).
  bool box_estimation = true;

  /// true (default): the firmware's path conditioning (path_conditioning.hpp) turns the path
  /// into the reference for this box; false: the waypoints as given, corners blended only.
  bool condition_path = true;

  double duration_s = 0.0;          ///< simulated seconds; 0: the scenario's own
  double mocap_latency_ms = 10.0;   ///< both bodies
  double mocap_noise_m = 0.0;       ///< white, per axis, both bodies
  double imu_gyro_noise_radps = 0.0;
  double imu_accel_noise_mps2 = 0.0;
  std::uint64_t seed = 1;           ///< sensor noise generator
  double box_gap_m = 0.0;           ///< head to the box's rear face at the start
  double corner_blend_m = -1.0;     ///< < 0: the scenario's (0.1 m for a Custom path)
  double success_tol_m = 0.10;      ///< box centre this close to the path's end: arrived
  double mpc_dt_s = 0.03;           ///< prediction step of both MPCs
  /// false (default): CPU-time overruns of the simulated loop do not send the robot to Hold
  /// (the host is shared and not real-time); true: the firmware's own overrun limits.
  bool overrun_hold = false;
  /// A yank (hand-moved box) at yank_at_s of simulated time (< 0: none): the box's centre
  /// moves by (yank_dx_m, yank_dy_m), world frame, and it turns by yank_deg about its centre;
  /// its velocity is kept. The plant's set_box_state, once, between two ticks.
  double yank_at_s = -1.0;
  double yank_dx_m = 0.0, yank_dy_m = 0.0, yank_deg = 0.0;

  /// Last word on the configuration before the loop is built (tests: faults, tuning).
  std::function<void(sim::ClosedLoopConfig&)> adjust;
};

/// What the plant knew at a tick (ground truth, for the metrics; never seen by the firmware).
struct TruthSample {
  double box_x_m = 0, box_y_m = 0, box_yaw_rad = 0, box_vx_mps = 0, box_vy_mps = 0;
  double trunk_x_m = 0, trunk_y_m = 0, trunk_z_m = 0, trunk_yaw_rad = 0;
  double trunk_tilt_rad = 0;          ///< body z from vertical
  bool head_active = false;
  std::uint8_t head_face = 0;         ///< sim::BoxFace
  double head_d_m = 0;                ///< offset along the touched face
  double head_force_N = 0;            ///< normal force
  bool collision = false;             ///< box overlapping an obstacle now
  bool fell = false;                  ///< latched
};

/// One tick: the firmware's log row (drained from its ring) and the plant's truth then.
struct TickSample {
  loop::LogRow row;
  TruthSample truth;
};

struct SolveStats {
  int count = 0;            ///< ticks in which the stage ran
  double median_us = 0.0;   ///< meaningless when count == 0 (JSON: null)
  double max_us = 0.0;
  int max_iterations = 0;
};

struct SpeedStep {
  double t_s = 0.0;         ///< when the reference's set point changed
  double from_mps = 0.0, to_mps = 0.0;
  double settle_s = -1.0;   ///< time until the box's speed came within 0.05 m/s; -1: never
};

/// Inputs of the metrics besides the samples.
struct MetricsInput {
  std::vector<control::Waypoint> path;  ///< the raw polyline (world frame)
  /// The conditioned path the firmware followed; nullptr: the polyline itself (not conditioned).
  const control::Path* reference = nullptr;
  double box_width_m = 0.4;             ///< contact is kept while |d| <= width / 2
  double success_tol_m = 0.10;
  double max_contact_gap_s = 0.25;      ///< a longer break in head contact while pushing: lost
  double speed_tol_mps = 0.05;          ///< speed steps: "within" this of the set point
  double speed_window_s = 0.1;          ///< speed steps: centred moving average of the box speed
};

struct Metrics {
  bool success = false;         ///< arrived, no fall, no collision, contact kept
  bool arrived = false;         ///< box centre within success_tol_m of the path's end
  double arrival_s = -1.0;
  double push_start_s = -1.0;   ///< first tick in Push; -1: never pushed
  double push_end_s = -1.0;     ///< end of the window the errors are taken over
  double rms_pos_err_m = 0.0, max_pos_err_m = 0.0;          ///< to the firmware's reference
  double rms_cross_track_m = 0.0, max_cross_track_m = 0.0;  ///< to the reference path (conditioned)
  /// Against the raw polyline: position error to its point nearest the firmware's reference
  /// point, and cross-track error to the polyline.
  double rms_pos_err_raw_m = 0.0, max_pos_err_raw_m = 0.0;
  double rms_cross_track_raw_m = 0.0, max_cross_track_raw_m = 0.0;
  double rms_heading_err_deg = 0.0, max_heading_err_deg = 0.0;  ///< to the reference heading
  double final_dist_m = 0.0;    ///< box centre to the path's last waypoint at the end
  bool contact_kept = false;
  /// Every break in head contact longer than max_contact_gap_s after the first touch ended
  /// with the head on the box again, on any face, within the push window (a push that never
  /// touched: false). Weaker than contact_kept: a recovered loss counts as regained.
  bool contact_regained = false;
  int off_face_ticks = 0;       ///< pushing ticks touching outside the rear face's width
  double max_contact_gap_s = 0.0;
  int contact_breaks = 0;       ///< breaks in head contact longer than max_contact_gap_s
  bool collision = false;
  double collision_s = -1.0;
  bool fell = false;
  double fell_s = -1.0;
  std::vector<SpeedStep> speed_steps;
  double max_settle_s = -1.0;   ///< the slowest step; -1 when a step never settled or none
  bool steps_all_settled = false;
  SolveStats stage1, stage2;
  /// Age of the plan the legs followed while pushing [ms]: now minus when the state it was
  /// planned from was measured (the schedule's delay plus the ticks since its release).
  double plan_age_median_ms = -1.0, plan_age_max_ms = -1.0;
  double max_box_tilt_deg = 0.0;  ///< the firmware's box_tilt at its largest while it pushed
  double push_time_s = 0.0;     ///< time spent in Push mode
  double simulated_s = 0.0;
  // Filled by run(), not by compute_metrics():
  double wall_s = 0.0;          ///< wall time of the tick loop
  double realtime_factor = 0.0; ///< simulated_s / wall_s
  long heap_allocs_after_init = -1;  ///< heap calls inside the tick loop; -1: counter not linked
};

/// The metrics of a sequence of ticks (docs/simulator.md has the definitions).
Metrics compute_metrics(const std::vector<TickSample>& samples, const MetricsInput& in);

/// Distance from (x, y) to the polyline through `path` (a single point: distance to it).
double distance_to_polyline(const std::vector<control::Waypoint>& path, double x_m, double y_m);
/// The point of the polyline nearest to (x, y).
void nearest_on_polyline(const std::vector<control::Waypoint>& path, double x_m, double y_m, double& nx_m,
                         double& ny_m);

/// The push limits the simulator's firmware and plant imply (the firmware's defaults, the
/// plant's head friction).
control::PushLimitParams sim_push_limits();
/// The firmware's box model for a run's box (plant head radius, height).
control::BoxParams sim_box(const RunSpec& spec);
/// Whether the A1 can push the spec's box; false with `error` one line naming the option
/// ("--box-size: ... (3.59 m, limit 2.00 m)").
bool check_box(const RunSpec& spec, std::string& error);

struct RunResult {
  bool ok = false;
  std::string error;             ///< why the run could not start
  std::string scenario_name;     ///< "quarter_circle", or the path label
  std::string plant;             ///< the plant that ran ("srbd", "mujoco")
  double duration_s = 0.0;
  std::vector<control::Waypoint> path;      ///< as given (world frame), the raw polyline
  bool conditioned = false;                 ///< the firmware followed the conditioned path below
  control::ConditioningReport conditioning; ///< what the conditioning did (when conditioned)
  std::vector<control::Waypoint> reference_nodes;  ///< the conditioned path's waypoints...
  std::vector<double> reference_turns;             ///< ...and each segment's turn (0: straight)
  std::vector<sim::Obstacle> obstacles;     ///< as run
  std::vector<TickSample> samples;          ///< one per tick
  Metrics metrics;
  loop::FirmwareCounters counters;
  int recoveries = 0;        ///< new approaches after a lost contact, a stall or an unsafe push
  std::uint32_t stalls = 0;  ///< pushes that made no progress (the supervisor's Stall faults)
  std::uint32_t contact_losses = 0;
  std::uint32_t unsafe_pushes = 0;
  std::uint32_t box_tips = 0;  ///< pushes stopped because the box leaned (the supervisor's BoxTips)
  bool push_lowered = false;   ///< a tip lowered the push (the supervisor's push_lowered())
  double final_trunk_height_m = 0.0;  ///< stage 2's reference height at the end
  std::uint32_t log_dropped = 0;
  std::uint32_t invalid_command_ticks = 0;
  /// The firmware's estimate of the box's mass and friction at the end of the run.
  estimation::BoxParamsEstimate box_estimate{};
  estimation::BoxParamsCounters box_estimate_counters{};
  int mode_ticks[loop::kModeCount] = {};
  double head_offset_x_m = 0.0;  ///< the plant's head sphere centre ahead of the trunk origin
  double head_radius_m = 0.0;
  double yank_done_s = -1.0;     ///< when the yank happened; -1: none
};

/// Runs one push. Allocates everything before the tick loop; the loop itself (plant and
/// firmware ticks and the drain of the firmware's log into `samples`) is what the heap
/// counter window covers.
RunResult run(const RunSpec& spec);

struct SimOptions;
/// The run the options ask for: names mapped, and the path and obstacle files read and parsed
/// (errors "FILE:LINE: message"). False with `error` set otherwise.
bool spec_from_settings(const SimOptions& o, RunSpec& spec, std::string& error);

/// One row per tick (docs/simulator.md lists the columns). False if the file cannot be written.
bool write_log_csv(const std::string& file, const RunResult& r);
/// The run's settings and every metric. False if the file cannot be written.
bool write_metrics_json(const std::string& file, const RunSpec& spec, const RunResult& r);

}  // namespace locopush::app
