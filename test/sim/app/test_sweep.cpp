// locopush_sweep's sampling and plan, and the contact_regained metric it judges runs by.
#include "test/sim/app/scenario.hpp"
#include "test/sim/app/sweep.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cmath>
#include <set>

using namespace locopush;
namespace sw = locopush::app::sweep;

namespace {

constexpr std::uint8_t kPush = static_cast<std::uint8_t>(loop::Mode::Push);
constexpr double kPi = 3.14159265358979323846;

// A straight push along +x at 0.2 m/s with the head on the rear face, except in [gap_from,
// gap_until) seconds.
std::vector<app::TickSample> push_with_gap(int n, double gap_from, double gap_until) {
  std::vector<app::TickSample> log(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    app::TickSample& s = log[static_cast<std::size_t>(i)];
    const double t = i * 1e-3;
    s.row.t_us = static_cast<std::int64_t>(i) * 1000;
    s.row.mode = kPush;
    s.row.ref_x = static_cast<float>(0.2 * t);
    s.row.ref_speed = 0.2f;
    s.row.stage1_status = 255;
    s.row.stage2_status = 255;
    s.truth.box_x_m = 0.2 * t;
    s.truth.head_active = !(t >= gap_from && t < gap_until);
    s.truth.head_face = static_cast<std::uint8_t>(sim::BoxFace::Rear);
  }
  return log;
}

app::MetricsInput far_path() {
  app::MetricsInput in;
  in.path = {{0.0, 0.0, 0.2}, {5.0, 0.0, 0.0}};
  return in;
}

double heading(const control::Waypoint& a, const control::Waypoint& b) {
  return std::atan2(b.y_m - a.y_m, b.x_m - a.x_m);
}

}  // namespace

TEST_GROUP(ContactRegained) {};

TEST(ContactRegained, ABreakThatEndsWithTheHeadBackOnTheBoxIsRegainedButNotKept) {
  const app::Metrics m = app::compute_metrics(push_with_gap(6000, 2.0, 3.0), far_path());
  CHECK_EQUAL(1, m.contact_breaks);
  CHECK_FALSE(m.contact_kept);
  CHECK_TRUE(m.contact_regained);
}

TEST(ContactRegained, ABreakThatLastsToTheEndIsNotRegained) {
  const app::Metrics m = app::compute_metrics(push_with_gap(6000, 4.0, 99.0), far_path());
  CHECK_FALSE(m.contact_kept);
  CHECK_FALSE(m.contact_regained);
}

TEST(ContactRegained, AShortFlickerAtTheEndIsNeitherABreakNorALoss) {
  const app::Metrics m = app::compute_metrics(push_with_gap(6000, 5.9, 99.0), far_path());
  CHECK_TRUE(m.contact_kept);
  CHECK_TRUE(m.contact_regained);
}

TEST_GROUP(SweepSampling) {};

TEST(SweepSampling, TheSameSeedAndIndexGiveTheSameRunAndAnotherSeedAnother) {
  sw::Settings s;
  s.yank_share = 0.5;
  const sw::RunSample a = sw::sample_run(s, 17), b = sw::sample_run(s, 17);
  CHECK_EQUAL(a.kind, b.kind);
  CHECK_EQUAL(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    CHECK_EQUAL(a.path[i].x_m, b.path[i].x_m);
    CHECK_EQUAL(a.path[i].y_m, b.path[i].y_m);
  }
  CHECK_EQUAL(a.box_mass_kg, b.box_mass_kg);
  CHECK_EQUAL(a.sensor_seed, b.sensor_seed);
  CHECK_EQUAL(a.yank_dx_m, b.yank_dx_m);
  s.seed = 2;
  const sw::RunSample c = sw::sample_run(s, 17);
  CHECK_TRUE(c.box_mass_kg != a.box_mass_kg || c.mu != a.mu || c.sensor_seed != a.sensor_seed);
}

TEST(SweepSampling, EveryValueStaysInItsRangeAndTheCornersWithinTheBound) {
  sw::Settings s;
  s.max_corner_deg = 40.0;
  int random = 0, scenarios = 0;
  std::set<std::string> kinds;
  std::set<std::size_t> segment_counts;
  double largest_corner = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const sw::RunSample r = sw::sample_run(s, i);
    CHECK_TRUE(r.box_mass_kg >= 2.0 && r.box_mass_kg <= 8.0);
    CHECK_TRUE(r.box_depth_m >= 0.3 && r.box_depth_m <= 0.6);
    CHECK_TRUE(r.box_width_m >= 0.3 && r.box_width_m <= 0.6);
    CHECK_TRUE(r.mu >= 0.2 && r.mu <= 0.7);
    CHECK_TRUE(r.mocap_latency_ms >= 5.0 && r.mocap_latency_ms <= 25.0);
    CHECK_TRUE(r.mocap_noise_m >= 0.0 && r.mocap_noise_m <= 0.003);
    CHECK_FALSE(r.yank);
    kinds.insert(r.kind);
    if (r.kind != "random") {
      ++scenarios;
      CHECK_TRUE(r.path_file.empty());
      continue;
    }
    ++random;
    segment_counts.insert(r.path.size() - 1);
    CHECK_EQUAL(r.path.size() - 2, r.corners_deg.size());
    DOUBLES_EQUAL(0.0, r.path[0].x_m, 0.0);  // the box starts at the origin, heading +x
    DOUBLES_EQUAL(0.0, heading(r.path[0], r.path[1]), 1e-9);
    for (std::size_t k = 0; k + 1 < r.path.size(); ++k) {
      const double len = std::hypot(r.path[k + 1].x_m - r.path[k].x_m, r.path[k + 1].y_m - r.path[k].y_m);
      CHECK_TRUE(len > 0.6 - 0.003 && len < 1.2 + 0.003);
      CHECK_TRUE(r.path[k].speed_mps >= 0.15 && r.path[k].speed_mps <= 0.3);
      if (k > 0) {
        const double turn = std::remainder(heading(r.path[k], r.path[k + 1]) - heading(r.path[k - 1], r.path[k]),
                                           2.0 * kPi) * 180.0 / kPi;
        DOUBLES_EQUAL(r.corners_deg[k - 1], turn, 0.5);  // the path file turns as the table says
        CHECK_TRUE(std::fabs(r.corners_deg[k - 1]) <= 40.0);
        largest_corner = std::max(largest_corner, std::fabs(turn));
      }
    }
    CHECK_EQUAL(0.0, r.path.back().speed_mps);
  }
  // A fifth of the runs are scenarios, all four of them; 3, 4 and 5 segments all occur, and
  // corners come near the bound.
  CHECK_TRUE(scenarios > 150 && scenarios < 250);
  CHECK_EQUAL(1000, random + scenarios);
  CHECK_EQUAL(5u, kinds.size());
  CHECK_EQUAL(3u, segment_counts.size());
  CHECK_TRUE(largest_corner > 38.0);
}

TEST(SweepSampling, AYankedBoxIsMovedForwardFarEnoughToClearTheHeadAfterItsTurn) {
  sw::Settings s;
  s.yank_share = 1.0;
  s.scenario_share = 0.0;
  for (int i = 0; i < 300; ++i) {
    const sw::RunSample r = sw::sample_run(s, i);
    CHECK_TRUE(r.yank);
    CHECK_TRUE(r.yank_at_s > 2.0 && r.yank_at_s < 2.0 + r.push_time_s);
    CHECK_TRUE(std::fabs(r.yank_deg) <= 90.0);
    CHECK_TRUE(r.duration_s > r.yank_at_s + 5.0);  // time left to recover
    // Along the path's heading at the yank, the shift exceeds how far the turned box's rear
    // reaches back.
    double left = r.yank_at_s - 2.0, h = 0.0;
    for (std::size_t k = 0; k + 1 < r.path.size(); ++k) {
      h = heading(r.path[k], r.path[k + 1]);
      left -= std::hypot(r.path[k + 1].x_m - r.path[k].x_m, r.path[k + 1].y_m - r.path[k].y_m) / r.path[k].speed_mps;
      if (left <= 0.0) break;
    }
    const double th = r.yank_deg * kPi / 180.0;
    const double back = 0.5 * r.box_depth_m * (std::fabs(std::cos(th)) - 1.0) + 0.5 * r.box_width_m * std::fabs(std::sin(th));
    const double forward = std::cos(h) * r.yank_dx_m + std::sin(h) * r.yank_dy_m;
    CHECK_TRUE(forward >= std::max(0.0, back) + 0.045);
  }
}

TEST_GROUP(SweepPlan) {};

TEST(SweepPlan, OneCommandPerRunAndControllerEachWithItsOwnFolder) {
  sw::Settings s;
  s.runs = 7;
  s.controllers = {"hmpc", "fixed"};
  s.sim = "/opt/bin/locopush_sim";
  s.plant = "mujoco";
  const sw::Plan p = sw::make_plan(s);
  CHECK_EQUAL(14u, p.jobs.size());
  std::set<std::string> dirs;
  for (const sw::Job& j : p.jobs) {
    dirs.insert(j.out_dir);
    CHECK_EQUAL(s.sim, j.argv[0]);
    const auto at = [&j](const std::string& opt) {
      const auto it = std::find(j.argv.begin(), j.argv.end(), opt);
      return it == j.argv.end() || it + 1 == j.argv.end() ? std::string() : *(it + 1);
    };
    CHECK_EQUAL(j.out_dir, at("--out"));
    CHECK_EQUAL(j.controller, at("--controller"));
    CHECK_EQUAL("mujoco", at("--plant"));
    CHECK_EQUAL("0.05", at("--success-tol"));
    const sw::RunSample& r = p.runs[static_cast<std::size_t>(j.run)];
    CHECK_EQUAL(std::to_string(r.sensor_seed), at("--seed"));
    CHECK_EQUAL(r.kind == "random" ? r.path_file : std::string(), at("--path"));
  }
  CHECK_EQUAL(14u, dirs.size());
}

TEST(SweepPlan, TheSampledBoxIsCheckedNotTheOneTheFirmwareIsTold) {
  // The check takes the sampled box alone: what a run's firmware is told (--assumed-*) is not
  // an input. A box 0.3 m deep at mu 0.6, pushed at the head's 0.3 m height, has its centre of
  // pressure at about 0.3 x 0.6 = 0.18 m ahead of its centre, beyond the 0.15 m to its front edge.
  sw::Settings s;
  s.runs = 1;
  sw::RunSample r = sw::sample_run(s, 0);
  r.box_mass_kg = 5.0;
  r.box_depth_m = 0.3;
  r.box_width_m = 0.4;
  r.mu = 0.6;
  CHECK_TRUE(sw::true_box_check(r) == control::PushCheck::TipsUnderPush);
  r.mu = 0.3;  // 0.3 x 0.3 = 0.09 m: well inside
  CHECK_TRUE(sw::true_box_check(r) == control::PushCheck::Ok);
}

TEST(SweepPlan, ShellQuotingOnlyWhereAShellNeedsIt) {
  CHECK_EQUAL(std::string("a --out runs/0001/hmpc 0.4x0.5"), sw::shell_join({"a", "--out", "runs/0001/hmpc", "0.4x0.5"}));
  CHECK_EQUAL(std::string("'my dir/sim' 'it'\\''s' ''"), sw::shell_join({"my dir/sim", "it's", ""}));
}
