// The CAN traffic ring and its candump -l lines.
#include "hal/can/can_log.hpp"

#include <CppUTest/TestHarness.h>

#include <unistd.h>
#include <string>
#include <thread>
#include <vector>

using namespace locopush::hal;

namespace {

CanLogRecord record(TimeUs t, std::uint8_t bus, std::uint32_t id,
                    std::initializer_list<unsigned> bytes) {
  CanLogRecord r;
  r.stamp_us = t;
  r.bus = bus;
  r.frame.id = id;
  for (unsigned b : bytes) r.frame.data[r.frame.dlc++] = static_cast<std::uint8_t>(b);
  return r;
}

std::string line_of(const CanLogRecord& r, const char* bus, TimeUs offset = 0) {
  char buf[kCandumpLineMax];
  const std::size_t n = format_candump_line(r, bus, offset, buf, sizeof(buf));
  return std::string(buf, n);
}

}  // namespace

TEST_GROUP(CanLog) {
  CanLogRecord storage[8];
  CanLog log{storage, 8};
};

TEST(CanLog, FormatsAStandardFrameAsCandumpDoes) {
  STRCMP_EQUAL(
      "(1700000000.123456) can0 123#DEADBEEF\n",
      line_of(record(123456, 0, 0x123, {0xDE, 0xAD, 0xBE, 0xEF}), "can0", 1700000000LL * 1000000)
          .c_str());
}

TEST(CanLog, PadsIdsAndMicroseconds) {
  STRCMP_EQUAL("(0.000042) can3 001#\n", line_of(record(42, 3, 0x001, {}), "can3").c_str());
  STRCMP_EQUAL(
      "(12.000000) can1 000#0280007FF800\n",
      line_of(record(12000000, 1, 0x000, {0x02, 0x80, 0x00, 0x7F, 0xF8, 0x00}), "can1").c_str());
}

TEST(CanLog, FormatsExtendedRemoteAndErrorFrames) {
  STRCMP_EQUAL("(0.000001) can0 1ABCDEF0#11\n",
               line_of(record(1, 0, 0x1ABCDEF0 | kCanEffFlag, {0x11}), "can0").c_str());
  CanLogRecord rtr = record(1, 0, 0x7FF | kCanRtrFlag, {});
  STRCMP_EQUAL("(0.000001) can0 7FF#R\n", line_of(rtr, "can0").c_str());
  STRCMP_EQUAL("(0.000001) can2 20000040#0000000000000000\n",
               line_of(record(1, 2, kCanErrFlag | 0x40, {0, 0, 0, 0, 0, 0, 0, 0}), "can2").c_str());
}

TEST(CanLog, RefusesABufferTooSmall) {
  char small[10];
  UNSIGNED_LONGS_EQUAL(
      0, format_candump_line(record(1, 0, 0x123, {1, 2, 3}), "can0", 0, small, sizeof(small)));
}

TEST(CanLog, DropsAndCountsWhenFullAndKeepsTheOldest) {
  CanFrame f;
  for (int i = 0; i < 10; ++i) log.record(i, 0, f);
  UNSIGNED_LONGS_EQUAL(8, log.size());
  UNSIGNED_LONGS_EQUAL(2, log.dropped());
  CanLogRecord r;
  CHECK_TRUE(log.pop(r));
  LONGS_EQUAL(0, r.stamp_us);
}

TEST(CanLog, RejectsACapacityThatIsNoPowerOfTwo) {
  CanLog odd{storage, 6};
  CHECK_FALSE(odd.record(0, 0, CanFrame{}));
  UNSIGNED_LONGS_EQUAL(1, odd.dropped());
}

TEST(CanLog, DrainsIntoAFileDescriptor) {
  int p[2];
  CHECK(::pipe(p) == 0);
  const CanLogRecord a = record(1000001, 0, 0x001, {0xFF});
  const CanLogRecord b = record(1000002, 4, 0x101, {0x01, 0x02});
  const CanLogRecord c = record(1000003, 9, 0x002, {});
  log.record(a.stamp_us, a.bus, a.frame);
  log.record(b.stamp_us, b.bus, b.frame);
  log.record(c.stamp_us, c.bus, c.frame);
  const char* names[] = {"can0", "can1", "can2", "can3", "can4"};
  LONGS_EQUAL(2, log.drain(p[1], names, 5, 0, 2));
  LONGS_EQUAL(1, log.drain(p[1], names, 5, 0, 100));
  ::close(p[1]);
  char buf[512];
  const ssize_t n = ::read(p[0], buf, sizeof(buf));
  ::close(p[0]);
  STRCMP_EQUAL("(1.000001) can0 001#FF\n(1.000002) can4 101#0102\n(1.000003) can? 002#\n",
               std::string(buf, n > 0 ? static_cast<std::size_t>(n) : 0).c_str());
}

TEST(CanLog, CarriesFramesBetweenTwoThreadsInOrder) {
  static CanLogRecord big[1024];
  CanLog ring{big, 1024};
  constexpr int kFrames = 100000;
  std::vector<TimeUs> seen;
  std::thread consumer([&] {
    CanLogRecord r;
    while (static_cast<int>(seen.size()) + static_cast<int>(ring.dropped()) < kFrames) {
      if (ring.pop(r)) seen.push_back(r.stamp_us);
    }
  });
  for (int i = 0; i < kFrames; ++i) ring.record(i, 0, CanFrame{});
  consumer.join();
  for (std::size_t i = 1; i < seen.size(); ++i) CHECK(seen[i] > seen[i - 1]);
  UNSIGNED_LONGS_EQUAL(kFrames, seen.size() + ring.dropped());
}
