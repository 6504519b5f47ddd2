// The whole plant: standing, free motion, head-box contact, foot slip, obstacles, falls,
// sensor timing and fault injection, and no heap calls in the step.
#include "test/sim/plant.hpp"

#include "alloc_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <stdexcept>

using namespace locopush;
using namespace locopush::sim;

namespace {

constexpr TimeUs kMs = 1000;
constexpr TimeUs kS = 1000000;
constexpr double kStandKp = 70.0;
constexpr double kStandKd = 3.0;

double trunk_energy(const PlantConfig& c, const TrunkState& s) {
  const double m = c.trunk.mass_kg;
  const Eigen::Vector3d& w = s.omega_b;
  return 0.5 * m * s.velocity_w.squaredNorm() + 0.5 * w.dot(c.trunk.inertia_kgm2.cwiseProduct(w)) +
         m * c.gravity_mps2 * s.position_w.z();
}

Eigen::Vector3d angular_momentum_w(const PlantConfig& c, const TrunkState& s) {
  return s.orientation.toRotationMatrix() * c.trunk.inertia_kgm2.cwiseProduct(s.omega_b);
}

bool sample_has_nan(const hal::ImuSample& s) {
  bool nan = false;
  for (int i = 0; i < 4; ++i) nan = nan || std::isnan(s.quat_wxyz[i]);
  for (int i = 0; i < 3; ++i) nan = nan || std::isnan(s.gyro[i]) || std::isnan(s.accel[i]);
  return nan;
}

/// A trunk state that puts the head sphere's centre at `head_w`, level, yawed by `yaw`.
TrunkState trunk_with_head_at(const PlantConfig& c, const Eigen::Vector3d& head_w, double yaw) {
  TrunkState s;
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  s.position_w = head_w - s.orientation.toRotationMatrix() * c.head.offset_body_m;
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------

TEST_GROUP(PlantStanding) {
  PlantConfig config;
  Plant* plant = nullptr;
  void setup() override { plant = new Plant(config); }
  void teardown() override { delete plant; }
  void hold_stand() { plant->set_motor_commands(plant->stand_hold_commands(kStandKp, kStandKd)); }
};

TEST(PlantStanding, AStandingRobotHoldingTheStandPoseWithJointPdSettlesAtASteadyHeight) {
  hold_stand();
  double max_tau = 0.0;
  Eigen::Vector3d at_two_seconds = Eigen::Vector3d::Zero();
  while (plant->now_us() < 2500 * kMs) {
    plant->step();
    for (double tau : plant->truth().tau_Nm) max_tau = std::fmax(max_tau, std::abs(tau));
    if (plant->now_us() == 2 * kS) at_two_seconds = plant->truth().trunk.position_w;
  }
  const PlantTruth& t = plant->truth();
  const double stand = config.initial.stand_height_m;
  // Sags under its weight by about a centimetre, no more than two.
  CHECK_TRUE(t.trunk.position_w.z() < stand);
  CHECK_TRUE(t.trunk.position_w.z() > stand - 0.02);
  // At rest: no drift over the last half second, level.
  CHECK_TRUE((t.trunk.position_w - at_two_seconds).norm() < 1e-5);
  CHECK_TRUE(t.trunk.velocity_w.norm() < 1e-4);
  // Joint compliance of the backward-bent knees shifts it back a little as it sags.
  CHECK_TRUE(t.trunk.position_w.head<2>().norm() < 0.02);
  const Eigen::Vector3d up = t.trunk.orientation.toRotationMatrix().col(2);
  CHECK_TRUE(up.z() > std::cos(0.005));
  CHECK_TRUE(max_tau < config.motors.tau_max_Nm);
  UNSIGNED_LONGS_EQUAL(0, t.torque_saturations);
  for (const FootTruth& f : t.feet) {
    CHECK_TRUE(f.mode == FootMode::Stick);
    UNSIGNED_LONGS_EQUAL(0, f.slip_steps);
    UNSIGNED_LONGS_EQUAL(0, f.liftoffs);
  }
  // The four feet carry the weight.
  double total_fz = 0.0;
  for (const FootTruth& f : t.feet) total_fz += f.force_w.z();
  DOUBLES_EQUAL(config.trunk.mass_kg * config.gravity_mps2, total_fz, 1e-3);
}

TEST(PlantStanding, ARobotOnUndampedJointSpringsOscillatesWithoutGainingEnergy) {
  // Joint springs only (kd = 0) with gravity-compensating feed-forward: a conservative system
  // E = kinetic + m g z + sum_j (kp/2 (q_j - q_des_j)^2 - tau_ff_j q_j). Nudged, it must ring
  // on without its energy growing (an integrator that is not symplectic in the stiff stance
  // modes makes it grow exponentially).
  constexpr double kSpringKp = 300.0;
  hal::MotorCommands c = plant->stand_hold_commands(kSpringKp, 0.0);
  const double load = 0.25 * config.trunk.mass_kg * config.gravity_mps2;
  for (int leg = 0; leg < kLegs; ++leg) {
    Eigen::Vector3d q;
    for (int j = 0; j < kLegJoints; ++j) q(j) = c.joint[kLegJoints * leg + j].q;
    const Eigen::Vector3d tau = foot_jacobian_body(config.legs, leg, q).transpose() *
                                Eigen::Vector3d(0.0, 0.0, -load);  // tau = J^T (push on ground)
    for (int j = 0; j < kLegJoints; ++j) c.joint[kLegJoints * leg + j].tau_ff = tau(j);
  }
  plant->set_motor_commands(c);
  const PlantTruth& t = plant->truth();
  const auto energy = [&]() {
    double e = trunk_energy(config, t.trunk);
    for (int k = 0; k < hal::kNumJoints; ++k) {
      const double dq = t.q_rad[k] - c.joint[k].q;
      e += 0.5 * kSpringKp * dq * dq - c.joint[k].tau_ff * t.q_rad[k];
    }
    return e;
  };
  // The nudge: an impulse, as a large external wrench held for one step.
  const double dt = 1e-6 * static_cast<double>(plant->step_us());
  plant->set_trunk_external_wrench(config.trunk.mass_kg * Eigen::Vector3d(0.03, 0.02, 0.03) / dt,
                                   Eigen::Vector3d(0.002, 0.003, 0.001) / dt);
  plant->step();
  plant->set_trunk_external_wrench(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const double kinetic0 = 0.5 * config.trunk.mass_kg * t.trunk.velocity_w.squaredNorm();
  double first = 0.0, last = 0.0;
  constexpr int kWindow = 800;  // 0.2 s of steps
  constexpr int kWindows = 5;
  for (int i = 0; i < kWindows * kWindow; ++i) {
    plant->step();
    if (i < kWindow) first += energy() / kWindow;
    if (i >= (kWindows - 1) * kWindow) last += energy() / kWindow;
  }
  CHECK_TRUE(kinetic0 > 0.005);
  CHECK_TRUE(last - first < 0.02 * kinetic0);
  for (const FootTruth& f : t.feet) {
    UNSIGNED_LONGS_EQUAL(0, f.liftoffs);
    UNSIGNED_LONGS_EQUAL(0, f.slip_steps);
  }
}

TEST(PlantStanding, ALiftedPairOfFeetLandsOnceAndIsPinnedWhereItTouched) {
  hold_stand();
  plant->run_until(300 * kMs);
  hal::MotorCommands lift = plant->stand_hold_commands(kStandKp, kStandKd);
  for (int leg : {kFR, kRL}) {
    lift.joint[kLegJoints * leg + 1].q += 0.4;  // thigh back
    lift.joint[kLegJoints * leg + 2].q -= 0.8;  // knee folded: the foot comes up
  }
  plant->set_motor_commands(lift);
  plant->run_until(450 * kMs);
  for (int leg : {kFR, kRL}) {
    CHECK_TRUE(plant->truth().feet[leg].mode == FootMode::Swing);
    CHECK_TRUE(plant->truth().feet[leg].position_w.z() > 0.05);
  }
  hold_stand();
  plant->run_until(800 * kMs);
  for (int leg : {kFR, kRL}) {
    const FootTruth& f = plant->truth().feet[leg];
    CHECK_TRUE(f.mode != FootMode::Swing);
    UNSIGNED_LONGS_EQUAL(1, f.liftoffs);
    UNSIGNED_LONGS_EQUAL(1, f.touchdowns);
    DOUBLES_EQUAL(config.legs.foot_radius_m, f.position_w.z(), 1e-12);
  }
  CHECK_FALSE(plant->truth().fell);
}

TEST(PlantStanding, TheImuOfAStandingRobotReadsGravityAsAnUpwardSpecificForce) {
  hold_stand();
  plant->run_until(1500 * kMs);
  hal::ImuSample s;
  CHECK_TRUE(plant->imu(s));
  // At rest the accelerometer reads -g rotated into the body: R^T (0, 0, g).
  const Eigen::Quaterniond q(s.quat_wxyz[0], s.quat_wxyz[1], s.quat_wxyz[2], s.quat_wxyz[3]);
  const Eigen::Vector3d expected = q.toRotationMatrix().transpose() *
                                   Eigen::Vector3d(0.0, 0.0, config.gravity_mps2);
  for (int i = 0; i < 3; ++i) DOUBLES_EQUAL(expected(i), s.accel[i], 5e-3);
  for (double w : s.gyro) DOUBLES_EQUAL(0.0, w, 1e-3);
  DOUBLES_EQUAL(1.0, s.quat_wxyz[0], 1e-4);  // nearly level
}

TEST(PlantStanding, StanceJointRatesAreTheDerivativeOfTheStanceJointAngles) {
  hold_stand();
  plant->set_trunk_external_wrench(Eigen::Vector3d(0.0, 30.0, -20.0), Eigen::Vector3d(1.0, 0.0, 0.5));
  plant->run_until(100 * kMs);
  double q_before[hal::kNumJoints], dq_before[hal::kNumJoints];
  for (int k = 0; k < hal::kNumJoints; ++k) {
    q_before[k] = plant->truth().q_rad[k];
    dq_before[k] = plant->truth().dq_radps[k];
  }
  plant->step();
  const double dt = 1e-6 * static_cast<double>(plant->step_us());
  bool moving = false;
  for (int k = 0; k < hal::kNumJoints; ++k) {
    const double mean_rate = 0.5 * (dq_before[k] + plant->truth().dq_radps[k]);
    DOUBLES_EQUAL(mean_rate, (plant->truth().q_rad[k] - q_before[k]) / dt,
                  1e-3 + 1e-2 * std::abs(mean_rate));
    moving = moving || std::abs(mean_rate) > 0.01;
  }
  CHECK_TRUE(moving);
}

TEST(PlantStanding, ALimpRobotFallsAndIsReportedFallenWithAFiniteState) {
  plant->set_motor_commands(hal::MotorCommands{});  // zero gains, zero torque
  plant->run_until(1 * kS);
  const PlantTruth& t = plant->truth();
  CHECK_TRUE(t.fell);
  CHECK_TRUE(t.fell_at_us > 0);
  CHECK_TRUE(t.trunk.position_w.allFinite());
  CHECK_TRUE(t.trunk.position_w.z() > 0.0);  // resting on its belly, not through the floor
}

TEST(PlantStanding, NonFiniteCommandsAreCountedAndThatJointGoesLimp) {
  hal::MotorCommands c = plant->stand_hold_commands(kStandKp, kStandKd);
  c.joint[4].kp = std::numeric_limits<double>::quiet_NaN();
  plant->set_motor_commands(c);
  plant->run_until(10 * kMs);
  UNSIGNED_LONGS_EQUAL(1, plant->truth().rejected_commands);
  DOUBLES_EQUAL(0.0, plant->truth().tau_Nm[4], 0.0);
  CHECK_TRUE(plant->truth().trunk.position_w.allFinite());
}

// ---------------------------------------------------------------------------------------

TEST_GROUP(PlantFreeMotion) {
  PlantConfig config;

  /// A trunk high above the ground with the legs held: nothing touches anything.
  TrunkState flying(double z, const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
    TrunkState s;
    s.position_w = Eigen::Vector3d(0.0, 0.0, z);
    s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1.0, 2.0, 0.5).normalized()));
    s.velocity_w = v;
    s.omega_b = w;
    return s;
  }
};

TEST(PlantFreeMotion, ATrunkInFreeFlightDoesNotGainEnergy) {
  Plant plant(config);
  plant.set_trunk_state(flying(20.0, Eigen::Vector3d(1.0, 0.5, 3.0), Eigen::Vector3d(0.5, 2.0, 0.3)));
  const double e0 = trunk_energy(config, plant.truth().trunk);
  double worst_gain = 0.0, worst_loss = 0.0;
  while (plant.now_us() < 2 * kS) {
    plant.step();
    const double de = trunk_energy(config, plant.truth().trunk) - e0;
    worst_gain = std::fmax(worst_gain, de);
    worst_loss = std::fmin(worst_loss, de);
  }
  // Semi-implicit Euler under constant gravity loses m g^2 dt t / 2 (0.3 J here); never gains.
  CHECK_TRUE(worst_gain < 1e-9 * e0);
  CHECK_TRUE(-worst_loss < 2e-4 * e0);
  for (const FootTruth& f : plant.truth().feet) CHECK_TRUE(f.mode == FootMode::Swing);
}

TEST(PlantFreeMotion, ATumblingTrunkKeepsItsRotationalEnergyAndAngularMomentum) {
  config.gravity_mps2 = 0.0;
  Plant plant(config);
  plant.set_trunk_state(flying(5.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(6.0, 0.5, 4.0)));
  const double e0 = trunk_energy(config, plant.truth().trunk);
  const Eigen::Vector3d l0 = angular_momentum_w(config, plant.truth().trunk);
  plant.run_until(2 * kS);
  DOUBLES_EQUAL(e0, trunk_energy(config, plant.truth().trunk), 1e-7 * e0);
  CHECK_TRUE((angular_momentum_w(config, plant.truth().trunk) - l0).norm() < 1e-4 * l0.norm());
  // and it really tumbles: the body rate has turned well away from where it started
  CHECK_TRUE((plant.truth().trunk.omega_b - Eigen::Vector3d(6.0, 0.5, 4.0)).norm() > 0.5);
}

// ---------------------------------------------------------------------------------------

TEST_GROUP(PlantHeadContact) {
  PlantConfig config;
  Plant* plant = nullptr;
  const double box_yaw = 0.3;
  Eigen::Vector2d e1, e2;
  Eigen::Vector2d box_centre{1.0, 0.0};
  void setup() override {
    config.gravity_mps2 = 0.0;  // trunk floats with its legs in the air; the box is frictionless
    plant = new Plant(config);
    e1 = Eigen::Vector2d(std::cos(box_yaw), std::sin(box_yaw));
    e2 = Eigen::Vector2d(-e1.y(), e1.x());
    BoxState b;
    b.x_m = box_centre.x();
    b.y_m = box_centre.y();
    b.yaw_rad = box_yaw;
    plant->set_box_state(b);
  }
  void teardown() override { delete plant; }

  /// Head centre `penetration` into the rear face at offset d, at trunk height 0.3 m.
  Eigen::Vector3d head_on_rear_face(double d, double penetration) const {
    const double back = 0.5 * config.box.depth_a_m + config.head.radius_m - penetration;
    const Eigen::Vector2d xy = box_centre - back * e1 + d * e2;
    return Eigen::Vector3d(xy.x(), xy.y(), 0.3);
  }
};

TEST(PlantHeadContact, TheContactReportsTheOffsetOfAKnownPointOnTheRearFace) {
  const double d = 0.1, penetration = 0.002;
  plant->set_trunk_state(trunk_with_head_at(config, head_on_rear_face(d, penetration), box_yaw));
  plant->step();
  const HeadContactTruth& h = plant->truth().head;
  CHECK_TRUE(h.active);
  CHECK_TRUE(h.face == BoxFace::Rear);
  DOUBLES_EQUAL(d, h.d_m, 1e-9);
  DOUBLES_EQUAL(-0.5 * config.box.depth_a_m, h.point_box_m.x(), 1e-9);
  DOUBLES_EQUAL(config.head.stiffness_Npm * penetration, h.normal_force_N, 1e-6);
  // The box pushes the robot back along -e1.
  DOUBLES_EQUAL(-h.normal_force_N * e1.x(), h.force_on_robot_w.x(), 1e-9);
  DOUBLES_EQUAL(-h.normal_force_N * e1.y(), h.force_on_robot_w.y(), 1e-9);
}

TEST(PlantHeadContact, AHeadOffTheFaceIsNotInContact) {
  plant->set_trunk_state(trunk_with_head_at(config, head_on_rear_face(0.0, -0.01), box_yaw));
  plant->step();
  CHECK_FALSE(plant->truth().head.active);
  DOUBLES_EQUAL(0.0, plant->truth().head.normal_force_N, 0.0);
}

TEST(PlantHeadContact, AHeadBackingAwayNeverPullsTheBox) {
  TrunkState s = trunk_with_head_at(config, head_on_rear_face(0.05, 0.005), box_yaw);
  s.velocity_w = Eigen::Vector3d(-0.5 * e1.x(), -0.5 * e1.y(), 0.0);
  plant->set_trunk_state(s);
  const double start_along = Eigen::Vector2d(plant->truth().box.x_m, plant->truth().box.y_m).dot(e1);
  bool damper_would_pull = false;  // the clamp was needed at least once
  bool pushed = false;
  for (int i = 0; i < 400; ++i) {
    plant->step();
    const PlantTruth& t = plant->truth();
    CHECK_TRUE(t.head.normal_force_N >= 0.0);
    damper_would_pull = damper_would_pull || (t.head.active && t.head.normal_force_N == 0.0);
    pushed = pushed || t.head.normal_force_N > 0.0;
    const Eigen::Vector2d v(t.box.vx_mps, t.box.vy_mps);
    CHECK_TRUE(v.dot(e1) >= 0.0);
  }
  CHECK_TRUE(pushed);
  CHECK_TRUE(damper_would_pull);
  CHECK_FALSE(plant->truth().head.active);
  CHECK_TRUE(Eigen::Vector2d(plant->truth().box.x_m, plant->truth().box.y_m).dot(e1) >= start_along);
}

TEST(PlantHeadContact, TheHeadAndTheBoxExchangeEqualAndOppositeImpulses) {
  TrunkState s = trunk_with_head_at(config, head_on_rear_face(0.0, 0.0), box_yaw);
  s.velocity_w = Eigen::Vector3d(0.4 * e1.x(), 0.4 * e1.y(), 0.0);
  plant->set_trunk_state(s);
  const auto momentum = [&]() -> Eigen::Vector2d {
    const PlantTruth& t = plant->truth();
    return config.trunk.mass_kg * t.trunk.velocity_w.head<2>() +
           config.box.mass_kg * Eigen::Vector2d(t.box.vx_mps, t.box.vy_mps);
  };
  const Eigen::Vector2d p0 = momentum();
  plant->run_until(200 * kMs);
  CHECK_TRUE(Eigen::Vector2d(plant->truth().box.vx_mps, plant->truth().box.vy_mps).dot(e1) > 0.1);
  CHECK_TRUE((momentum() - p0).norm() < 1e-9 * p0.norm());
}

// ---------------------------------------------------------------------------------------

TEST_GROUP(PlantFootSlip) {
  PlantConfig config;
};

TEST(PlantFootSlip, AStanceFootAskedForMoreThanTheFrictionConeSlipsAndSaysSo) {
  Plant plant(config);
  plant.run_until(300 * kMs);  // settled on the stand-hold commands
  const double x_before = plant.truth().feet[kFR].position_w.x();
  hal::MotorCommands c = plant.stand_hold_commands(kStandKp, kStandKd);
  c.joint[kLegJoints * kFR + 1].tau_ff = 12.0;  // thigh: ~40 N backward against ~30 N of load
  plant.set_motor_commands(c);
  bool reported_slip = false;
  while (plant.now_us() < 800 * kMs) {
    plant.step();
    for (const FootTruth& f : plant.truth().feet) {
      if (f.mode == FootMode::Swing) continue;
      const double tangential = f.force_w.head<2>().norm();
      CHECK_TRUE(tangential <= config.ground.mu * f.force_w.z() * (1.0 + 1e-12));
    }
    reported_slip = reported_slip || plant.truth().feet[kFR].mode == FootMode::Slip;
  }
  const FootTruth& fr = plant.truth().feet[kFR];
  CHECK_TRUE(reported_slip);
  CHECK_TRUE(fr.slip_steps > 0);
  CHECK_TRUE(fr.slip_distance_m > 0.005);
  CHECK_TRUE(fr.position_w.x() < x_before - 0.005);  // pushed the ground backward, slid back
  CHECK_TRUE(fr.mode != FootMode::Swing);             // still on the ground
  DOUBLES_EQUAL(config.legs.foot_radius_m, fr.position_w.z(), 1e-12);
}

// ---------------------------------------------------------------------------------------

TEST_GROUP(PlantObstacles) {
  PlantConfig config;
  void setup() override { config.obstacles.push_back(Obstacle{1.5, 0.0, 0.1, 0.5}); }
  BoxState box_at(double x, double yaw) {
    BoxState b;
    b.x_m = x;
    b.yaw_rad = yaw;
    return b;
  }
};

TEST(PlantObstacles, TheBoxFootprintOverlappingAnObstacleIsReportedAndLatched) {
  Plant plant(config);
  CHECK_FALSE(plant.truth().collision);
  plant.set_box_state(box_at(1.2, 0.0));  // rear face of the obstacle at 1.4: touching only
  CHECK_FALSE(plant.truth().collision);
  plant.set_box_state(box_at(1.2, 0.5));  // turned: a corner reaches past 1.4
  CHECK_TRUE(plant.truth().collision);
  LONGS_EQUAL(0, plant.truth().colliding_obstacle);
  plant.set_box_state(box_at(0.8, 0.5));
  CHECK_FALSE(plant.truth().collision);
  CHECK_TRUE(plant.truth().collided);
}

// ---------------------------------------------------------------------------------------

TEST_GROUP(PlantSensors) {
  PlantConfig config;
};

TEST(PlantSensors, JointStatesAndImuSamplesComeEveryMillisecond) {
  Plant plant(config);
  hal::MotorStates joints;
  hal::ImuSample imu;
  TimeUs last_joint = -kMs, last_imu = -kMs;
  int joint_samples = 0, imu_samples = 0;
  while (plant.now_us() < 100 * kMs) {
    if (plant.joint_states(joints)) {
      LONGS_EQUAL(last_joint + kMs, joints.joint[0].stamp_us);
      LONGS_EQUAL(plant.now_us(), joints.joint[11].stamp_us);
      last_joint = joints.joint[0].stamp_us;
      ++joint_samples;
    }
    if (plant.imu(imu)) {
      LONGS_EQUAL(last_imu + kMs, imu.stamp_us);
      last_imu = imu.stamp_us;
      ++imu_samples;
    }
    plant.step();
  }
  LONGS_EQUAL(100, joint_samples);
  LONGS_EQUAL(100, imu_samples);
}

TEST(PlantSensors, MocapPosesArriveExactlyTheConfiguredLatencyAfterTheyAreTakenAt100Hz) {
  config.mocap.latency_us = 23 * kMs;
  Plant plant(config);
  hal::MocapPose poses[8];
  TimeUs last_sample[hal::kNumMocapBodies] = {-10 * kMs, -10 * kMs};
  int count = 0;
  while (plant.now_us() < 500 * kMs) {
    plant.step();
    const int n = plant.mocap(poses, 8);
    for (int i = 0; i < n; ++i) {
      const hal::MocapPose& p = poses[i];
      LONGS_EQUAL(23 * kMs, p.arrival_us - p.sample_time_us);
      LONGS_EQUAL(plant.now_us(), p.arrival_us);  // delivered in the step it became due
      const int body = static_cast<int>(p.body);
      LONGS_EQUAL(last_sample[body] + 10 * kMs, p.sample_time_us);
      last_sample[body] = p.sample_time_us;
      ++count;
    }
  }
  // Samples taken at 0, 10, ..., 470 ms have arrived by 500 ms: 48 per body.
  LONGS_EQUAL(2 * 48, count);
}

TEST(PlantSensors, AMocapPoseIsTheTruthAtItsSampleTime) {
  Plant plant(config);
  plant.set_motor_commands(hal::MotorCommands{});  // let it sag so the pose changes
  Eigen::Vector3d truth_at[64];
  hal::MocapPose poses[4];
  int checked = 0;
  while (plant.now_us() < 300 * kMs) {
    if (plant.now_us() % (10 * kMs) == 0) {
      truth_at[plant.now_us() / (10 * kMs)] = plant.truth().trunk.position_w;
    }
    plant.step();
    const int n = plant.mocap(poses, 4);
    for (int i = 0; i < n; ++i) {
      if (poses[i].body != hal::MocapBody::Robot) continue;
      const Eigen::Vector3d& expected = truth_at[poses[i].sample_time_us / (10 * kMs)];
      for (int k = 0; k < 3; ++k) DOUBLES_EQUAL(expected(k), poses[i].position[k], 0.0);
      ++checked;
    }
  }
  CHECK_TRUE(checked > 20);
}

TEST(PlantSensors, NoMocapSampleIsTakenInsideABlackoutWindow) {
  config.mocap.blackout_from_us = 100 * kMs;
  config.mocap.blackout_until_us = 300 * kMs;
  Plant plant(config);
  hal::MocapPose poses[8];
  bool before = false, after = false;
  while (plant.now_us() < 500 * kMs) {
    plant.step();
    const int n = plant.mocap(poses, 8);
    for (int i = 0; i < n; ++i) {
      const TimeUs t = poses[i].sample_time_us;
      CHECK_FALSE(t >= 100 * kMs && t < 300 * kMs);
      before = before || t == 90 * kMs;
      after = after || t == 300 * kMs;
    }
  }
  CHECK_TRUE(before);
  CHECK_TRUE(after);
  LONGS_EQUAL(2 * 20, plant.truth().mocap_samples_lost);
}

TEST(PlantSensors, MocapNoiseHasTheConfiguredSpreadAndRepeatsForOneSeed) {
  config.mocap.position_noise_std_m = 0.01;
  Plant a(config), b(config);
  hal::MocapPose pa[4], pb[4];
  double sum = 0.0, sum_sq = 0.0;
  int n_total = 0;
  while (a.now_us() < 1 * kS) {
    a.step();
    b.step();
    const int na = a.mocap(pa, 4);
    LONGS_EQUAL(na, b.mocap(pb, 4));
    for (int i = 0; i < na; ++i) {
      if (pa[i].body != hal::MocapBody::Box) continue;  // the box stands still: pure noise
      const double box_p[3] = {a.truth().box.x_m, a.truth().box.y_m, 0.5 * config.box.height_m};
      for (int k = 0; k < 3; ++k) {
        DOUBLES_EQUAL(pa[i].position[k], pb[i].position[k], 0.0);
        const double e = pa[i].position[k] - box_p[k];
        sum += e;
        sum_sq += e * e;
        ++n_total;
      }
    }
  }
  const double mean = sum / n_total;
  const double std_dev = std::sqrt(sum_sq / n_total - mean * mean);
  DOUBLES_EQUAL(0.01, std_dev, 0.0015);
  DOUBLES_EQUAL(0.0, mean, 0.002);
}

TEST(PlantSensors, ANanInjectedIntoTheImuShowsUpInExactlyOneSample) {
  config.imu.nan_at_us = 250 * kMs;
  Plant plant(config);
  hal::ImuSample s;
  int with_nan = 0, samples = 0;
  TimeUs nan_stamp = -1;
  while (plant.now_us() < 500 * kMs) {
    plant.step();
    if (!plant.imu(s)) continue;
    ++samples;
    if (sample_has_nan(s)) {
      ++with_nan;
      nan_stamp = s.stamp_us;
    }
  }
  LONGS_EQUAL(1, with_nan);
  LONGS_EQUAL(250 * kMs, nan_stamp);
  LONGS_EQUAL(501, samples);  // stamps 0, 1, ..., 500 ms
  CHECK_TRUE(plant.truth().trunk.omega_b.allFinite());  // the plant itself never saw it
}

TEST(PlantSensors, AnImuStallDeliversNoSamplesForItsWindowThenResumes) {
  config.imu.stall_from_us = 100 * kMs;
  config.imu.stall_until_us = 150 * kMs;
  Plant plant(config);
  hal::ImuSample s;
  int samples = 0;
  bool resumed = false;
  while (plant.now_us() < 200 * kMs) {
    plant.step();
    if (!plant.imu(s)) continue;
    ++samples;
    CHECK_FALSE(s.stamp_us >= 100 * kMs && s.stamp_us < 150 * kMs);
    resumed = resumed || s.stamp_us == 150 * kMs;
  }
  CHECK_TRUE(resumed);
  LONGS_EQUAL(151, samples);  // 0..99 ms and 150..200 ms
  LONGS_EQUAL(50, plant.truth().imu_samples_stalled);
}

TEST(PlantSensors, AYankTeleportsTheBoxOnceAtItsTimeAndBreaksTheHeadContact) {
  config.yank.at_us = 50 * kMs;
  config.yank.dx_m = 0.3;
  config.initial.box_gap_m = -0.002;  // start pressed against the box
  Plant plant(config);
  const double x0 = plant.truth().box.x_m;
  plant.run_until(50 * kMs);
  CHECK_TRUE(plant.truth().head.active);
  DOUBLES_EQUAL(x0, plant.truth().box.x_m, 0.01);
  plant.run_until(60 * kMs);
  DOUBLES_EQUAL(x0 + 0.3, plant.truth().box.x_m, 0.01);
  CHECK_FALSE(plant.truth().head.active);
  plant.run_until(200 * kMs);
  DOUBLES_EQUAL(x0 + 0.3, plant.truth().box.x_m, 0.01);  // once only
}

// ---------------------------------------------------------------------------------------

TEST_GROUP(PlantSetup) {
  PlantConfig config;
};

TEST(PlantSetup, ResetStandsTheRobotWithTheBoxTouchingTheHead) {
  Plant plant(config);
  const PlantTruth& t = plant.truth();
  DOUBLES_EQUAL(0.30, t.trunk.position_w.z(), 0.0);
  const double rear_face = t.box.x_m - 0.5 * config.box.depth_a_m;
  DOUBLES_EQUAL(config.head.offset_body_m.x() + config.head.radius_m, rear_face, 1e-12);
  for (int leg = 0; leg < kLegs; ++leg) {
    CHECK_TRUE(t.feet[leg].mode == FootMode::Stick);
    DOUBLES_EQUAL(hip_position_body(config.legs, leg).x(), t.feet[leg].position_w.x(), 1e-12);
    DOUBLES_EQUAL(config.legs.foot_radius_m, t.feet[leg].position_w.z(), 1e-12);
    CHECK_TRUE(t.q_rad[3 * leg + 2] < config.motors.q_max_rad[2]);
  }
}

TEST(PlantSetup, ABadConfigurationIsRefusedWithAReason) {
  config.step_us = 600;
  CHECK_TRUE(config_error(config) != nullptr);
  CHECK_THROWS(std::invalid_argument, Plant{config});
  config.step_us = 300;  // does not divide the 1 ms sensor period
  CHECK_TRUE(config_error(config) != nullptr);
  config.step_us = 500;
  CHECK_TRUE(config_error(config) == nullptr);
  config.initial.stand_height_m = 0.45;
  CHECK_TRUE(config_error(config) != nullptr);
}

TEST(PlantSetup, SteppingAndReadingTheSensorsMakesNoHeapCalls) {
  config.mocap.position_noise_std_m = 0.001;
  config.imu.gyro_noise_std_radps = 0.01;
  config.obstacles.push_back(Obstacle{3.0, 0.0, 0.2, 0.2});
  Plant plant(config);
  hal::MotorStates joints;
  hal::ImuSample imu;
  hal::MocapPose poses[8];
  const hal::MotorCommands hold = plant.stand_hold_commands(kStandKp, kStandKd);
  testing::HeapCounts counts;
  {
    testing::HeapWindow window;
    for (int i = 0; i < 2000; ++i) {
      if (i % 4 == 0) plant.set_motor_commands(hold);
      plant.step();
      plant.joint_states(joints);
      plant.imu(imu);
      plant.mocap(poses, 8);
    }
    counts = window.counts();
  }
  CHECK_TRUE(testing::heap_counter_is_live());
  UNSIGNED_LONGS_EQUAL(0, counts.allocations());
}
