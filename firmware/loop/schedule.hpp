// The whole schedule of the firmware: one constant table, read in one screen.
//
// The loop runs a minor frame every 1 ms tick. A task runs in every frame where
// tick % period == phase, in table order. The 1 kHz tasks come first in every frame, safety
// before the motors are written; the solvers run last, in slices: stage 1 whole in the MPC
// period's first frame, then stage 2 in a fixed number of interior-point iterations per frame,
// spread over the period's three frames. So no 1 kHz task ever waits behind a solve, and a
// frame's work is bounded by its budgets whatever the solvers do. Stage 2's result is released
// at the end of the period: the legs use it from the next period's first frame, kPlanDelayTicks
// after the state it was planned from, which both stages predict over (delay compensation).
// The static_asserts below prove every frame's budgets fit kFrameLimitUs.
#pragma once

#include <array>
#include <cstdint>

#include "mpc/generated/stage1_qp.hpp"
#include "mpc/generated/stage2_qp.hpp"

namespace locopush::loop {

enum class TaskId : std::uint8_t {
  ReadInputs,   ///< motor replies, IMU, mocap from the HAL
  Estimate,     ///< trunk and box estimators, head-on-face geometry, path progress
  Safety,       ///< mode machine, fault reactions and mode-entry actions
  LegControl,   ///< forces and swing paths to joint commands
  WriteMotors,  ///< the output guard, commands to the HAL
  Log,          ///< one row into the log ring
  Stage1,       ///< contact optimizer (box plan), whole, in the period's first frame
  Stage2,       ///< loco-manipulation MPC (foot forces), a slice of iterations per frame
};
inline constexpr int kTaskCount = 8;

struct TaskSpec {
  TaskId id;
  const char* name;
  std::uint16_t period_ticks;
  std::uint16_t phase_ticks;
  std::uint16_t budget_us;  ///< what the task may take (its largest frame's, for Stage2)
};

inline constexpr std::uint32_t kTickUs = 1000;  ///< minor frame [us]
/// What a frame's budgets may add up to: 70 % of the tick, the rest is margin for the
/// kernel, the wake-up latency and a robot computer slower than the report's measurements.
inline constexpr std::uint32_t kFrameLimitUs = 700;
inline constexpr int kMpcPeriodTicks = 3;  ///< both MPC stages re-solve every 3 ms
/// Ticks from the state a plan is made from to the first tick whose legs use it.
inline constexpr int kPlanDelayTicks = kMpcPeriodTicks;

// ---- solver slices ----------------------------------------------------------------------------
// Per-iteration and set-up bounds of the solvers on this project's reference host (the WCET
// report measures them and checks them against these; docs/wcet.md), rounded up.
inline constexpr int kStage1Cap = mpc::stage1::Structure::kMaxIterations;
inline constexpr int kStage2Cap = mpc::stage2::Structure::kMaxIterations;
/// Stage 1 on its condensed solver: two reports measured a set-up of 4.5-4.6 us and a worst
/// iteration of 0.97-0.99 us (bound 33.5-34.4 us for the cap path, 24 December 2026); the
/// constants keep about twice that, as the robot's margin.
inline constexpr std::uint32_t kStage1SetupUs = 20;      ///< reference, problem build, solver start
inline constexpr std::uint32_t kStage1IterationUs = 2;   ///< one interior-point iteration
inline constexpr std::uint32_t kStage2SetupUs = 40;      ///< input assembly, problem build, start
/// One interior-point iteration: the WCET report's worst problem (those with all four feet in
/// stance cost twice the trot's) measured 25.6 to 39.4 us over nine full runs on the shared
/// reference host, whose speed varies by a third from run to run; 40 covers every one of them.
/// With stage 1's smaller budget frame 0 takes 8 of the 30 iterations, frames 1 and 2 take 11:
/// 260 + 80 + 40 + 8 x 40 = 700 us and 260 + 11 x 40 = 700 us. docs/wcet.md has the figures.
inline constexpr std::uint32_t kStage2IterationUs = 40;
/// Stage 2's iterations in each frame of the MPC period (frame 0 also runs stage 1 whole).
inline constexpr std::array<int, kMpcPeriodTicks> kStage2SliceIterations = {8, 11, 11};

inline constexpr std::uint32_t kStage1BudgetUs = kStage1SetupUs + kStage1Cap * kStage1IterationUs;
constexpr std::uint32_t stage2_budget_us(std::uint32_t frame) {
  return (frame % kMpcPeriodTicks == 0 ? kStage2SetupUs : 0) +
         kStage2SliceIterations[frame % kMpcPeriodTicks] * kStage2IterationUs;
}
constexpr std::uint32_t stage2_largest_budget_us() {
  std::uint32_t m = 0;
  for (std::uint32_t f = 0; f < kMpcPeriodTicks; ++f) m = stage2_budget_us(f) > m ? stage2_budget_us(f) : m;
  return m;
}

inline constexpr std::array<TaskSpec, kTaskCount> kSchedule = {{
    {TaskId::ReadInputs, "read_inputs", 1, 0, 60},
    {TaskId::Estimate, "estimate", 1, 0, 40},
    {TaskId::Safety, "safety", 1, 0, 20},
    {TaskId::LegControl, "leg_control", 1, 0, 60},
    {TaskId::WriteMotors, "write_motors", 1, 0, 60},
    {TaskId::Log, "log", 1, 0, 20},
    {TaskId::Stage1, "stage1_mpc", kMpcPeriodTicks, 0, kStage1BudgetUs},
    {TaskId::Stage2, "stage2_mpc", 1, 0, stage2_largest_budget_us()},
}};

/// Least common multiple of the periods: the schedule repeats after this many frames.
inline constexpr int kHyperperiodTicks = kMpcPeriodTicks;

constexpr bool runs_in(const TaskSpec& t, std::uint32_t tick) {
  return tick % t.period_ticks == t.phase_ticks;
}

/// A task's budget in a given frame (stage 2's slice differs by frame).
constexpr std::uint32_t task_budget_us(const TaskSpec& t, std::uint32_t frame) {
  return t.id == TaskId::Stage2 ? stage2_budget_us(frame) : t.budget_us;
}

constexpr std::uint32_t frame_budget_us(std::uint32_t frame) {
  std::uint32_t sum = 0;
  for (const TaskSpec& t : kSchedule) sum += runs_in(t, frame) ? task_budget_us(t, frame) : 0;
  return sum;
}

constexpr bool every_frame_fits() {
  for (std::uint32_t f = 0; f < kHyperperiodTicks; ++f) {
    if (frame_budget_us(f) > kFrameLimitUs) return false;
  }
  return true;
}

constexpr bool table_is_well_formed() {
  for (int i = 0; i < kTaskCount; ++i) {
    const TaskSpec& t = kSchedule[i];
    if (static_cast<int>(t.id) != i) return false;  // indexable by TaskId
    if (t.period_ticks == 0 || t.phase_ticks >= t.period_ticks) return false;
    if (kHyperperiodTicks % t.period_ticks != 0) return false;
  }
  return true;
}

/// The solvers come after every 1 kHz task of the frame.
constexpr bool solvers_run_last() {
  bool solver_seen = false;
  for (const TaskSpec& t : kSchedule) {
    const bool solver = t.id == TaskId::Stage1 || t.id == TaskId::Stage2;
    if (solver_seen && !solver) return false;
    solver_seen = solver_seen || solver;
  }
  return true;
}

constexpr bool stage2_slices_reach_the_cap() {
  int sum = 0;
  for (int s : kStage2SliceIterations) sum += s;
  return sum >= kStage2Cap;
}

static_assert(table_is_well_formed(), "schedule rows must be in TaskId order with phase < period");
static_assert(solvers_run_last(), "no 1 kHz task may wait behind a solver: solver rows come last");
static_assert(stage2_slices_reach_the_cap(), "stage 2's slices must add up to its iteration cap");
static_assert(kSchedule[static_cast<int>(TaskId::Stage1)].period_ticks == kMpcPeriodTicks &&
                  kSchedule[static_cast<int>(TaskId::Stage1)].phase_ticks == 0,
              "stage 1 runs in the MPC period's first frame, before stage 2's first slice");
static_assert(every_frame_fits(), "a minor frame's task budgets exceed kFrameLimitUs");

constexpr const TaskSpec& task_spec(TaskId id) { return kSchedule[static_cast<int>(id)]; }

}  // namespace locopush::loop
