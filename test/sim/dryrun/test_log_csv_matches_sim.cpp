// The robot's log rows (firmware/robot/log_csv) against the simulator's log.csv writer
// (test/sim/app, write_log_csv): the same header, byte for byte, and for the same firmware
// row the same text in every firmware column; the ground-truth columns, which the robot
// does not have, are empty in the robot's rows.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include "CppUTest/TestHarness.h"
#include "firmware/robot/log_csv.hpp"
#include "test/sim/app/scenario.hpp"

using namespace locopush;

namespace {

std::vector<std::string> read_lines(const std::string& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) out.push_back(line + "\n");
  return out;
}

// The text up to and including the n-th comma.
std::string first_fields(const std::string& line, int n) {
  std::size_t at = 0;
  for (int i = 0; i < n; ++i) {
    at = line.find(',', at);
    if (at == std::string::npos) return line;
    ++at;
  }
  return line.substr(0, at);
}

// x * f, but extremes (infinite, NaN, near FLT_MAX or FLT_MIN) unscaled: no FP flags raised.
float scaled(float x, float f) {
  const float a = std::fabs(x);
  return std::isfinite(x) && a < 1e30f && (a == 0.0f || a > 1e-30f) ? x * f : x;
}

// Rows with every kind of value the writers format differently: statuses not run (255) and
// run, faults, NaN and infinity, large and tiny floats, negative time stamps' neighbours.
std::vector<loop::LogRow> varied_rows() {
  std::vector<loop::LogRow> rows;
  const float specials[] = {0.0f, -0.0f, 1.0f / 3.0f, -12345.678f, 3.4e38f, 1.2e-38f,
                            std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(), 0.000123456f};
  for (int i = 0; i < 40; ++i) {
    loop::LogRow r;
    r.t_us = 1000 * i + (i % 3 == 0 ? 999 : 0) + (i == 39 ? 123456789012LL : 0);
    r.mode = static_cast<std::uint8_t>(i % loop::kModeCount);
    r.has_fault = i % 2;
    r.fault = static_cast<std::uint8_t>(i % loop::kFaultCount);
    r.contacts = static_cast<std::uint8_t>(i % 16);
    r.head_on_face = i % 2;
    r.stage1_status = i % 3 == 0 ? 255 : static_cast<std::uint8_t>(i % 4);
    r.stage2_status = i % 5 == 0 ? 255 : static_cast<std::uint8_t>(i % 3);
    r.stage1_iterations = static_cast<std::uint8_t>(i * 7);
    r.stage2_iterations = static_cast<std::uint8_t>(i * 11);
    float* all[] = {&r.stage1_us, &r.stage2_us, &r.box_x, &r.box_y, &r.box_yaw, &r.box_vx, &r.box_vy,
                    &r.box_yaw_rate, &r.box_tilt, &r.ref_x, &r.ref_y, &r.ref_yaw, &r.ref_speed, &r.f_c, &r.d};
    int k = i;
    for (float* p : all) *p = scaled(specials[k++ % 10], 1.0f + 0.01f * static_cast<float>(i));
    for (int j = 0; j < 3; ++j) {
      r.robot_p[j] = specials[(k + j) % 10];
      r.robot_rpy[j] = scaled(specials[(k + 3 + j) % 10], 0.5f);
      r.robot_v[j] = scaled(specials[(k + 6 + j) % 10], -2.0f);
      r.robot_ref_p[j] = scaled(specials[(k + 1 + j) % 10], 1.1f);
    }
    for (int j = 0; j < 12; ++j) r.grf[j] = scaled(specials[(i + j) % 10], 10.0f);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST_GROUP(LogCsvMatchesSimulator){};

TEST(LogCsvMatchesSimulator, SameHeaderAndTheSameTextInEveryFirmwareColumn) {
  app::RunResult run;
  for (const loop::LogRow& r : varied_rows()) {
    app::TickSample s;
    s.row = r;
    s.truth.box_x_m = 1.5;  // truth present in the simulator's rows only
    s.truth.fell = true;
    run.samples.push_back(s);
  }
  char name[] = "/tmp/locopush_sim_log_XXXXXX";
  const int fd = mkstemp(name);
  CHECK(fd >= 0);
  ::close(fd);
  CHECK(app::write_log_csv(name, run));
  const std::vector<std::string> sim = read_lines(name);
  ::unlink(name);
  LONGS_EQUAL(run.samples.size() + 1, sim.size());

  char line[robot::kLogCsvLineMax];
  const std::size_t n = robot::format_log_csv_header(line, sizeof(line));
  CHECK(n > 0);
  STRCMP_EQUAL(sim[0].c_str(), line);

  const std::string empty_truth = std::string(robot::kLogCsvTruthColumns - 1, ',') + "\n";
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    CHECK(robot::format_log_csv_row(run.samples[i].row, line, sizeof(line)) > 0);
    const std::string mine = line;
    const std::string fw = first_fields(mine, robot::kLogCsvFirmwareColumns);
    STRCMP_EQUAL(first_fields(sim[i + 1], robot::kLogCsvFirmwareColumns).c_str(), fw.c_str());
    STRCMP_EQUAL(empty_truth.c_str(), mine.substr(fw.size()).c_str());
  }
}

TEST(LogCsvMatchesSimulator, ABufferTooSmallGivesNothingRatherThanAPartialLine) {
  loop::LogRow r = varied_rows()[4];
  char line[robot::kLogCsvLineMax];
  const std::size_t n = robot::format_log_csv_row(r, line, sizeof(line));
  CHECK(n > 10);
  char small[robot::kLogCsvLineMax];
  LONGS_EQUAL(0, robot::format_log_csv_row(r, small, n));  // no room for the NUL
  LONGS_EQUAL(n, robot::format_log_csv_row(r, small, n + 1));
  LONGS_EQUAL(0, robot::format_log_csv_header(small, 20));
}
