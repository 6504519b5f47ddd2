// The log's drain thread: rows and CAN frames pushed while it runs end up in its files, in
// the simulator's CSV columns and candump's log format, and what it cannot write is counted.
#include "firmware/robot/log_drain.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "CppUTest/TestHarness.h"
#include "firmware/loop/supervisor.hpp"
#include "firmware/robot/log_csv.hpp"

using namespace locopush;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  f.push_back(cur);
  return f;
}

std::vector<std::string> lines_of(const std::string& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

struct TempFile {
  std::string name;
  int fd = -1;
  TempFile() {
    char tmpl[] = "/tmp/locopush_log_drain_XXXXXX";
    fd = mkstemp(tmpl);
    name = tmpl;
  }
  ~TempFile() {
    if (fd >= 0) ::close(fd);
    ::unlink(name.c_str());
  }
};

loop::LogRow row_for(int i) {
  loop::LogRow r;
  r.t_us = 1000 * static_cast<std::int64_t>(i);
  r.mode = static_cast<std::uint8_t>(loop::Mode::Push);
  r.has_fault = i % 2;
  r.fault = static_cast<std::uint8_t>(loop::Fault::MocapStale);
  r.contacts = static_cast<std::uint8_t>(i % 16);
  r.box_x = 0.25f * static_cast<float>(i);
  r.grf[2] = 40.0f + static_cast<float>(i % 7);  // grf_fr_z
  r.stage1_status = i % 3 == 0 ? 0 : 255;
  r.stage1_us = i % 3 == 0 ? 123.0f : 0.0f;
  return r;
}

int column(const std::vector<std::string>& header, const char* name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

TEST_GROUP(LogDrain) {
  // Static: the drain holds its thread's stack (256 KiB) and the ring its rows.
  static robot::LogDrain& drain() {
    static robot::LogDrain d;
    return d;
  }
  void teardown() override { drain().stop(); }
};

TEST(LogDrain, RowsPushedWhileItRunsAreInTheFileAndParseBack) {
  static loop::LogRing<64> ring;
  TempFile f;
  drain().attach(ring);
  robot::LogDrainConfig c;
  c.csv_fd = f.fd;
  c.period_ms = 1;
  LONGS_EQUAL(static_cast<int>(robot::DrainStatus::Ok), static_cast<int>(drain().start(c)));
  constexpr int kRows = 300;  // more than the ring holds: the drain must empty it on the way
  int refused = 0;
  for (int i = 0; i < kRows; ++i) {
    while (!ring.push(row_for(i))) {
      ++refused;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  drain().stop();
  LONGS_EQUAL(refused, ring.dropped());

  const std::vector<std::string> lines = lines_of(f.name);
  LONGS_EQUAL(kRows + 1, lines.size());
  const std::vector<std::string> header = split(lines[0]);
  LONGS_EQUAL(robot::kLogCsvColumns, header.size());
  const int t = column(header, "t_s"), mode = column(header, "mode"), fault = column(header, "fault"),
            contacts = column(header, "contacts"), box_x = column(header, "box_x"),
            grf = column(header, "grf_fr_z"), s1 = column(header, "stage1_status"), s1us = column(header, "stage1_us"),
            truth = column(header, "true_box_x"), fell = column(header, "fell");
  CHECK(t == 0 && mode >= 0 && fault >= 0 && contacts >= 0 && box_x >= 0 && grf >= 0 && s1 >= 0 && s1us >= 0);
  CHECK(truth >= 0 && fell == robot::kLogCsvColumns - 1);
  for (int i = 0; i < kRows; ++i) {
    const std::vector<std::string> v = split(lines[i + 1]);
    LONGS_EQUAL(robot::kLogCsvColumns, v.size());
    DOUBLES_EQUAL(0.001 * i, std::atof(v[t].c_str()), 1e-9);
    STRCMP_EQUAL("push", v[mode].c_str());
    STRCMP_EQUAL(i % 2 ? "mocap_stale" : "", v[fault].c_str());
    LONGS_EQUAL(i % 16, std::atoi(v[contacts].c_str()));
    DOUBLES_EQUAL(0.25 * i, std::atof(v[box_x].c_str()), 1e-4 * (1 + 0.25 * i));
    DOUBLES_EQUAL(40.0 + i % 7, std::atof(v[grf].c_str()), 1e-9);
    STRCMP_EQUAL(i % 3 == 0 ? "0" : "", v[s1].c_str());
    DOUBLES_EQUAL(i % 3 == 0 ? 123.0 : 0.0, std::atof(v[s1us].c_str()), 1e-9);
    STRCMP_EQUAL("", v[truth].c_str());  // no ground truth on the robot
  }
  const robot::LogDrainStats& s = drain().stats();
  LONGS_EQUAL(kRows, s.rows);
  LONGS_EQUAL(0, s.write_errors);
  LONGS_EQUAL(0, s.rows_lost);
  CHECK(s.passes >= 1);
}

TEST(LogDrain, RowsTheRingDroppedAreCountedAndTheRestAreInTheFileInOrder) {
  static loop::LogRing<16> ring;  // tiny, and a producer that does not wait
  TempFile f;
  drain().attach(ring);
  robot::LogDrainConfig c;
  c.csv_fd = f.fd;
  c.period_ms = 2;
  CHECK(drain().start(c) == robot::DrainStatus::Ok);
  constexpr int kRows = 2000;
  std::vector<char> accepted(kRows, 0);
  for (int i = 0; i < kRows; ++i) {
    accepted[i] = ring.push(row_for(i)) ? 1 : 0;
    if (i % 8 == 7) std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  drain().stop();
  std::vector<double> want;
  for (int i = 0; i < kRows; ++i) {
    if (accepted[i]) want.push_back(0.001 * i);
  }
  const std::vector<std::string> lines = lines_of(f.name);
  LONGS_EQUAL(want.size() + 1, lines.size());
  LONGS_EQUAL(kRows - static_cast<long>(want.size()), ring.dropped());
  for (std::size_t k = 0; k < want.size(); ++k) DOUBLES_EQUAL(want[k], std::atof(lines[k + 1].c_str()), 1e-9);
  LONGS_EQUAL(want.size(), drain().stats().rows);
}

TEST(LogDrain, CanFramesGoToTheCandumpFileWithTheirBusNames) {
  static hal::CanLogRecord storage[64];
  static hal::CanLog can(storage, 64);
  static const char* names[2] = {"can0", "can4"};
  TempFile f;
  robot::LogDrainConfig c;
  c.can_fd = f.fd;
  c.can_log = &can;
  c.can_bus_names = names;
  c.can_buses = 2;
  c.can_wall_offset_us = 1700000000LL * 1000000;
  c.period_ms = 1;
  static robot::LogDrain can_drain;  // no ring attached: only CAN
  CHECK(can_drain.start(c) == robot::DrainStatus::Ok);
  for (int i = 0; i < 10; ++i) {
    hal::CanFrame fr;
    fr.id = 0x140u + static_cast<std::uint32_t>(i);
    fr.dlc = 2;
    fr.data[0] = 0xDE;
    fr.data[1] = static_cast<std::uint8_t>(i);
    CHECK(can.record(1000 * i + 7, static_cast<std::uint8_t>(i % 2), fr));
  }
  can_drain.stop();
  const std::vector<std::string> lines = lines_of(f.name);
  LONGS_EQUAL(10, lines.size());
  char want[96];
  for (int i = 0; i < 10; ++i) {
    std::snprintf(want, sizeof(want), "(1700000000.%06d) %s %03X#DE%02X", 1000 * i + 7, names[i % 2], 0x140 + i, i);
    STRCMP_EQUAL(want, lines[i].c_str());
  }
  LONGS_EQUAL(10, can_drain.stats().can_records);
}

TEST(LogDrain, RefusesToStartWithNothingToWriteABadPeriodOrAnUnwritableFile) {
  static loop::LogRing<16> ring;
  static robot::LogDrain fresh;  // no ring attached yet
  robot::LogDrainConfig c;
  CHECK(fresh.start(c) == robot::DrainStatus::NothingToDrain);
  TempFile f;
  c.csv_fd = f.fd;
  CHECK(fresh.start(c) == robot::DrainStatus::NothingToDrain);  // a CSV file but no ring
  fresh.attach(ring);
  c.period_ms = 0;
  CHECK(fresh.start(c) == robot::DrainStatus::BadConfig);
  c.period_ms = 10;
  const int ro = ::open(f.name.c_str(), O_RDONLY);
  c.csv_fd = ro;
  CHECK(fresh.start(c) == robot::DrainStatus::WriteFailed);
  CHECK_FALSE(fresh.running());
  ::close(ro);
}

TEST(LogDrain, AFailedWriteCountsTheRowsItLost) {
  static loop::LogRing<16> ring;
  TempFile f;
  drain().attach(ring);
  robot::LogDrainConfig c;
  const int ro = ::open(f.name.c_str(), O_RDONLY);
  c.csv_fd = ro;  // drain_now() without start(): no header, every write fails
  drain().configure(c);
  for (int i = 0; i < 5; ++i) CHECK(ring.push(row_for(i)));
  LONGS_EQUAL(5, drain().drain_now());
  LONGS_EQUAL(0, ring.size());
  LONGS_EQUAL(5, drain().stats().rows_lost);
  LONGS_EQUAL(0, drain().stats().rows);
  CHECK(drain().stats().write_errors >= 1);
  ::close(ro);
}
