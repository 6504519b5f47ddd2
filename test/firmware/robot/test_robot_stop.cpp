// The way the robot program ends, end to end: SIGINT -> the runner's stop flag ->
// firmware.request_stop() -> standing still -> Damping, driven by the same runner and stop
// target as locopush_robot, with the firmware on the simulated HAL and a clock the test owns.
#include "firmware/robot/cyclic_runner.hpp"
#include "firmware/robot/firmware_target.hpp"
#include "firmware/robot/realtime.hpp"
#include "test/sim/closed_loop.hpp"

#include "alloc_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <csignal>
#include <memory>
#include <vector>

using namespace locopush;
using loop::Fault;
using loop::Mode;

namespace {

constexpr hal::TimeUs kSecond = 1000000;
constexpr std::uint32_t kHoldTicks = 200;

sim::ClosedLoopConfig push_config() {
  sim::ClosedLoopConfig c;
  const control::Waypoint w[2] = {{0.48, 0.0, 0.2}, {5.48, 0.0, 0.0}};  // head on the box at start
  c.path.set(w, 2);
  // CPU time is real even here; overruns on a loaded machine must not decide the outcome.
  c.firmware.supervisor.overrun_limit = 64;
  c.firmware.supervisor.overrun_window_ticks = 1;
  // A quicker start than the default (1.5 s stand-up, 0.5 s settle) keeps the test short.
  c.firmware.supervisor.stand_up_us = 800000;
  c.firmware.supervisor.balance_settle_us = 300000;
  return c;
}

// The closed loop, raising SIGINT once the firmware has pushed for 100 ms (or at 4 s of
// simulated time, so a push that never starts fails the test instead of hanging it), and
// recording the modes it passes through afterwards.
struct SignallingLoop {
  explicit SignallingLoop(sim::ClosedLoop& l) : loop(l) { modes_after.reserve(16); }
  void tick() {
    loop.tick();
    const Mode m = loop.firmware().mode();
    if (!raised) {
      push_ticks += m == Mode::Push ? 1 : 0;
      if (push_ticks >= 100 || loop.now_us() >= 4 * kSecond) {
        mode_at_signal = m;
        raised = true;
        std::raise(SIGINT);
      }
    } else if ((modes_after.empty() || modes_after.back() != m) && modes_after.size() < 16) {
      modes_after.push_back(m);
    }
  }
  sim::ClosedLoop& loop;
  int push_ticks = 0;
  bool raised = false;
  Mode mode_at_signal = Mode::Boot;
  std::vector<Mode> modes_after;
};

bool damping_commands(const hal::MotorCommands& c) {
  for (const hal::JointCommand& j : c.joint) {
    if (j.kp != 0.0 || j.tau_ff != 0.0 || !(j.kd > 0.0)) return false;
  }
  return true;
}

}  // namespace

TEST_GROUP(RobotStop) {
  hal::sim::ManualClock runner_clock;  // the runner's; the closed loop keeps its own
  robot::LoopConfig config;
  robot::LoopStats stats;

  void setup() override {
    robot::clear_stop_signal();
    CHECK_TRUE(robot::install_stop_handlers());
    config.period_us = 1000;
    config.stop_timeout_ticks = kHoldTicks + 100;
  }
  void teardown() override {
    robot::clear_stop_signal();
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
};

TEST(RobotStop, SigintWhilePushingStandsStillThenDamps) {
  auto closed = std::make_unique<sim::ClosedLoop>(push_config());
  CHECK_TRUE(closed->config_error() == nullptr);
  SignallingLoop ticker(*closed);
  robot::FirmwareTarget<SignallingLoop, loop::DefaultFirmware> target(ticker, closed->firmware(), kHoldTicks);

  testing::HeapWindow heap;
  const robot::RunStatus rs = robot::run_cyclic(target, runner_clock, config, stats);
  const testing::HeapCounts counts = heap.counts();

  CHECK(rs == robot::RunStatus::Stopped);
  CHECK(stats.stop_cause == robot::StopCause::Signal);
  STRCMP_EQUAL("push", loop::to_string(ticker.mode_at_signal));
  // Push -> Hold (standing, the operator's stop) -> Damping after the hold time.
  CHECK_TRUE(ticker.modes_after.size() >= 2);
  CHECK(ticker.modes_after.front() == Mode::Hold);
  CHECK(ticker.modes_after.back() == Mode::Damping);
  LONGS_EQUAL(2, ticker.modes_after.size());
  CHECK_EQUAL(1u, closed->firmware().supervisor().fault_count(Fault::Stop));
  // Damping requested kHoldTicks after the stop, entered one tick later, and one whole tick
  // in Damping sends damping commands before the runner returns.
  LONGS_EQUAL(kHoldTicks + 2, stats.ticks_to_stop);
  CHECK(closed->firmware().mode() == Mode::Damping);
  CHECK_TRUE(damping_commands(closed->firmware().commands()));
  CHECK_TRUE(closed->all_commands_valid());
  CHECK_FALSE(closed->plant().truth().fell);
  LONGS_EQUAL(0, counts.allocations());
  CHECK_TRUE(testing::heap_counter_is_live());
}

TEST_GROUP(RobotStopBare) {
  hal::sim::ManualClock clock;  // the firmware's and the runner's
  hal::sim::SimMotorBus bus{hal::a1_joint_limits()};
  hal::sim::SimImu imu;
  hal::sim::SimMocap mocap;
  std::unique_ptr<loop::DefaultFirmware> firmware;
  robot::LoopConfig config;
  robot::LoopStats stats;

  void setup() override {
    robot::clear_stop_signal();
    CHECK_TRUE(robot::install_stop_handlers());
    firmware = std::make_unique<loop::DefaultFirmware>(bus, imu, mocap, clock);
    control::Path path;
    const control::Waypoint w[2] = {{0.48, 0.0, 0.2}, {5.48, 0.0, 0.0}};
    path.set(w, 2);
    CHECK(firmware->configure(loop::FirmwareConfig{}, path) == loop::ConfigStatus::Ok);
    config.period_us = 1000;
    config.stop_timeout_ticks = 50;
  }
  void teardown() override {
    robot::clear_stop_signal();
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
};

namespace {
int g_polls = 0;
bool signal_after_20_polls() {
  if (++g_polls == 20) std::raise(SIGTERM);
  return robot::signal_stop_requested();
}
}  // namespace

TEST(RobotStopBare, BeforeTheRobotStandsAStopDampsAtOnce) {
  // No sensor data: the firmware waits for its sensors. A stop needs no standing still.
  robot::FirmwareTarget<loop::DefaultFirmware, loop::DefaultFirmware> target(*firmware, *firmware, kHoldTicks);
  g_polls = 0;
  const robot::RunStatus rs = robot::run_cyclic(target, clock, config, stats, signal_after_20_polls);
  CHECK(rs == robot::RunStatus::Stopped);
  LONGS_EQUAL(SIGTERM, robot::stop_signal());
  LONGS_EQUAL(20, stats.stop_tick);
  LONGS_EQUAL(3, stats.ticks_to_stop);  // damping requested, entered, one tick in it
  CHECK(firmware->mode() == Mode::Damping);
  CHECK_TRUE(damping_commands(firmware->commands()));
  // The firmware's own clock is the runner's: its ticks sat on the 1 ms grid.
  LONGS_EQUAL(stats.first_deadline_us + 1000 * static_cast<hal::TimeUs>(stats.ticks - 1), clock.now_us());
}

TEST(RobotStopBare, TheDurationLimitStopsLikeASignal) {
  robot::FirmwareTarget<loop::DefaultFirmware, loop::DefaultFirmware> target(*firmware, *firmware, kHoldTicks);
  config.max_periods = 40;
  const robot::RunStatus rs = robot::run_cyclic(target, clock, config, stats);
  CHECK(rs == robot::RunStatus::Stopped);
  CHECK(stats.stop_cause == robot::StopCause::Duration);
  LONGS_EQUAL(0, robot::stop_signal());
  CHECK(firmware->mode() == Mode::Damping);
}

TEST(RobotStopBare, DampingRequestedByTheProgramIsTerminalAndNotAFault) {
  firmware->tick();
  firmware->request_damping();
  firmware->tick();
  CHECK(firmware->mode() == Mode::Damping);
  CHECK_FALSE(firmware->supervisor().has_fault());
  for (int i = 0; i < 10; ++i) firmware->tick();
  CHECK(firmware->mode() == Mode::Damping);
}
