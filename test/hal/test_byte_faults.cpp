// The simulation's corruption injector does to each frame what its window says, only inside
// the window, and the same again for the same seed.
#include "hal/sim/byte_faults.hpp"

#include "mavlink_test_support.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <bitset>
#include <vector>

using namespace locopush::hal;
using locopush::hal::sim::ByteFault;
using locopush::hal::sim::ByteFaultWindow;
using locopush::hal::sim::FrameCorruptor;
using locopush::testing::frame_bytes;
using locopush::testing::mocap;

namespace {

ByteFaultWindow window(ByteFault kind, int amount, int every = 1) {
  ByteFaultWindow w;
  w.kind = kind;
  w.from_us = 1000;
  w.until_us = 2000;
  w.amount = amount;
  w.every = every;
  return w;
}

bool contains(const std::vector<std::uint8_t>& hay, const std::vector<std::uint8_t>& needle,
              std::size_t at) {
  return hay.size() >= at + needle.size() && std::equal(needle.begin(), needle.end(), hay.begin() + at);
}

}  // namespace

TEST_GROUP(FrameCorruptor) {
  FrameCorruptor c{3};
  std::vector<std::uint8_t> frame = frame_bytes(mocap(1, 5, 123456, 1.5f, -2.0f, 0.25f));

  std::vector<std::uint8_t> pass(TimeUs t, const std::vector<std::uint8_t>& in) {
    std::vector<std::uint8_t> out(FrameCorruptor::kMaxOutput);
    out.resize(c.pass(t, in.data(), in.size(), out.data()));
    return out;
  }
  std::vector<std::uint8_t> pass(TimeUs t) { return pass(t, frame); }
};

TEST(FrameCorruptor, LeavesFramesOutsideItsWindowsAlone) {
  CHECK(c.add(window(ByteFault::BitFlips, 8)) == Status::Ok);
  CHECK(pass(999) == frame);
  CHECK(pass(2000) == frame);
  CHECK_FALSE(pass(1000) == frame);
  UNSIGNED_LONGS_EQUAL(3, c.counters().frames);
  UNSIGNED_LONGS_EQUAL(1, c.counters().frames_hit);
}

TEST(FrameCorruptor, FlipsBitsAndKeepsTheLength) {
  CHECK(c.add(window(ByteFault::BitFlips, 1)) == Status::Ok);
  const std::vector<std::uint8_t> out = pass(1500);
  CHECK_EQUAL(frame.size(), out.size());
  std::size_t flipped = 0;
  for (std::size_t i = 0; i < out.size(); ++i) flipped += std::bitset<8>(out[i] ^ frame[i]).count();
  UNSIGNED_LONGS_EQUAL(1, flipped);
}

TEST(FrameCorruptor, DropsAndInsertsBytes) {
  CHECK(c.add(window(ByteFault::DropBytes, 4)) == Status::Ok);
  CHECK_EQUAL(frame.size() - 4, pass(1500).size());
  c.clear();
  CHECK(c.add(window(ByteFault::InsertBytes, 6)) == Status::Ok);
  const std::vector<std::uint8_t> out = pass(1500);
  CHECK_EQUAL(frame.size() + 6, out.size());
  // The frame's bytes are all still there, in order.
  std::size_t k = 0;
  for (std::size_t i = 0; i < out.size() && k < frame.size(); ++i) k += out[i] == frame[k];
  CHECK_EQUAL(frame.size(), k);
}

TEST(FrameCorruptor, PutsAGarbageBurstWithAFalseMagicBeforeTheFrame) {
  CHECK(c.add(window(ByteFault::GarbageBurst, 30)) == Status::Ok);
  const std::vector<std::uint8_t> out = pass(1500);
  CHECK_EQUAL(frame.size() + 30, out.size());
  CHECK_TRUE(contains(out, frame, 30));
  CHECK_TRUE(std::find(out.begin(), out.begin() + 30, kMavlinkV2Magic) != out.begin() + 30);
}

TEST(FrameCorruptor, TruncatesAFrameButKeepsItsStart) {
  CHECK(c.add(window(ByteFault::Truncate, 7)) == Status::Ok);
  const std::vector<std::uint8_t> out = pass(1500);
  CHECK_EQUAL(frame.size() - 7, out.size());
  CHECK_TRUE(contains(frame, out, 0));
  c.clear();
  CHECK(c.add(window(ByteFault::Truncate, FrameCorruptor::kMaxAmount)) == Status::Ok);
  CHECK_EQUAL(1u, pass(1500, {0xFD, 0x01, 0x02}).size());  // the magic stays
}

TEST(FrameCorruptor, InvertsTheCrcAndNothingElse) {
  CHECK(c.add(window(ByteFault::BadCrc, 1)) == Status::Ok);
  const std::vector<std::uint8_t> out = pass(1500);
  const std::size_t crc_at = kMavlinkHeaderLength + frame[1];
  CHECK_EQUAL(frame.size(), out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (i == crc_at || i == crc_at + 1) {
      CHECK_EQUAL(static_cast<std::uint8_t>(~frame[i]), out[i]);
    } else {
      CHECK_EQUAL(frame[i], out[i]);
    }
  }
}

TEST(FrameCorruptor, RepeatsTheFrameSentSomeFramesEarlier) {
  const std::vector<std::uint8_t> first = frame_bytes(mocap(1, 1, 10));
  const std::vector<std::uint8_t> second = frame_bytes(mocap(2, 1, 10));
  CHECK(c.add(window(ByteFault::WrongSequence, 2)) == Status::Ok);
  CHECK(pass(100, first) == first);  // before the window: kept as history
  CHECK(pass(200, second) == second);
  const std::vector<std::uint8_t> out = pass(1500);
  CHECK_EQUAL(first.size() + frame.size(), out.size());
  CHECK_TRUE(contains(out, first, 0));
  CHECK_TRUE(contains(out, frame, first.size()));
}

TEST(FrameCorruptor, HitsOneFrameInEveryN) {
  CHECK(c.add(window(ByteFault::BadCrc, 1, 4)) == Status::Ok);
  int hit = 0;
  for (int i = 0; i < 20; ++i) hit += pass(1000 + 10 * i) != frame;
  LONGS_EQUAL(5, hit);
}

TEST(FrameCorruptor, RepeatsItselfForTheSameSeed) {
  FrameCorruptor a{11}, b{11};
  const ByteFaultWindow w = window(ByteFault::InsertBytes, 5);
  CHECK(a.add(w) == Status::Ok);
  CHECK(b.add(w) == Status::Ok);
  std::vector<std::uint8_t> out_a(FrameCorruptor::kMaxOutput), out_b(FrameCorruptor::kMaxOutput);
  for (int i = 0; i < 10; ++i) {
    const std::size_t na = a.pass(1500, frame.data(), frame.size(), out_a.data());
    const std::size_t nb = b.pass(1500, frame.data(), frame.size(), out_b.data());
    CHECK_EQUAL(na, nb);
    CHECK_TRUE(std::equal(out_a.begin(), out_a.begin() + na, out_b.begin()));
  }
}

TEST(FrameCorruptor, RefusesMalformedWindowsAndMoreThanItHoldsRoomFor) {
  ByteFaultWindow w = window(ByteFault::BitFlips, 0);
  CHECK(c.add(w) == Status::BadConfig);
  w.amount = FrameCorruptor::kMaxAmount + 1;
  CHECK(c.add(w) == Status::BadConfig);
  w = window(ByteFault::BitFlips, 1, 0);
  CHECK(c.add(w) == Status::BadConfig);
  w = window(ByteFault::BitFlips, 1);
  w.until_us = w.from_us - 1;
  CHECK(c.add(w) == Status::BadConfig);
  w = window(ByteFault::BitFlips, 1);
  for (int i = 0; i < FrameCorruptor::kMaxWindows; ++i) CHECK(c.add(w) == Status::Ok);
  CHECK(c.add(w) == Status::BadConfig);
}

TEST(FrameCorruptor, NeverWritesPastItsOutputBound) {
  // Everything that lengthens a frame, twice, at its largest amount, on the largest frame:
  // more than the output bound, so some of it must be refused.
  std::vector<std::uint8_t> big(FrameCorruptor::kMaxFrame, 0x55);
  big[0] = kMavlinkV2Magic;
  big[1] = 255;
  for (ByteFault k : {ByteFault::WrongSequence, ByteFault::GarbageBurst, ByteFault::InsertBytes}) {
    CHECK(c.add(window(k, k == ByteFault::WrongSequence ? 1 : FrameCorruptor::kMaxAmount)) == Status::Ok);
    CHECK(c.add(window(k, k == ByteFault::WrongSequence ? 2 : FrameCorruptor::kMaxAmount)) == Status::Ok);
  }
  for (int i = 0; i < 3; ++i) pass(100, big);  // history for WrongSequence
  std::vector<std::uint8_t> out(FrameCorruptor::kMaxOutput + 64, 0xEE);
  const std::size_t n = c.pass(1500, big.data(), big.size(), out.data());
  CHECK(n <= FrameCorruptor::kMaxOutput);
  CHECK(n >= 2 * FrameCorruptor::kMaxFrame);  // the repeat and the frame itself did fit
  for (std::size_t i = FrameCorruptor::kMaxOutput; i < out.size(); ++i) CHECK_EQUAL(0xEE, out[i]);
}
