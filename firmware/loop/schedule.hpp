// The whole schedule of the firmware: one constant table, read in one screen.
//
// The loop runs a minor frame every 1 ms tick. A task runs in every frame where
// tick % period == phase, in table order; the MPC stages run every third frame, stage 1 and
// stage 2 in successive frames (stage 2 uses the plan stage 1 made one tick before, its
// forces are applied from the next tick on), so that no frame carries both solvers' worst
// cases. The static_asserts below prove every frame's budgets fit the 1 ms frame.
#pragma once

#include <array>
#include <cstdint>

namespace locopush::loop {

enum class TaskId : std::uint8_t {
  ReadInputs,   ///< motor replies, IMU, mocap from the HAL
  Estimate,     ///< trunk and box estimators
  Stage1,       ///< contact optimizer (box plan)
  Stage2,       ///< loco-manipulation MPC (foot forces)
  LegControl,   ///< forces and swing paths to joint commands
  WriteMotors,  ///< commands to the HAL
  Safety,       ///< mode machine and fault reactions
  Log,          ///< one row into the log ring
};
inline constexpr int kTaskCount = 8;

struct TaskSpec {
  TaskId id;
  const char* name;
  std::uint16_t period_ticks;
  std::uint16_t phase_ticks;
  std::uint16_t budget_us;  ///< what the task may take on the robot computer
};

inline constexpr std::uint32_t kTickUs = 1000;  ///< minor frame [us]
inline constexpr int kMpcPeriodTicks = 3;       ///< both MPC stages re-solve every 3 ms

inline constexpr std::array<TaskSpec, kTaskCount> kSchedule = {{
    {TaskId::ReadInputs, "read_inputs", 1, 0, 60},
    {TaskId::Estimate, "estimate", 1, 0, 40},
    {TaskId::Stage1, "stage1_mpc", kMpcPeriodTicks, 0, 150},
    {TaskId::Stage2, "stage2_mpc", kMpcPeriodTicks, 1, 600},
    {TaskId::LegControl, "leg_control", 1, 0, 60},
    {TaskId::WriteMotors, "write_motors", 1, 0, 60},
    {TaskId::Safety, "safety", 1, 0, 20},
    {TaskId::Log, "log", 1, 0, 20},
}};

/// Least common multiple of the periods: the schedule repeats after this many frames.
inline constexpr int kHyperperiodTicks = kMpcPeriodTicks;

constexpr bool runs_in(const TaskSpec& t, std::uint32_t tick) {
  return tick % t.period_ticks == t.phase_ticks;
}

constexpr std::uint32_t frame_budget_us(std::uint32_t frame) {
  std::uint32_t sum = 0;
  for (const TaskSpec& t : kSchedule) sum += runs_in(t, frame) ? t.budget_us : 0;
  return sum;
}

constexpr bool every_frame_fits() {
  for (std::uint32_t f = 0; f < kHyperperiodTicks; ++f) {
    if (frame_budget_us(f) > kTickUs) return false;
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

static_assert(table_is_well_formed(), "schedule rows must be in TaskId order with phase < period");
static_assert(every_frame_fits(), "a minor frame's task budgets exceed the 1 ms frame");

constexpr const TaskSpec& task_spec(TaskId id) { return kSchedule[static_cast<int>(id)]; }

}  // namespace locopush::loop
