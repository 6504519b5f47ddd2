// The unchanged firmware (loop::DefaultFirmware) on the MuJoCo plant through sim::ClosedLoop:
// it stands up and balances, a sensor fault is handled as on the SRBD plant, and S1 (straight,
// hierarchical MPC, mu 0.5) succeeds within the targets with no heap calls in the loop.
#include "firmware/model/leg_kinematics.hpp"
#include "test/sim/app/scenario.hpp"
#include "test/sim/closed_loop.hpp"
#include "test/sim/mujoco/mujoco_plant.hpp"

#include <CppUTest/TestHarness.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <Eigen/LU>

using namespace locopush;
using loop::Mode;

namespace {

constexpr hal::TimeUs kSecond = 1000000;

sim::ClosedLoopConfig mujoco_config(double gap_m) {
  sim::ClosedLoopConfig c;
  c.make_plant = sim::mujoco_plant_factory(sim::MujocoSettings{});
  c.plant.initial.box_gap_m = gap_m;
  const double box_x = 0.25 + 0.03 + gap_m + 0.2;
  const control::Waypoint w[2] = {{box_x, 0.0, 0.0}, {box_x + 5.0, 0.0, 0.0}};
  c.path.set(w, 2);
  c.firmware.supervisor.overrun_limit = 64;  // a shared host's CPU time decides nothing here
  c.firmware.supervisor.overrun_window_ticks = 1;
  return c;
}

void advance(sim::ClosedLoop& loop, hal::TimeUs until) {
  loop::LogRow row;
  while (loop.now_us() < until) {
    loop.tick();
    while (loop.firmware().log().pop(row)) {
    }
  }
}

}  // namespace

TEST_GROUP(MujocoClosedLoop){};

TEST(MujocoClosedLoop, TheFirmwareStandsUpAndBalancesAtTheStandHeight) {
  sim::ClosedLoop loop(mujoco_config(1.0));
  CHECK_TRUE(loop.config_error() == nullptr);
  STRCMP_EQUAL("mujoco", loop.plant().kind());
  advance(loop, 100000);
  CHECK(loop.firmware().mode() == Mode::StandUp);
  advance(loop, 2 * kSecond);  // balancing since about 1.5 s; it walks to the box from 2.1 s
  CHECK(loop.firmware().mode() == Mode::Balance);
  const sim::PlantTruth& t = loop.plant().truth();
  // The stand height within 1 cm (the SRBD model's 12 kg carry a 13.74 kg robot: about 5 mm
  // low), level within 3 degrees (the legs put the robot's centre of mass 9 mm behind the
  // trunk origin the SRBD model balances: about 1.8 degrees nose up).
  DOUBLES_EQUAL(0.30, t.trunk.position_w.z(), 0.01);
  CHECK_TRUE(t.trunk.orientation.toRotationMatrix()(2, 2) > std::cos(3.0 * 3.14159265 / 180.0));
  CHECK_TRUE(std::hypot(t.trunk.position_w.x(), t.trunk.position_w.y()) < 0.03);
  CHECK_FALSE(t.fell);
  CHECK_TRUE(loop.all_commands_valid());
}

TEST(MujocoClosedLoop, AModelFileThatBreaksTheContractIsAConfigErrorNamingWhatIsMissing) {
  sim::ClosedLoopConfig c = mujoco_config(1.0);
  sim::MujocoSettings s;
  s.model_file = "/nonexistent/robot.xml";
  c.make_plant = sim::mujoco_plant_factory(s);
  sim::ClosedLoop loop(c);
  CHECK_TRUE(loop.config_error() != nullptr);
  STRCMP_CONTAINS("/nonexistent/robot.xml: cannot open the file", loop.config_error());
}

TEST(MujocoClosedLoop, ANaNInTheImuIsRejectedAndCountedAsOnTheSrbdPlant) {
  sim::ClosedLoopConfig c = mujoco_config(1.0);
  c.plant.imu.nan_at_us = 2500000;
  sim::ClosedLoop loop(c);
  advance(loop, 3 * kSecond);
  UNSIGNED_LONGS_EQUAL(1, loop.firmware().counters().imu_rejected);
  CHECK(loop.firmware().mode() != Mode::Damping);
  CHECK_FALSE(loop.plant().truth().fell);
}

TEST(MujocoClosedLoop, TheHierarchicalMpcPushesS1AtMu05WithinTheTargets) {
  app::RunSpec spec;
  spec.scenario = app::Scenario::Straight;
  spec.controller = loop::ControllerKind::Hmpc;
  spec.box_mu = 0.5;
  spec.plant = "mujoco";
  const app::RunResult r = app::run(spec);
  CHECK_TRUE_TEXT(r.ok, r.error.c_str());
  STRCMP_EQUAL("mujoco", r.plant.c_str());
  const app::Metrics& m = r.metrics;
  CHECK_TRUE(m.success);
  CHECK_TRUE(m.contact_kept);
  CHECK_FALSE(m.fell);
  CHECK_TRUE(m.rms_pos_err_m < 0.03);
  CHECK_TRUE(m.rms_heading_err_deg < 3.0);
  LONGS_EQUAL(0, m.heap_allocs_after_init);
  UNSIGNED_LONGS_EQUAL(0, r.invalid_command_ticks);
  // The trot holds the trunk level across: a1.xml's trunk carries its mass 4.1 mm to the
  // left, and with stage 2's lever arms about the trunk origin the push rolled 2.0 degrees to
  // that side on the mean (0.4 with them about the centre of mass).
  double roll_sum = 0.0;
  int pushing = 0;
  for (const app::TickSample& s : r.samples) {
    if (static_cast<Mode>(s.row.mode) != Mode::Push) continue;
    roll_sum += s.row.robot_rpy[0];
    ++pushing;
  }
  CHECK_TRUE(pushing > 5000);
  const double mean_roll = roll_sum / pushing;
  std::printf("\n  MuJoCo S1 at mu 0.5: mean roll while pushing %.2f deg", mean_roll * 57.2958);
  CHECK_TRUE(std::fabs(mean_roll) < 0.015);
}

namespace {

// S1 on MuJoCo with a box 0.3 m deep at `mu`, the firmware told mu 0.45 (which it accepts),
// for 30 s: long enough for a robot held pressed against a leaning box, or let go with four
// feet down, to fall (it did 20-30 s later; docs/loop.md).
app::RunResult tipping_run(double mu) {
  app::RunSpec spec;
  spec.scenario = app::Scenario::Straight;
  spec.controller = loop::ControllerKind::Hmpc;
  spec.plant = "mujoco";
  spec.box_depth_m = 0.3;
  spec.box_mu = mu;
  spec.assumed_box_mu = 0.45;
  spec.duration_s = 30.0;
  return app::run(spec);
}

double largest_lean(const app::RunResult& r) {
  double lean = 0.0;
  for (const app::TickSample& s : r.samples) lean = std::max(lean, static_cast<double>(s.row.box_tilt));
  return lean;
}

}  // namespace

TEST(MujocoClosedLoop, ABoxThatTipsAtTheHeadsHeightIsLetGoAndPushedToTheEndWithTheTrunkLowered) {
  // At mu 0.56, pushed at the head's 0.3 m height the box turns over its front edge (the
  // pushability check's ratio 1.15); at the lower push's 0.25 m the ratio is 0.95. The firmware
  // must see it lean, stop, step back so that it stands free, lower the trunk, and push it to
  // the end. Without the box_tipping verdict the box ends on its side.
  const app::RunResult r = tipping_run(0.56);
  CHECK_TRUE_TEXT(r.ok, r.error.c_str());
  UNSIGNED_LONGS_EQUAL(1, r.box_tips);
  CHECK_TRUE(r.push_lowered);
  DOUBLES_EQUAL(loop::FirmwareConfig{}.robot.low_push_height_m, r.final_trunk_height_m, 1e-12);
  CHECK_EQUAL(1, r.recoveries);
  CHECK_TRUE(r.metrics.arrived);
  CHECK_FALSE(r.metrics.fell);
  // Pushed low it leans no further than pushes at the stand height that deliver their box
  // (2.4 degrees at most in the 200-run sweep).
  double low_lean = 0.0;
  for (const app::TickSample& s : r.samples) {
    if (static_cast<Mode>(s.row.mode) == Mode::Push && s.row.robot_ref_p[2] < 0.26f) {
      low_lean = std::max(low_lean, static_cast<double>(s.row.box_tilt));
    }
  }
  const double lean = largest_lean(r);
  std::printf("\n  MuJoCo S1, 0.3 m box at mu 0.56 told 0.45: largest lean %.1f deg, %.1f deg pushed low, RMS error %.1f cm",
              lean * 57.2958, low_lean * 57.2958, r.metrics.rms_pos_err_m * 100.0);
  CHECK_TRUE(lean < 0.2);  // caught well before it turns over (about 37 degrees)
  CHECK_TRUE(std::fabs(r.samples.back().truth.box_yaw_rad) < 0.2);
  CHECK_TRUE(low_lean < 0.045);
  UNSIGNED_LONGS_EQUAL(0, r.invalid_command_ticks);
}

TEST(MujocoClosedLoop, ABoxThatTipsEvenPushedLowIsLeftStandingAndTheRobotWaits) {
  // At mu 0.7 the box tips at the lower push's 0.25 m as well (ratio 1.2): after the second
  // tip the robot lets it go again and holds for the operator, trotting in place.
  const app::RunResult r = tipping_run(0.7);
  CHECK_TRUE_TEXT(r.ok, r.error.c_str());
  UNSIGNED_LONGS_EQUAL(2, r.box_tips);
  CHECK_TRUE(r.push_lowered);
  CHECK_EQUAL(1, r.recoveries);
  CHECK_FALSE(r.metrics.fell);
  CHECK_FALSE(r.metrics.arrived);
  const app::TickSample& last = r.samples.back();
  CHECK(static_cast<Mode>(last.row.mode) == Mode::Hold);
  const double lean = largest_lean(r);
  std::printf("\n  MuJoCo S1, 0.3 m box at mu 0.7 told 0.45: largest lean %.1f deg, at the end %.2f deg", lean * 57.2958,
              static_cast<double>(last.row.box_tilt) * 57.2958);
  CHECK_TRUE(lean < 0.2);
  CHECK_TRUE(last.row.box_tilt < 0.01);  // it stands on its own again
  CHECK_FALSE(last.truth.head_active);
  CHECK_TRUE(std::fabs(last.truth.box_yaw_rad) < 0.2);
  UNSIGNED_LONGS_EQUAL(0, r.invalid_command_ticks);
}

TEST(MujocoClosedLoop, TheLegsMomentumObserverReadsMujocosGroundForces) {
  // S1 on MuJoCo, the firmware told the A1's legs: over 3 s of the push, the sum of the feet's
  // forces the observer reads against MuJoCo's contact forces on the feet, tick by tick.
  sim::ClosedLoopConfig c = mujoco_config(0.0);
  c.firmware.box_learning.balance = loop::BalanceModel::a1();
  sim::ClosedLoop loop(c);
  CHECK_TRUE(loop.config_error() == nullptr);
  advance(loop, 4 * kSecond);
  CHECK(loop.firmware().mode() == Mode::Push);
  const estimation::LegForceObserver& obs = loop.firmware().box_learning().leg_forces();
  double sum_err[3] = {}, sum_sq[3] = {}, sum_true[3] = {}, swing_err = 0.0, static_err_x = 0.0;
  int n = 0, swing_n = 0;
  loop::LogRow row;
  while (loop.now_us() < 7 * kSecond) {
    loop.tick();
    while (loop.firmware().log().pop(row)) {
    }
    const sim::PlantTruth& t = loop.plant().truth();
    const Eigen::Matrix3d& R = loop.firmware().robot_estimate().R_world_body;
    Eigen::Vector3d seen = Eigen::Vector3d::Zero(), truth = Eigen::Vector3d::Zero();
    const Eigen::Vector3d g_body = R.transpose() * Eigen::Vector3d(0.0, 0.0, -model::kGravity_mps2);
    for (int leg = 0; leg < 4; ++leg) {
      seen += R * obs.foot_force_body(leg);
      truth += t.feet[leg].force_w;
      if (t.feet[leg].force_w.z() > 0.0) {  // statics, on the feet MuJoCo has on the ground
        const model::Leg l = static_cast<model::Leg>(leg);
        const Eigen::Vector3d q(t.q_rad[3 * leg], t.q_rad[3 * leg + 1], t.q_rad[3 * leg + 2]);
        Eigen::Vector3d tau(t.tau_Nm[3 * leg], t.tau_Nm[3 * leg + 1], t.tau_Nm[3 * leg + 2]);
        tau += model::leg_gravity_torque(l, q, g_body);
        for (int k = 0; k < 3; ++k) {
          tau(k) -= model::a1::kJointFriction_Nm * std::clamp(t.dq_radps[3 * leg + k] / 0.1, -1.0, 1.0);
        }
        static_err_x -= (R * model::foot_jacobian(l, q).transpose().partialPivLu().solve(tau)).x();
      }
      if (t.feet[leg].force_w.norm() == 0.0) {
        swing_err += (R * obs.foot_force_body(leg)).norm();
        ++swing_n;
      }
    }
    static_err_x -= truth.x();
    for (int i = 0; i < 3; ++i) {
      sum_err[i] += seen(i) - truth(i);
      sum_sq[i] += (seen(i) - truth(i)) * (seen(i) - truth(i));
      sum_true[i] += truth(i);
    }
    ++n;
  }
  std::printf("\n  observer - MuJoCo, sum of the feet over %d ticks: mean x %.2f y %.2f z %.2f N (true %.1f %.1f %.1f N),"
              " rms x %.1f z %.1f N; swing feet mean %.2f N; statics on the feet in contact: mean x %.2f N",
              n, sum_err[0] / n, sum_err[1] / n, sum_err[2] / n, sum_true[0] / n, sum_true[1] / n, sum_true[2] / n,
              std::sqrt(sum_sq[0] / n), std::sqrt(sum_sq[2] / n), swing_err / swing_n, static_err_x / n);
  // Along the push the observer's sum is nearer the truth than statics, even statics told
  // which feet MuJoCo has on the ground (0.55 N against 1.99 N when measured); its weight is
  // within 4 N of the robot's 135 N (1.3 N).
  CHECK_TRUE(std::fabs(sum_err[0] / n) < 1.5);
  CHECK_TRUE(std::fabs(sum_err[0] / n) < 0.5 * std::fabs(static_err_x / n));
  CHECK_TRUE(std::fabs(sum_err[1] / n) < 1.5);
  CHECK_TRUE(std::fabs(sum_err[2] / n) < 4.0);
  CHECK_TRUE(swing_err / swing_n < 4.0);  // a foot in the air reads 1.75 N on average
}

TEST(MujocoClosedLoop, OnLegsWithMassTheBoxEstimateHelpsThePushItWasToldWrong) {
  // S3 with an 8 kg box at mu 0.3, the firmware told 5 kg at mu 0.5. Before the balance stopped
  // being held at stance changes and the mass needed a 3 N excitation (docs/model-notes.md),
  // MuJoCo read this box as 19.3 kg at mu 0.164 and pushed worse with the estimate (RMS 4.4 cm)
  // than without it (2.9 cm).
  app::RunSpec spec;
  spec.scenario = app::Scenario::QuarterCircle;
  spec.controller = loop::ControllerKind::Hmpc;
  spec.plant = "mujoco";
  spec.box_mass_kg = 8.0;
  spec.box_mu = 0.3;
  spec.assumed_box_mass_kg = 5.0;
  spec.assumed_box_mu = 0.5;
  const app::RunResult learned = app::run(spec);
  CHECK_TRUE_TEXT(learned.ok, learned.error.c_str());
  // Where the estimate ends depends on a handful of excited windows, which a thousandth of
  // the run's detail moves (one solve more or less at the iteration cap took this run from
  // 8.68 to 9.24 kg): the estimate is judged on the median of three runs whose mocap is 9, 10
  // and 11 ms late, each of which must push the box home.
  double mass[3], mu[3];
  for (int i = 0; i < 3; ++i) {
    app::RunSpec late = spec;
    late.mocap_latency_ms = 9.0 + i;
    const app::RunResult r = i == 1 ? learned : app::run(late);
    CHECK_TRUE_TEXT(r.ok, r.error.c_str());
    CHECK_TRUE(r.metrics.success);
    CHECK_TRUE(r.box_estimate_counters.updates > 100);
    mass[i] = r.box_estimate.mass_kg;
    mu[i] = r.box_estimate.mu;
  }
  spec.box_estimation = false;
  const app::RunResult told = app::run(spec);
  CHECK_TRUE_TEXT(told.ok, told.error.c_str());
  std::sort(mass, mass + 3);
  std::sort(mu, mu + 3);
  std::printf("\n  MuJoCo S3 8 kg mu 0.3 told 5 kg mu 0.5: rms %.3f m (without estimation %.3f m), estimate %.2f kg mu %.3f;"
              " over mocap delays of 9-11 ms %.2f-%.2f kg, mu %.3f-%.3f",
              learned.metrics.rms_pos_err_m, told.metrics.rms_pos_err_m, learned.box_estimate.mass_kg,
              learned.box_estimate.mu, mass[0], mass[2], mu[0], mu[2]);
  CHECK_TRUE(learned.metrics.success);
  CHECK_TRUE(told.metrics.success);
  CHECK_TRUE(learned.metrics.rms_pos_err_m <= 1.1 * told.metrics.rms_pos_err_m);
  // The 15 %, on the medians: 8.01 kg and 0.324 (7.96-8.02 kg over the three delays)
  // since a window's impulse is averaged as its velocities are; 9.24 kg and 0.281 (8.36-9.24
  // kg) before that, and 8.68 kg and 0.299 at 10 ms before the restart rule looked halfway
  // (docs/solver.md); 8.82 kg and 0.294 since the box tips about its edges
  // (8.27 kg and 0.314 on its pads alone; 10.01 kg with massless legs, 9.40 kg with the legs'
  // statics).
  CHECK_TRUE(std::fabs(mass[1] - 8.0) <= 0.15 * 8.0);
  CHECK_TRUE(std::fabs(mu[1] - 0.3) <= 0.15 * 0.3);
}
