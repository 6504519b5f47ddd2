// The runner's deadline arithmetic against a scripted clock, its stop protocol, and the
// real-time preparation's decisions against scripted system calls.
#include "firmware/robot/cyclic_runner.hpp"
#include "firmware/robot/realtime.hpp"

#include <CppUTest/TestHarness.h>

#include <cerrno>
#include <csignal>
#include <map>
#include <vector>

using namespace locopush;
using hal::TimeUs;
using robot::LoopConfig;
using robot::LoopStats;
using robot::RunStatus;

namespace {

// Time moves only when the runner sleeps (to the deadline, plus any lateness scripted for
// that sleep) or when the target ticks (by the tick's scripted cost).
class ScriptedClock final : public hal::Clock {
 public:
  TimeUs now_us() const override { return now; }
  TimeUs sleep_until(TimeUs deadline_us) override {
    deadlines.push_back(deadline_us);
    if (deadline_us > now) now = deadline_us;
    const auto extra = lateness.find(static_cast<int>(deadlines.size()));  // 1-based sleep number
    if (extra != lateness.end()) now += extra->second;
    return now > deadline_us ? now - deadline_us : 0;
  }

  TimeUs now = 123457;  // not a multiple of the period: the grid starts where the loop starts
  std::vector<TimeUs> deadlines;
  std::map<int, TimeUs> lateness;
};

struct FakeTarget {
  explicit FakeTarget(ScriptedClock& c) : clock(c) {}
  void tick() {
    ++ticks;
    tick_times.push_back(clock.now);
    const auto c = cost.find(ticks);
    clock.now += c != cost.end() ? c->second : 100;
  }
  void request_stop() {
    ++stop_requests;
    stop_tick = ticks;
  }
  bool stopped() const { return stop_requests > 0 && ticks - stop_tick >= ticks_to_stop; }

  ScriptedClock& clock;
  int ticks = 0;
  std::map<int, TimeUs> cost;  ///< tick number (1-based) -> its run time
  std::vector<TimeUs> tick_times;
  int stop_requests = 0;
  int stop_tick = -1;
  int ticks_to_stop = 0;  ///< ticks after the request until stopped()
};

bool never() { return false; }
int g_stop_after = 0;
int g_stop_polls = 0;
bool stop_after_polls() { return ++g_stop_polls > g_stop_after; }

}  // namespace

TEST_GROUP(CyclicRunner) {
  ScriptedClock clock;
  FakeTarget target{clock};
  LoopConfig config;
  LoopStats stats;

  void setup() override {
    config.period_us = 1000;
    config.late_threshold_us = 200;
  }
  RunStatus run_ticks(std::uint64_t n) {
    config.max_periods = n;
    return robot::run_cyclic(target, clock, config, stats, never);
  }
};

TEST(CyclicRunner, DeadlinesAdvanceByExactlyOnePeriodFromTheStart) {
  const TimeUs start = clock.now;
  CHECK(run_ticks(50) == RunStatus::Stopped);
  LONGS_EQUAL(50, target.ticks);
  LONGS_EQUAL(50, clock.deadlines.size());
  for (std::size_t i = 0; i < clock.deadlines.size(); ++i) {
    LONGS_EQUAL(start + 1000 * static_cast<TimeUs>(i + 1), clock.deadlines[i]);
    LONGS_EQUAL(clock.deadlines[i], target.tick_times[i]);  // each tick starts at its deadline
  }
  LONGS_EQUAL(0, stats.late_wakeups);
  LONGS_EQUAL(0, stats.missed_ticks);
  LONGS_EQUAL(0, stats.max_late_us);
  LONGS_EQUAL(100, stats.max_tick_us);
}

TEST(CyclicRunner, ALateWakeUpIsCountedAndTheGridDoesNotMove) {
  const TimeUs start = clock.now;
  clock.lateness[10] = 300;  // over the threshold
  clock.lateness[20] = 150;  // late, but within it
  CHECK(run_ticks(40) == RunStatus::Stopped);
  LONGS_EQUAL(1, stats.late_wakeups);
  LONGS_EQUAL(300, stats.max_late_us);
  LONGS_EQUAL(0, stats.missed_ticks);
  // No drift: the deadline after the late tick is still on the original grid.
  for (std::size_t i = 0; i < clock.deadlines.size(); ++i) {
    LONGS_EQUAL(start + 1000 * static_cast<TimeUs>(i + 1), clock.deadlines[i]);
  }
  LONGS_EQUAL(start + 10000 + 300, target.tick_times[9]);
  LONGS_EQUAL(start + 11000, target.tick_times[10]);
  DOUBLES_EQUAL(450.0 / 40.0, stats.mean_late_us(), 1e-9);
}

TEST(CyclicRunner, ATickLongerThanAPeriodMissesGridPointsInsteadOfBursting) {
  const TimeUs start = clock.now;
  target.cost[5] = 2500;  // tick 5 runs from start+5000 to start+7500
  CHECK(run_ticks(20) == RunStatus::Stopped);
  // The sleep for start+6000 returns 1500 us late: start+6000 and start+7000 have both
  // passed; one grid point is skipped and the tick runs for start+7000, at once.
  LONGS_EQUAL(start + 6000, clock.deadlines[5]);
  LONGS_EQUAL(1, stats.missed_ticks);
  LONGS_EQUAL(start + 7500, target.tick_times[5]);
  LONGS_EQUAL(start + 8000, clock.deadlines[6]);  // back on the grid, no burst
  LONGS_EQUAL(start + 8000, target.tick_times[6]);
  LONGS_EQUAL(1, stats.late_wakeups);
  LONGS_EQUAL(2500, stats.max_tick_us);
  // The limit is a duration: 20 periods, of which one was missed, make 19 ticks.
  LONGS_EQUAL(19, target.ticks);
  LONGS_EQUAL(start + 20000, stats.last_deadline_us);
}

TEST(CyclicRunner, AStallOfManyPeriodsCountsEveryGridPointSkipped) {
  const TimeUs start = clock.now;
  clock.lateness[3] = 4200;  // woke 4.2 ms after start+3000
  CHECK(run_ticks(10) == RunStatus::Stopped);
  LONGS_EQUAL(4, stats.missed_ticks);
  LONGS_EQUAL(start + 7000 + 200, target.tick_times[2]);  // runs for the newest grid point passed
  LONGS_EQUAL(start + 8000, clock.deadlines[3]);
  LONGS_EQUAL(6, target.ticks);  // 10 periods: 6 ticks and 4 missed
}

TEST(CyclicRunner, TheLatenessHistogramGivesQuantiles) {
  for (int i = 1; i <= 100; ++i) clock.lateness[i] = i == 100 ? 500 : 15;  // 99 in bin 1, one in bin 50
  run_ticks(100);
  LONGS_EQUAL(99, stats.late_histogram[1]);
  LONGS_EQUAL(1, stats.late_histogram[50]);
  LONGS_EQUAL(20, stats.late_quantile_us(0.5));
  LONGS_EQUAL(20, stats.late_quantile_us(0.99));
  LONGS_EQUAL(510, stats.late_quantile_us(1.0));
  CHECK_TRUE(stats.jitter_us() > 40.0 && stats.jitter_us() < 50.0);  // sd of {15 x 99, 500}: 48.3
}

TEST(CyclicRunner, AStopRequestIsPassedOnOnceAndTheRunnerTicksUntilTheTargetHasStopped) {
  g_stop_after = 30;
  g_stop_polls = 0;
  target.ticks_to_stop = 7;
  CHECK(robot::run_cyclic(target, clock, config, stats, stop_after_polls) == RunStatus::Stopped);
  LONGS_EQUAL(1, target.stop_requests);
  LONGS_EQUAL(31, target.stop_tick);
  LONGS_EQUAL(38, target.ticks);
  LONGS_EQUAL(7, stats.ticks_to_stop);
  CHECK(stats.stop_cause == robot::StopCause::Signal);
}

TEST(CyclicRunner, ATargetThatNeverStopsEndsInAStopTimeout) {
  target.ticks_to_stop = 1000000;
  config.stop_timeout_ticks = 25;
  CHECK(run_ticks(10) == RunStatus::StopTimeout);
  LONGS_EQUAL(35, target.ticks);
  CHECK(stats.stop_cause == robot::StopCause::Duration);
}

TEST(CyclicRunner, SigintSetsTheStopFlagThatTheDefaultStopSourceReads) {
  robot::clear_stop_signal();
  CHECK_TRUE(robot::install_stop_handlers());
  CHECK_FALSE(robot::signal_stop_requested());
  std::raise(SIGINT);
  CHECK_TRUE(robot::signal_stop_requested());
  LONGS_EQUAL(SIGINT, robot::stop_signal());
  std::raise(SIGTERM);  // the first signal is the one reported
  LONGS_EQUAL(SIGINT, robot::stop_signal());
  robot::clear_stop_signal();
  std::raise(SIGTERM);
  LONGS_EQUAL(SIGTERM, robot::stop_signal());
  robot::clear_stop_signal();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

// ---- real-time preparation -------------------------------------------------------------------

namespace {

int g_lock_result, g_pin_result, g_fifo_result;
int g_pinned_cpu, g_fifo_priority, g_calls;
int lock_fake() { ++g_calls; return g_lock_result; }
int pin_fake(int cpu) { ++g_calls; g_pinned_cpu = cpu; return g_pin_result; }
int fifo_fake(int priority) { ++g_calls; g_fifo_priority = priority; return g_fifo_result; }
const robot::OsCalls kFakeOs{lock_fake, pin_fake, fifo_fake};

}  // namespace

TEST_GROUP(Realtime) {
  robot::RealtimeConfig config;
  void setup() override {
    g_lock_result = g_pin_result = g_fifo_result = 0;
    g_pinned_cpu = g_fifo_priority = -100;
    g_calls = 0;
    config.cpu = 3;
    config.priority = 80;
    config.prefault_stack_kib = 64;
  }
  robot::StepStatus status(const robot::PrepareReport& r, robot::PrepareStep s) {
    return r.status[static_cast<int>(s)];
  }
};

TEST(Realtime, EveryStepSucceedingMayStartInStrictMode) {
  config.mode = robot::RealtimeMode::Strict;
  const robot::PrepareReport r = robot::prepare_realtime(config, kFakeOs);
  CHECK_TRUE(r.all_ok());
  CHECK_TRUE(r.may_start());
  LONGS_EQUAL(3, g_pinned_cpu);
  LONGS_EQUAL(80, g_fifo_priority);
  CHECK(status(r, robot::PrepareStep::PrefaultStack) == robot::StepStatus::Ok);
}

TEST(Realtime, ADeskMachineRefusingSchedFifoStopsAStrictStart) {
  config.mode = robot::RealtimeMode::Strict;
  g_fifo_result = EPERM;
  const robot::PrepareReport r = robot::prepare_realtime(config, kFakeOs);
  CHECK(status(r, robot::PrepareStep::Scheduler) == robot::StepStatus::NotPermitted);
  LONGS_EQUAL(EPERM, r.error[static_cast<int>(robot::PrepareStep::Scheduler)]);
  CHECK_FALSE(r.all_ok());
  CHECK_FALSE(r.may_start());
}

TEST(Realtime, BestEffortWarnsAndStartsAnyway) {
  config.mode = robot::RealtimeMode::BestEffort;
  g_fifo_result = EPERM;
  g_lock_result = ENOMEM;  // over RLIMIT_MEMLOCK
  const robot::PrepareReport r = robot::prepare_realtime(config, kFakeOs);
  CHECK(status(r, robot::PrepareStep::LockMemory) == robot::StepStatus::NotPermitted);
  CHECK_FALSE(r.all_ok());
  CHECK_TRUE(r.may_start());
}

TEST(Realtime, EveryStepRunsEvenAfterAFailureSoTheReportIsComplete) {
  g_lock_result = EPERM;
  g_pin_result = EINVAL;  // a CPU that is not there
  const robot::PrepareReport r = robot::prepare_realtime(config, kFakeOs);
  LONGS_EQUAL(3, g_calls);
  CHECK(status(r, robot::PrepareStep::LockMemory) == robot::StepStatus::NotPermitted);
  CHECK(status(r, robot::PrepareStep::CpuAffinity) == robot::StepStatus::Failed);
  CHECK(status(r, robot::PrepareStep::Scheduler) == robot::StepStatus::Ok);
}

TEST(Realtime, NoCpuAndNoPriorityAreSkippedNotCalled) {
  config.cpu = -1;
  config.priority = 0;
  config.prefault_stack_kib = 0;
  config.mode = robot::RealtimeMode::Strict;
  const robot::PrepareReport r = robot::prepare_realtime(config, kFakeOs);
  LONGS_EQUAL(1, g_calls);  // only the memory lock
  CHECK(status(r, robot::PrepareStep::CpuAffinity) == robot::StepStatus::Skipped);
  CHECK(status(r, robot::PrepareStep::Scheduler) == robot::StepStatus::Skipped);
  CHECK(status(r, robot::PrepareStep::PrefaultStack) == robot::StepStatus::Skipped);
  CHECK_TRUE(r.may_start());
}
