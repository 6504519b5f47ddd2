// locopush_sweep's parts: sampling randomized runs, the plan (one locopush_sim command per
// run and controller, written to disk so that any batch scheduler can run it), and collecting
// the finished run folders into tables (sweep.csv, sweep.json, sweep.md). Host code, the
// standard library only; docs/simulator.md describes the distributions, files and columns.
//
//   sweep::Settings s;  s.runs = 200;  s.seed = 7;
//   const sweep::Plan plan = sweep::make_plan(s);      // deterministic in s
//   sweep::write_plan(plan, "out/sweep", error);       // plan.json, commands.txt, runs/NNNN/path.csv
//   ... run commands.txt from out/sweep (locopush_sweep --jobs, GNU parallel, a job array) ...
//   sweep::collect("out/sweep", options, report, error);
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "firmware/control/path.hpp"
#include "firmware/control/push_limits.hpp"
#include "test/sim/app/sim_files.hpp"

namespace locopush::app::sweep {

struct Settings {
  int runs = 20;
  std::uint64_t seed = 1;
  std::vector<std::string> controllers = {"fixed", "heuristic", "hmpc"};
  double max_corner_deg = 60.0;  ///< corners uniform in [-A, A]
  double scenario_share = 0.2;   ///< share of runs that are a built-in scenario (S1-S4)
  double yank_share = 0.0;       ///< share of runs whose box is yanked and turned mid-push
  double duration_s = 0.0;       ///< > 0: every run's --duration; 0: locopush_sim's default
  double success_tol_m = 0.05;   ///< passed as --success-tol: "arrived" means this close
  std::string plant;             ///< passed as --plant when not empty
  /// What every run's firmware is told about the box (< 0: the sampled truth), passed as
  /// --assumed-box-mass / --assumed-mu.
  double assumed_box_mass_kg = -1.0;
  double assumed_mu = -1.0;
  std::string sim;               ///< the locopush_sim binary the commands name
};

/// One randomized run (the same for every controller). Values are rounded to the precision the
/// command line carries, so that the run's command and the tables say the same.
/// The sweep's controllers: locopush_sim's three, and "hmpc-noest", the hierarchical MPC
/// without its online box estimate (--controller hmpc --box-estimation off).
bool is_sweep_controller(const std::string& name);

struct RunSample {
  int index = 0;
  std::string kind;                      ///< "random", or the scenario's name
  std::vector<control::Waypoint> path;   ///< as locopush_sim will run it (box centre on path[0])
  std::vector<double> corners_deg;       ///< signed turn at each inner waypoint (random paths)
  double path_length_m = 0.0;
  double push_time_s = 0.0;              ///< the path's length over its speeds (the nominal push)
  double max_corner_deg = 0.0;           ///< the largest |turn| at a waypoint of the polyline
  double box_mass_kg = 0.0, box_depth_m = 0.0, box_width_m = 0.0, mu = 0.0;
  double mocap_latency_ms = 0.0, mocap_noise_m = 0.0;
  std::uint64_t sensor_seed = 1;
  bool yank = false;
  double yank_at_s = -1.0, yank_dx_m = 0.0, yank_dy_m = 0.0, yank_deg = 0.0;
  double duration_s = 0.0;               ///< passed as --duration when > 0
  double expected_s = 0.0;               ///< simulated seconds the run will take (for the ETA)
  std::string path_file;                 ///< relative to the sweep folder; "" for a scenario
};

/// The sampled (true) box against the firmware's pushability check. Each run's firmware
/// checks the box it is told, which differs from the sampled one under --assumed-*: this is
/// what it would have refused had it been told the truth, so that a run can be read against
/// what the A1 claims to push (sweep.csv's true_box_check, and a table in sweep.md).
control::PushCheck true_box_check(const RunSample& r);

/// One locopush_sim invocation: a run with one controller.
struct Job {
  int run = 0;
  std::string controller;
  std::string out_dir;                 ///< relative to the sweep folder: runs/NNNN/CONTROLLER
  std::vector<std::string> argv;       ///< argv[0] is Settings::sim; relative paths are from the sweep folder
};

struct Plan {
  Settings settings;
  std::vector<RunSample> runs;
  std::vector<Job> jobs;               ///< run-major: run 0's controllers, then run 1's, ...
};

/// Run `index` of a sweep: a function of (settings.seed, index) and the sampling settings only.
RunSample sample_run(const Settings& s, int index);
Plan make_plan(const Settings& s);

/// The command as one shell line (arguments quoted where a POSIX shell needs it).
std::string shell_join(const std::vector<std::string>& argv);
/// The locopush_sweep options that plan the same runs.
std::string sweep_command(const Settings& s);

/// Writes DIR/plan.json, DIR/commands.txt (one command a line, to be run from DIR) and every
/// random run's DIR/runs/NNNN/path.csv. Byte-identical for the same settings.
bool write_plan(const Plan& plan, const std::string& dir, std::string& error);
/// Reads DIR/plan.json back.
bool read_plan(const std::string& dir, Plan& plan, std::string& error);

/// How a job ended, from its folder: exit.json (written by locopush_sweep's own runner; absent
/// when another scheduler ran the command), metrics.json and output.txt.
struct Outcome {
  bool have_metrics = false;
  Json metrics;
  std::string metrics_text;
  bool exit_known = false;
  int exit_code = -1;
  int signal = 0;
  bool timed_out = false;
  double wall_s = -1.0;
  bool success = false;
  std::string failure;   ///< why not, "" on success
  std::string category;  ///< "", "not_arrived", "contact_lost", "fell", "collision", "no_result", "refused"
  /// The run was refused at configuration (a box the A1 cannot push, a path it cannot follow),
  /// with its reason: what the firmware must do with such input, not a failed push.
  bool refused = false;
};
Outcome job_outcome(const std::string& dir, const Plan& plan, const Job& job);

/// What the runner writes beside the job's files.
bool write_exit_json(const std::string& file, int exit_code, int signal, bool timed_out, double wall_s);

struct CollectOptions {
  bool plot = true;              ///< plot_sweep.py
  bool animate_failures = false; ///< animate_run.py on every failed job with a log
  int animate_max = 0;           ///< > 0: at most this many animations
  const char* argv0 = nullptr;   ///< to find the scripts
};

struct Report {
  int jobs = 0, successes = 0, failures = 0, no_result = 0, refused = 0;
  std::string markdown;
};

/// Builds DIR/sweep.csv, sweep.json, sweep.md (and figures, animations) from DIR/plan.json and
/// the run folders. Runs without results are failed runs with their reason.
bool collect(const std::string& dir, const CollectOptions& o, Report& report, std::string& error);

}  // namespace locopush::app::sweep
