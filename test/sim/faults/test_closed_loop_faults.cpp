// The mocap faults of the real-HAL issue in closed loop, with the mocap link as MAVLink bytes
// through the real parser: corrupted byte streams, long and short, and NaN in a sample (in the
// byte stream, and in pose mode where the estimator is the one to refuse it). Every test also
// checks that each command set sent to the motors was finite and within the A1's ranges.
#include "test/sim/faults/fault_support.hpp"

#include "alloc_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <memory>

using namespace locopush;
using namespace locopush::sim::faults;
using hal::sim::ByteFault;
using hal::sim::ByteFaultWindow;
using loop::Fault;
using loop::Mode;

namespace {

constexpr hal::TimeUs kOnset = 2200 * kMs;  // pushing by then

ByteFaultWindow window(ByteFault kind, hal::TimeUs from_us, hal::TimeUs length_us, int amount) {
  ByteFaultWindow w;
  w.kind = kind;
  w.from_us = from_us;
  w.until_us = from_us + length_us;
  w.amount = amount;
  return w;
}

std::uint32_t rejected_by_parser(const hal::MavlinkCounters& c) {
  return c.bad_crc + c.bad_length + c.bad_header + c.duplicates + c.out_of_order + c.stale_time +
         c.non_finite;
}

}  // namespace

TEST_GROUP(ClosedLoopFaults) {
  std::unique_ptr<sim::ClosedLoop> loop;

  void start(const sim::ClosedLoopConfig& c) {
    loop = std::make_unique<sim::ClosedLoop>(c);
    CHECK_TRUE(loop->config_error() == nullptr);
  }
  Mode mode() const { return loop->firmware().mode(); }
  hal::sim::SimMocap& mocap() { return loop->mocap(); }
  const hal::MavlinkCounters& parser() { return mocap().decoder().parser_counters(); }
};

TEST(ClosedLoopFaults, CorruptedMocapBytesForLongerThanTheStaleLimitHoldThenPushResumes) {
  start(push_config(true));
  // Every frame of 150 ms gets three bits flipped; the CRC catches each.
  CHECK(mocap().corruptor().add(window(ByteFault::BitFlips, kOnset, 150 * kMs, 3)) == hal::Status::Ok);
  advance(*loop, kOnset);
  CHECK(mode() == Mode::Push);
  const std::uint32_t received = mocap().stats().frames_received;
  const std::uint32_t bad = mocap().stats().bad_frames;

  // The last clean frames arrived up to 10 ms before the onset: 40 ms later the data is
  // 40-50 ms old, within the limit; 10 ms on it is older than 50 ms.
  advance(*loop, kOnset + 40 * kMs);
  CHECK(mode() == Mode::Push);
  advance(*loop, kOnset + 50 * kMs);
  CHECK(mode() == Mode::Hold);
  CHECK_EQUAL(1u, loop->firmware().supervisor().fault_count(Fault::MocapStale));

  // Clean frames again from onset + 150 ms: 100 ms of them before the push resumes.
  advance(*loop, kOnset + 150 * kMs);
  CHECK_EQUAL(received, mocap().stats().frames_received);  // nothing got through
  CHECK(mocap().stats().bad_frames - bad >= 20u);          // 15 samples x 2 bodies, most as bad CRC
  advance(*loop, kOnset + 245 * kMs);
  CHECK(mode() == Mode::Hold);
  advance(*loop, kOnset + 265 * kMs);
  CHECK(mode() == Mode::Push);

  CHECK(mocap().corruptor().counters().frames_hit >= 30u);
  UNSIGNED_LONGS_EQUAL(0, mocap().poses_not_sent());         // no corrupted pose accepted
  UNSIGNED_LONGS_EQUAL(0, loop->firmware().counters().mocap_rejected);  // none reached the estimator
  CHECK_TRUE(loop->all_commands_valid());
  CHECK_FALSE(loop->plant().truth().fell);
}

TEST(ClosedLoopFaults, ShortBurstsOfEveryKindOfCorruptionNeitherLeavePushNorGetThrough) {
  start(push_config(true));
  // 30 ms of each kind, 40 ms of clean frames between them.
  struct Burst {
    ByteFault kind;
    int amount;
  };
  const Burst bursts[] = {{ByteFault::BitFlips, 1},     {ByteFault::DropBytes, 2},
                          {ByteFault::InsertBytes, 3},  {ByteFault::GarbageBurst, 40},
                          {ByteFault::Truncate, 5},     {ByteFault::BadCrc, 1},
                          {ByteFault::WrongSequence, 4}};
  hal::TimeUs t = kOnset;
  for (const Burst& b : bursts) {
    CHECK(mocap().corruptor().add(window(b.kind, t, 30 * kMs, b.amount)) == hal::Status::Ok);
    t += 70 * kMs;
  }
  advance(*loop, kOnset);
  CHECK(mode() == Mode::Push);
  const std::uint32_t rejected = rejected_by_parser(parser());
  const std::uint32_t garbage = parser().garbage_bytes;

  bool left_push = false;
  {
    locopush::testing::HeapWindow heap;
    while (loop->now_us() < t + 100 * kMs) {
      tick_and_drain(*loop);
      left_push = left_push || mode() != Mode::Push;
    }
    UNSIGNED_LONGS_EQUAL(0, heap.counts().allocations());
  }
  CHECK_FALSE(left_push);
  UNSIGNED_LONGS_EQUAL(0, loop->firmware().supervisor().fault_count(Fault::MocapStale));
  for (int k = 0; k < hal::sim::kByteFaultKinds; ++k) {
    CHECK(mocap().corruptor().counters().hits[k] >= 4u);  // 3 samples x 2 bodies in 30 ms
  }
  CHECK(rejected_by_parser(parser()) - rejected >= 20u);
  CHECK(parser().garbage_bytes - garbage >= 6u * 40u);  // the bursts at least
  CHECK(parser().duplicates + parser().out_of_order >= 4u);
  UNSIGNED_LONGS_EQUAL(0, mocap().poses_not_sent());
  UNSIGNED_LONGS_EQUAL(0, loop->firmware().counters().mocap_rejected);
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoopFaults, ANaNInAMocapFrameIsRejectedByTheParserAndCounted) {
  start(push_config(true));
  advance(*loop, kOnset);
  CHECK(mode() == Mode::Push);
  const std::uint32_t rejected_values = mocap().stats().rejected_values;
  mocap().nan_in_next_pose(hal::MocapBody::Robot);
  advance(*loop, kOnset + 20 * kMs);
  UNSIGNED_LONGS_EQUAL(1, parser().non_finite);
  UNSIGNED_LONGS_EQUAL(rejected_values + 1, mocap().stats().rejected_values);
  mocap().nan_in_next_pose(hal::MocapBody::Box);
  advance(*loop, kOnset + 200 * kMs);
  UNSIGNED_LONGS_EQUAL(2, parser().non_finite);
  CHECK(mode() == Mode::Push);  // one lost sample of each body changes nothing
  UNSIGNED_LONGS_EQUAL(0, loop->firmware().supervisor().fault_count(Fault::MocapStale));
  UNSIGNED_LONGS_EQUAL(0, loop->firmware().counters().mocap_rejected);
  CHECK_TRUE(loop->all_commands_valid());
}

TEST(ClosedLoopFaults, ANaNInAMocapPoseIsRejectedByTheEstimatorAndCounted) {
  start(push_config(false));  // pose mode: the NaN reaches the firmware
  advance(*loop, kOnset);
  CHECK(mode() == Mode::Push);
  mocap().nan_in_next_pose(hal::MocapBody::Robot);
  advance(*loop, kOnset + 20 * kMs);
  UNSIGNED_LONGS_EQUAL(1, loop->firmware().counters().mocap_rejected);
  mocap().nan_in_next_pose(hal::MocapBody::Box);
  advance(*loop, kOnset + 200 * kMs);
  UNSIGNED_LONGS_EQUAL(2, loop->firmware().counters().mocap_rejected);
  CHECK(mode() == Mode::Push);
  UNSIGNED_LONGS_EQUAL(0, loop->firmware().supervisor().fault_count(Fault::MocapStale));
  CHECK_TRUE(loop->all_commands_valid());
}
