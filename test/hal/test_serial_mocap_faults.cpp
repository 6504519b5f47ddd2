// The faults of the mocap link at the backend level: the termios backend reads, through a
// pseudo-terminal, streams that the simulation's corruption injector spoiled (bad CRC, cut
// frames, repeated frames, and all kinds mixed) and CRC-valid frames that carry NaN or Inf.
// Whatever the bytes, no pose is delivered that was not sent, and each loss is counted.
#include "hal/mocap/serial_mocap.hpp"
#include "hal/sim/byte_faults.hpp"

#include "mavlink_test_support.hpp"
#include "pty_test_support.hpp"
#include "test_clock.hpp"

#include <CppUTest/TestHarness.h>

#include <unistd.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace locopush::hal;
using locopush::hal::sim::ByteFault;
using locopush::hal::sim::ByteFaultWindow;
using locopush::hal::sim::FrameCorruptor;
using locopush::testing::Pty;
using locopush::testing::TestClock;
using locopush::testing::frame_bytes;
using locopush::testing::mocap;

namespace {

constexpr TimeUs kPeriodUs = 5000;  // one frame every 5 ms, robot and box in turn

/// Frame i: robot (even) or box (odd), its own sequence, x = i / 64 m (exact in float), so a
/// delivered pose tells which frame it came from.
AttPosMocap frame(int i) {
  const std::uint8_t compid = i % 2 == 0 ? 1 : 2;
  AttPosMocap m = mocap(compid, static_cast<std::uint8_t>(i / 2), 1000 + 10000u * (i / 2),
                        static_cast<float>(i) / 64.0f, 0.25f, -0.5f);
  m.q[0] = 0.8f;
  m.q[3] = 0.6f;  // a yaw, so the quaternion's conversion shows
  return m;
}

ByteFaultWindow window(ByteFault kind, TimeUs from_us, TimeUs until_us, int amount, int every) {
  ByteFaultWindow w;
  w.kind = kind;
  w.from_us = from_us;
  w.until_us = until_us;
  w.amount = amount;
  w.every = every;
  return w;
}

}  // namespace

TEST_GROUP(SerialMocapFaults) {
  TestClock clock;
  Pty* pty = nullptr;
  SerialMocapConfig config;
  SerialMocap* link = nullptr;
  std::string path;
  FrameCorruptor corruptor{7};
  std::vector<int> delivered;  ///< frame index of every pose read, in order

  void setup() override {
    path = "/tmp/locopush_test_mocap_faults_" + std::to_string(::getpid());
    pty = new Pty(path);
    config.path = path.c_str();
    link = new SerialMocap(config, clock);
    CHECK(link->open() == Status::Ok);
  }
  void teardown() override {
    delete link;
    delete pty;
  }

  void read_all() {
    MocapPose pose;
    for (int k = 0; k < 50 && link->read(pose) == Status::Ok; ++k) {
      // Every pose must be exactly one that was sent, converted to the world frame.
      const int i = static_cast<int>(std::lround(pose.position[0] * 64.0));
      const AttPosMocap m = frame(i);
      double p[3], q[4];
      CHECK_TRUE(ned_to_world(m, p, q));
      CHECK(pose.body == (i % 2 == 0 ? MocapBody::Robot : MocapBody::Box));
      for (int a = 0; a < 3; ++a) DOUBLES_EQUAL(p[a], pose.position[a], 0.0);
      for (int a = 0; a < 4; ++a) DOUBLES_EQUAL(q[a], pose.quat_wxyz[a], 0.0);
      delivered.push_back(i);
    }
  }
  /// Sends frames [0, n) through the corruptor, one per period, reading after each.
  void stream(int n) {
    for (int i = 0; i < n; ++i) {
      const std::vector<std::uint8_t> clean = frame_bytes(frame(i));
      std::vector<std::uint8_t> wire(FrameCorruptor::kMaxOutput);
      wire.resize(corruptor.pass(clock.now_us(), clean.data(), clean.size(), wire.data()));
      if (!wire.empty()) pty->send(wire);
      read_all();
      clock.advance(kPeriodUs);
    }
    read_all();
  }
  void check_in_order() {
    for (std::size_t k = 1; k < delivered.size(); ++k) CHECK(delivered[k] > delivered[k - 1]);
  }
};

TEST(SerialMocapFaults, ANaNOrInfInACrcValidFrameIsRejectedAndCounted) {
  AttPosMocap nan_x = frame(0);
  nan_x.x = std::numeric_limits<float>::quiet_NaN();
  AttPosMocap inf_q = frame(2);
  inf_q.q[2] = std::numeric_limits<float>::infinity();
  std::vector<std::uint8_t> bytes = frame_bytes(nan_x);
  const std::vector<std::uint8_t> second = frame_bytes(inf_q);
  const std::vector<std::uint8_t> good = frame_bytes(frame(4));
  bytes.insert(bytes.end(), second.begin(), second.end());
  bytes.insert(bytes.end(), good.begin(), good.end());
  pty->send(bytes);
  read_all();
  CHECK_EQUAL(1u, delivered.size());  // only the good one
  LONGS_EQUAL(4, delivered[0]);
  UNSIGNED_LONGS_EQUAL(2, link->parser_counters().non_finite);
  UNSIGNED_LONGS_EQUAL(2, link->stats().rejected_values);
  UNSIGNED_LONGS_EQUAL(0, link->stats().bad_frames);  // the frames themselves were sound
}

TEST(SerialMocapFaults, EachFrameWithABadCrcIsCountedAndCostsNothingElse) {
  CHECK(corruptor.add(window(ByteFault::BadCrc, 0, 1000 * kPeriodUs, 1, 3)) == Status::Ok);
  stream(90);
  const std::uint32_t hit = corruptor.counters().hits[static_cast<int>(ByteFault::BadCrc)];
  UNSIGNED_LONGS_EQUAL(30, hit);
  UNSIGNED_LONGS_EQUAL(hit, link->parser_counters().bad_crc);
  UNSIGNED_LONGS_EQUAL(hit, link->stats().bad_frames);
  UNSIGNED_LONGS_EQUAL(90 - hit, delivered.size());
  for (int i : delivered) CHECK(i % 3 != 0);  // the 1st, 4th, ... were spoiled
  check_in_order();
}

TEST(SerialMocapFaults, ATruncatedFrameIsLostAloneAndTheNextOneIsFound) {
  // The cut frame's header asks for bytes that the next frame's start supplies: its CRC
  // fails and the parser finds the next frame's magic inside what it had taken as payload.
  CHECK(corruptor.add(window(ByteFault::Truncate, 0, 1000 * kPeriodUs, 5, 4)) == Status::Ok);
  stream(80);
  const std::uint32_t hit = corruptor.counters().hits[static_cast<int>(ByteFault::Truncate)];
  UNSIGNED_LONGS_EQUAL(20, hit);
  UNSIGNED_LONGS_EQUAL(hit, link->parser_counters().bad_crc);
  UNSIGNED_LONGS_EQUAL(80 - hit, delivered.size());
  for (int i : delivered) CHECK(i % 4 != 0);
  check_in_order();
}

TEST(SerialMocapFaults, RepeatedFramesAreDroppedAsDuplicatesOrOutOfOrder) {
  // Two frames back is the same body's previous frame (a duplicate), four back the one
  // before it (out of order).
  CHECK(corruptor.add(window(ByteFault::WrongSequence, 0, 40 * kPeriodUs, 2, 1)) == Status::Ok);
  CHECK(corruptor.add(window(ByteFault::WrongSequence, 40 * kPeriodUs, 80 * kPeriodUs, 4, 1)) == Status::Ok);
  stream(80);
  UNSIGNED_LONGS_EQUAL(80, delivered.size());  // every frame itself got through, once
  CHECK_EQUAL(38u, link->parser_counters().duplicates);    // frames 2..39 were preceded by a repeat
  CHECK_EQUAL(40u, link->parser_counters().out_of_order);  // frames 40..79
  UNSIGNED_LONGS_EQUAL(78, link->stats().frames_dropped);
  UNSIGNED_LONGS_EQUAL(0, link->parser_counters().stream_restarts);
  check_in_order();
}

TEST(SerialMocapFaults, NoCorruptedPoseGetsThroughAMixOfEveryKindOfCorruption) {
  const ByteFault kinds[] = {ByteFault::BitFlips,     ByteFault::DropBytes, ByteFault::InsertBytes,
                             ByteFault::GarbageBurst, ByteFault::Truncate,  ByteFault::BadCrc};
  const int amounts[] = {3, 4, 6, 60, 9, 1};
  for (int k = 0; k < 6; ++k) {
    CHECK(corruptor.add(window(kinds[k], 0, 1000 * kPeriodUs, amounts[k], 2 + k)) == Status::Ok);
  }
  stream(600);
  const std::uint32_t untouched = 600 - corruptor.counters().frames_hit;
  // Resynchronisation: the parser rescans after every false start, so almost every frame
  // the corruptor left alone is found (a false start that reads as an unknown message is
  // skipped by its length and may swallow one).
  CHECK(delivered.size() >= untouched * 95 / 100);
  CHECK(delivered.size() <= untouched);  // nothing spoiled was accepted
  const MavlinkCounters& c = link->parser_counters();
  CHECK(c.bad_crc > 100u);
  CHECK(c.garbage_bytes > 1000u);
  UNSIGNED_LONGS_EQUAL(c.bad_crc + c.bad_length + c.bad_header, link->stats().bad_frames);
  check_in_order();
}
