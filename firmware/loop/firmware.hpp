// The firmware's executive: it runs the rows of the schedule (firmware/loop/schedule.hpp) and
// measures every run; what each row does belongs to a named piece (estimators, supervisor,
// MPC task, leg controller, box planner). One object holds everything (about a megabyte, all
// fixed); a program creates it once, in static storage, and calls tick() every millisecond.
// It never allocates, and it only talks to the robot through the HAL.
#pragma once

#include <cstdint>

#include "firmware/control/contact_geometry.hpp"
#include "firmware/control/gait.hpp"
#include "firmware/control/leg_control.hpp"
#include "firmware/estimation/estimator.hpp"
#include "firmware/loop/config.hpp"
#include "firmware/loop/log_ring.hpp"
#include "firmware/loop/mpc_task.hpp"
#include "firmware/loop/schedule.hpp"
#include "firmware/loop/supervisor.hpp"
#include "firmware/loop/supervisor_input.hpp"
#include "firmware/loop/task_stats.hpp"
#include "hal/interfaces.hpp"

namespace locopush::loop {

/// The public measurement interface: when a probe is installed, tick() runs every due task
/// through it, and the probe must call run(context, id) exactly once. A measurement tool runs
/// each task from a function of its own (the WCET report names one per task, so that its
/// instruction counters attribute by the tool's symbols, never by the firmware's private ones).
/// Not installed on the robot.
class TaskProbe {
 public:
  using RunFn = void (*)(void* context, TaskId id);
  virtual void run_task(TaskId id, RunFn run, void* context) = 0;

 protected:
  ~TaskProbe() = default;
};

template <class Stage1, class Stage2>
class Firmware {
 public:
  static constexpr int N = Stage1::N;
  static constexpr int kLogCapacity = 4096;

  Firmware(hal::MotorBus& motors, hal::ImuSource& imu, hal::MocapSource& mocap, hal::Clock& clock);

  ConfigStatus configure(const FirmwareConfig& config, const control::Path& path);
  void set_controller(ControllerKind c) { mpc_.set_controller(c); }
  void request_stop() { flags_.stop_requested = true; }
  /// Damping from the next tick on, whatever the mode (a program that exits ends here).
  void request_damping() { supervisor_.request_damping(); }

  /// One minor frame: every task of the schedule due at this tick, in table order.
  void tick();
  /// Runs one task of this frame now (tick() does so for each due row, in order).
  void run(TaskId id);

  Mode mode() const { return supervisor_.mode(); }
  const Supervisor& supervisor() const { return supervisor_; }
  const TaskStats& stats(TaskId id) const { return stats_[static_cast<int>(id)]; }
  const FirmwareCounters& counters() const { return counters_; }
  LogRing<kLogCapacity>& log() { return log_; }
  std::uint32_t ticks() const { return tick_; }
  void set_probe(TaskProbe* probe) { probe_ = probe; }

  const estimation::RobotEstimate& robot_estimate() const { return robot_; }
  const estimation::BoxEstimate& box_estimate() const { return box_; }
  const BoxLearning& box_learning() const { return box_learning_; }  ///< the box's mass and friction
  const control::ContactPlan<N>& contact_plan() const { return mpc_.contact_plan(); }
  const control::LocoMpcOutput<N>& stage2_output() const { return mpc_.stage2_output(); }
  const ReleasedPlan<N>& plan() const { return mpc_.released(); }
  const hal::MotorCommands& commands() const { return commands_; }
  double reference_arc_length() const { return mpc_.planner().reference_arc_length(); }
  bool head_on_face() const { return push_.head.on_face; }
  const control::HeadOnFace& head() const { return push_.head; }

  /// Forces the next `count` plans to be treated as failed (fault injection for tests).
  void inject_solver_failures(int count) { mpc_.inject_failures(count); }
  /// WCET measurement: while on, both stages' solvers run all of their capped iterations
  /// (and report IterationCap, which the firmware handles as a failure).
  void force_solver_iteration_cap(bool on) { mpc_.force_cap_path(on); }
  /// The stages, read-only (the WCET report re-solves their last problems).
  const control::ContactOptimizer<Stage1>& stage1_optimizer() const { return mpc_.stage1_optimizer(); }
  const control::LocoMpc<Stage2>& stage2_mpc() const { return mpc_.stage2_mpc(); }

 private:
  void read_inputs();
  void estimate();
  void safety();
  void leg_control();
  void write_motors();
  void write_log();
  void stage1();
  void apply_entry_actions(const EntryActions& a);
  static void run_thunk(void* self, TaskId id) { static_cast<Firmware*>(self)->run(id); }

  hal::MotorBus& motors_;
  hal::ImuSource& imu_;
  hal::MocapSource& mocap_;
  hal::Clock& clock_;

  FirmwareConfig config_{};
  estimation::RobotEstimator robot_estimator_{};
  estimation::BoxEstimator box_estimator_{};
  BoxLearning box_learning_{};
  control::GaitScheduler gait_{};
  control::LegController legs_{};
  Supervisor supervisor_{};
  FirmwareCounters counters_{};
  MpcTask<Stage1, Stage2> mpc_{counters_};

  // Data between the tasks of one tick, and from tick to tick.
  hal::TimeUs now_us_ = 0;
  hal::MotorStates joints_{};
  estimation::RobotEstimate robot_{};
  estimation::BoxEstimate box_{};
  PushObservation push_{};
  double tilt_rad_ = 0.0;
  hal::MotorCommands commands_{};
  ExecutiveFlags flags_{};  ///< overrun: a row's, from the last safety row on
  double stand_start_q_[hal::kNumJoints] = {};
  double stand_q_[hal::kNumJoints] = {};
  float task_us_[kTaskCount] = {};  ///< the tasks' last run times, for the log
  float stage2_slices_us_ = 0.0f, stage2_solve_us_ = 0.0f;

  TaskProbe* probe_ = nullptr;
  std::uint32_t tick_ = 0;
  TaskStats stats_[kTaskCount]{};
  LogRing<kLogCapacity> log_{};
};

extern template class Firmware<control::Stage1Qp, control::Stage2Qp>;

using DefaultFirmware = Firmware<control::Stage1Qp, control::Stage2Qp>;

}  // namespace locopush::loop
