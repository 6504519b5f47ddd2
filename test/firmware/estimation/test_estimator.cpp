#include "firmware/estimation/estimator.hpp"

#include <CppUTest/TestHarness.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <random>

using namespace locopush::estimation;
using locopush::hal::ImuSample;
using locopush::hal::MocapBody;
using locopush::hal::MocapPose;
using locopush::hal::TimeUs;

namespace {

constexpr double kG = 9.81;

// A trunk moving on a circle of radius 1 m at 0.5 m/s, facing along its path, bobbing 1 cm at
// 3 Hz. Everything analytic, so the truth is exact at any time.
struct CircleMotion {
  double radius = 1.0, speed = 0.5, bob = 0.01, bob_hz = 3.0;
  double w() const { return speed / radius; }
  Eigen::Vector3d position(double t) const {
    return {radius * std::sin(w() * t), radius * (1.0 - std::cos(w() * t)),
            0.3 + bob * std::sin(2 * M_PI * bob_hz * t)};
  }
  Eigen::Vector3d velocity(double t) const {
    return {speed * std::cos(w() * t), speed * std::sin(w() * t),
            bob * 2 * M_PI * bob_hz * std::cos(2 * M_PI * bob_hz * t)};
  }
  Eigen::Vector3d acceleration(double t) const {
    const double wb = 2 * M_PI * bob_hz;
    return {-speed * w() * std::sin(w() * t), speed * w() * std::cos(w() * t),
            -bob * wb * wb * std::sin(wb * t)};
  }
  double yaw(double t) const { return w() * t; }
};

Eigen::Quaterniond yaw_quat(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

ImuSample imu_sample(const CircleMotion& m, double t, double accel_noise, std::mt19937& rng,
                     double yaw_bias = 0.0) {
  std::normal_distribution<double> n(0.0, accel_noise);
  const Eigen::Quaterniond q = yaw_quat(m.yaw(t));
  const Eigen::Vector3d f_body =
      q.conjugate() * (m.acceleration(t) + Eigen::Vector3d(0, 0, kG));  // specific force
  const Eigen::Quaterniond q_imu = yaw_quat(m.yaw(t) + yaw_bias);
  ImuSample s;
  s.quat_wxyz[0] = q_imu.w();
  s.quat_wxyz[1] = q_imu.x();
  s.quat_wxyz[2] = q_imu.y();
  s.quat_wxyz[3] = q_imu.z();
  s.gyro[2] = m.w();
  for (int i = 0; i < 3; ++i) s.accel[i] = f_body(i) + n(rng);
  s.stamp_us = static_cast<TimeUs>(std::llround(t * 1e6));
  return s;
}

MocapPose pose_at(const Eigen::Vector3d& p, double yaw, double t_sample, double latency,
                  MocapBody body) {
  MocapPose pose;
  pose.body = body;
  for (int i = 0; i < 3; ++i) pose.position[i] = p(i);
  const Eigen::Quaterniond q = yaw_quat(yaw);
  pose.quat_wxyz[0] = q.w();
  pose.quat_wxyz[1] = q.x();
  pose.quat_wxyz[2] = q.y();
  pose.quat_wxyz[3] = q.z();
  pose.sample_time_us = static_cast<TimeUs>(std::llround(t_sample * 1e6));
  pose.arrival_us = static_cast<TimeUs>(std::llround((t_sample + latency) * 1e6));
  return pose;
}

struct Errors {
  double rms_pos = 0, max_pos = 0, rms_vel = 0, rms_naive = 0, max_yaw = 0;
};

// Runs the robot estimator on the circle with 100 Hz mocap arriving `latency` late.
Errors run_robot(RobotEstimator& est, double latency, double mocap_noise, double accel_noise,
                 double yaw_bias, double seconds) {
  CircleMotion m;
  std::mt19937 rng(42);
  std::normal_distribution<double> n(0.0, mocap_noise);
  std::deque<MocapPose> in_flight;
  Errors e;
  int samples = 0;
  Eigen::Vector3d last_mocap = m.position(0);
  const int ticks = static_cast<int>(seconds * 1000);
  for (int tick = 0; tick <= ticks; ++tick) {
    const double t = tick * 1e-3;
    if (tick % 10 == 0) {
      const Eigen::Vector3d noisy = m.position(t) + Eigen::Vector3d(n(rng), n(rng), n(rng));
      in_flight.push_back(pose_at(noisy, m.yaw(t), t, latency, MocapBody::Robot));
    }
    CHECK(est.on_imu(imu_sample(m, t, accel_noise, rng, yaw_bias)) == SampleStatus::Accepted);
    const TimeUs now = static_cast<TimeUs>(tick) * 1000;
    while (!in_flight.empty() && in_flight.front().arrival_us <= now) {
      CHECK(est.on_mocap(in_flight.front()) == SampleStatus::Accepted);
      last_mocap = Eigen::Vector3d(in_flight.front().position[0], in_flight.front().position[1],
                                   in_flight.front().position[2]);
      in_flight.pop_front();
    }
    if (t < 1.0) continue;  // judge after convergence
    const RobotEstimate r = est.estimate(now);
    CHECK_TRUE(r.position_valid);
    const double ep = (r.position_m - m.position(t)).norm();
    const double ev = (r.velocity_mps - m.velocity(t)).norm();
    const double en = (last_mocap - m.position(t)).norm();
    e.rms_pos += ep * ep;
    e.rms_vel += ev * ev;
    e.rms_naive += en * en;
    e.max_pos = std::max(e.max_pos, ep);
    e.max_yaw = std::max(e.max_yaw, std::fabs(wrap_angle(r.rpy_rad(2) - m.yaw(t))));
    ++samples;
  }
  e.rms_pos = std::sqrt(e.rms_pos / samples);
  e.rms_vel = std::sqrt(e.rms_vel / samples);
  e.rms_naive = std::sqrt(e.rms_naive / samples);
  return e;
}

}  // namespace

TEST_GROUP(RobotEstimator) {
  RobotEstimator est;
};

TEST(RobotEstimator, TracksAMovingTrunkThroughNoisyDelayedMocap) {
  const Errors e = run_robot(est, 0.020, 0.002, 0.05, 0.0, 4.0);
  std::printf("\n  robot estimator, 20 ms latency: rms %.2f mm, max %.2f mm, rms vel %.1f mm/s, "
              "newest-mocap rms %.2f mm\n",
              1e3 * e.rms_pos, 1e3 * e.max_pos, 1e3 * e.rms_vel, 1e3 * e.rms_naive);
  // Stated accuracy: 3 mm RMS position, 3 cm/s RMS velocity with 20 ms latency, 2 mm noise.
  CHECK_TRUE(e.rms_pos < 0.003);
  CHECK_TRUE(e.max_pos < 0.008);
  CHECK_TRUE(e.rms_vel < 0.03);
  // Using the newest mocap sample as it is would be several times worse (it is 20-30 ms old).
  CHECK_TRUE(e.rms_naive > 3.0 * e.rms_pos);
}

TEST(RobotEstimator, LatencyCompensationKeepsTheErrorOfZeroLatency) {
  RobotEstimator est0;
  const Errors late = run_robot(est, 0.040, 0.002, 0.05, 0.0, 3.0);
  const Errors none = run_robot(est0, 0.0, 0.002, 0.05, 0.0, 3.0);
  CHECK_TRUE(late.rms_pos < 2.0 * none.rms_pos + 0.001);
}

TEST(RobotEstimator, MocapCorrectsADriftingImuYaw) {
  const Errors e = run_robot(est, 0.010, 0.002, 0.05, 0.2, 3.0);
  CHECK_TRUE(e.max_yaw < 0.01);
}

TEST(RobotEstimator, ReportsStaleMocapAndItsAge) {
  CircleMotion m;
  std::mt19937 rng(1);
  est.on_imu(imu_sample(m, 0.0, 0.0, rng));
  CHECK_TRUE(est.estimate(0).mocap_stale);
  CHECK_FALSE(est.estimate(0).position_valid);
  CHECK(est.on_mocap(pose_at(m.position(0), 0.0, 0.0, 0.0, MocapBody::Robot)) == SampleStatus::Accepted);
  for (int tick = 1; tick <= 80; ++tick) est.on_imu(imu_sample(m, tick * 1e-3, 0.0, rng));
  const RobotEstimate at40 = est.estimate(40000);
  CHECK_FALSE(at40.mocap_stale);
  LONGS_EQUAL(40000, at40.mocap_age_us);
  const RobotEstimate at80 = est.estimate(80000);
  CHECK_TRUE(at80.mocap_stale);
  LONGS_EQUAL(80000, at80.mocap_age_us);
}

TEST(RobotEstimator, RejectsANaNImuSampleAndKeepsItsEstimate) {
  CircleMotion m;
  std::mt19937 rng(2);
  for (int tick = 0; tick < 20; ++tick) est.on_imu(imu_sample(m, tick * 1e-3, 0.0, rng));
  est.on_mocap(pose_at(m.position(0.01), m.yaw(0.01), 0.01, 0.005, MocapBody::Robot));
  const RobotEstimate before = est.estimate(19000);
  ImuSample bad = imu_sample(m, 0.020, 0.0, rng);
  bad.accel[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK(est.on_imu(bad) == SampleStatus::NonFinite);
  bad = imu_sample(m, 0.020, 0.0, rng);
  bad.quat_wxyz[0] = std::numeric_limits<double>::infinity();
  CHECK(est.on_imu(bad) == SampleStatus::NonFinite);
  LONGS_EQUAL(2, est.counters().imu_rejected);
  const RobotEstimate after = est.estimate(19000);
  CHECK_TRUE((after.position_m - before.position_m).norm() == 0.0);
  CHECK_TRUE(after.position_m.allFinite());
}

TEST(RobotEstimator, RejectsOutOfOrderAndTooOldMocap) {
  CircleMotion m;
  std::mt19937 rng(3);
  for (int tick = 0; tick <= 300; ++tick) est.on_imu(imu_sample(m, tick * 1e-3, 0.0, rng));
  CHECK(est.on_mocap(pose_at(m.position(0.25), 0.0, 0.25, 0.0, MocapBody::Robot)) == SampleStatus::Accepted);
  CHECK(est.on_mocap(pose_at(m.position(0.24), 0.0, 0.24, 0.0, MocapBody::Robot)) == SampleStatus::OutOfOrder);
  CHECK(est.on_mocap(pose_at(m.position(0.25), 0.0, 0.25, 0.0, MocapBody::Robot)) == SampleStatus::OutOfOrder);
  RobotEstimator fresh;
  for (int tick = 0; tick <= 300; ++tick) fresh.on_imu(imu_sample(m, tick * 1e-3, 0.0, rng));
  // 300 ms old: beyond the 128 ms replay history.
  CHECK(fresh.on_mocap(pose_at(m.position(0.0), 0.0, 0.0, 0.3, MocapBody::Robot)) == SampleStatus::TooOld);
  LONGS_EQUAL(1, fresh.counters().mocap_too_old);
  LONGS_EQUAL(1, est.counters().mocap_accepted);
  LONGS_EQUAL(2, est.counters().mocap_out_of_order);
}

TEST(RobotEstimator, RejectsANonUnitQuaternion) {
  CircleMotion m;
  std::mt19937 rng(4);
  ImuSample s = imu_sample(m, 0.0, 0.0, rng);
  s.quat_wxyz[0] = 2.0;
  CHECK(est.on_imu(s) == SampleStatus::BadQuaternion);
  CHECK_FALSE(est.estimate(0).imu_valid);
}

TEST_GROUP(BoxEstimator) {
  BoxEstimator est;
};

TEST(BoxEstimator, GivesVelocityAndYawRateOfAMovingBox) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.001), ny(0.0, 0.005);
  const double vx = 0.3, vy = -0.1, w = 0.2, latency = 0.010;
  double max_v_err = 0, max_w_err = 0, max_p_err = 0;
  for (int i = 0; i <= 300; ++i) {
    const double t = i * 0.01;
    const Eigen::Vector3d p(1.0 + vx * t + n(rng), 0.5 + vy * t + n(rng), 0.2);
    CHECK(est.on_mocap(pose_at(p, 3.0 + w * t + ny(rng), t, latency, MocapBody::Box)) ==
          SampleStatus::Accepted);
    if (t < 1.0) continue;
    const double now = t + latency;
    const BoxEstimate e = est.estimate(static_cast<TimeUs>(std::llround(now * 1e6)));
    CHECK_TRUE(e.valid);
    CHECK_FALSE(e.stale);
    max_v_err = std::max(max_v_err, std::hypot(e.vx_mps - vx, e.vy_mps - vy));
    max_w_err = std::max(max_w_err, std::fabs(e.yaw_rate_radps - w));
    max_p_err = std::max(max_p_err, std::hypot(e.x_m - (1.0 + vx * now), e.y_m - (0.5 + vy * now)));
  }
  // Stated accuracy: 3 cm/s, 0.1 rad/s, 4 mm (position extrapolated over the latency to now).
  CHECK_TRUE(max_v_err < 0.03);
  CHECK_TRUE(max_w_err < 0.1);
  CHECK_TRUE(max_p_err < 0.004);
}

TEST(BoxEstimator, WrapsYawAcrossPi) {
  const double w = 1.0;
  for (int i = 0; i <= 200; ++i) {
    const double t = i * 0.01;
    est.on_mocap(pose_at(Eigen::Vector3d(0, 0, 0.2), 3.0 + w * t, t, 0.0, MocapBody::Box));
  }
  const BoxEstimate e = est.estimate(2000000);
  DOUBLES_EQUAL(wrap_angle(5.0), e.yaw_rad, 0.01);
  DOUBLES_EQUAL(w, e.yaw_rate_radps, 0.05);
}

TEST(BoxEstimator, ReportsStalenessAndRejectsBadSamples) {
  CHECK_FALSE(est.estimate(0).valid);
  est.on_mocap(pose_at(Eigen::Vector3d(1, 0, 0.2), 0.0, 0.0, 0.01, MocapBody::Box));
  CHECK_FALSE(est.estimate(50000).stale);
  CHECK_TRUE(est.estimate(70000).stale);
  LONGS_EQUAL(60000, est.estimate(70000).age_us);
  MocapPose bad = pose_at(Eigen::Vector3d(1, 0, 0.2), 0.0, 0.02, 0.01, MocapBody::Box);
  bad.position[0] = std::numeric_limits<double>::quiet_NaN();
  CHECK(est.on_mocap(bad) == SampleStatus::NonFinite);
  CHECK(est.on_mocap(pose_at(Eigen::Vector3d(1, 0, 0.2), 0.0, 0.0, 0.01, MocapBody::Box)) ==
        SampleStatus::OutOfOrder);
  DOUBLES_EQUAL(1.0, est.estimate(20000).x_m, 1e-12);
}

TEST(BoxEstimator, ABoxTurnedByHandRestartsTheFilterInsteadOfSpinningIt) {
  // Pushed along at 0.3 m/s, then turned by 90 degrees in place between two samples: the
  // filter starts again at the new pose, at rest, and says when. Without the jump test the
  // constant-velocity filter reads the jump as a yaw rate of tens of rad/s and overshoots.
  for (int i = 0; i <= 100; ++i) {
    const double t = i * 0.01;
    CHECK(est.on_mocap(pose_at(Eigen::Vector3d(0.3 * t, 0.0, 0.2), 0.0, t, 0.01, MocapBody::Box)) ==
          SampleStatus::Accepted);
  }
  CHECK_EQUAL(-1, est.estimate(1010000).jumped_at_us);
  CHECK_EQUAL(-1, est.jumped_at_us());
  CHECK(est.on_mocap(pose_at(Eigen::Vector3d(0.303, 0.0, 0.2), M_PI / 2, 1.01, 0.01, MocapBody::Box)) ==
        SampleStatus::Accepted);
  const BoxEstimate e = est.estimate(1021000);
  CHECK_EQUAL(1020000, e.jumped_at_us);
  CHECK_EQUAL(1020000, est.jumped_at_us());  // what the executive asks at each box sample
  DOUBLES_EQUAL(M_PI / 2, e.yaw_rad, 1e-9);
  DOUBLES_EQUAL(0.0, e.yaw_rate_radps, 0.0);
  UNSIGNED_LONGS_EQUAL(1, est.counters().box_jumps);
  // A sample within the noise of the prediction is not a jump.
  CHECK(est.on_mocap(pose_at(Eigen::Vector3d(0.305, 0.01, 0.2), M_PI / 2 + 0.05, 1.02, 0.01, MocapBody::Box)) ==
        SampleStatus::Accepted);
  UNSIGNED_LONGS_EQUAL(1, est.counters().box_jumps);
}

TEST(BoxEstimator, ReportsHowFarTheBoxLeansFromTheAttitudeItFirstHad) {
  // The mocap body's axes are whatever the operator defined: here its x axis points up while
  // the box stands (a quarter turn about y). Standing and turning about the vertical, it leans
  // nothing; tipped 4 degrees forward about its front edge (world y), it leans 4 degrees.
  const Eigen::Quaterniond standing(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));
  auto sample = [](const Eigen::Quaterniond& q, double t) {
    MocapPose p = pose_at(Eigen::Vector3d(0.0, 0.0, 0.2), 0.0, t, 0.01, MocapBody::Box);
    p.quat_wxyz[0] = q.w();
    p.quat_wxyz[1] = q.x();
    p.quat_wxyz[2] = q.y();
    p.quat_wxyz[3] = q.z();
    return p;
  };
  CHECK(est.on_mocap(sample(standing, 0.0)) == SampleStatus::Accepted);
  DOUBLES_EQUAL(0.0, est.estimate(10000).tilt_rad, 1e-9);
  const Eigen::Quaterniond turned = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())) * standing;
  CHECK(est.on_mocap(sample(turned, 0.01)) == SampleStatus::Accepted);
  DOUBLES_EQUAL(0.0, est.estimate(20000).tilt_rad, 1e-7);
  const double lean = 4.0 * M_PI / 180.0;
  const Eigen::Quaterniond tipped = Eigen::Quaterniond(Eigen::AngleAxisd(lean, Eigen::Vector3d::UnitY())) * turned;
  CHECK(est.on_mocap(sample(tipped, 0.02)) == SampleStatus::Accepted);
  DOUBLES_EQUAL(lean, est.estimate(30000).tilt_rad, 1e-7);
  // A rejected sample leaves the last lean; a reset forgets the attitude it first had.
  MocapPose bad = sample(standing, 0.03);
  bad.quat_wxyz[0] = std::numeric_limits<double>::quiet_NaN();
  CHECK(est.on_mocap(bad) == SampleStatus::NonFinite);
  DOUBLES_EQUAL(lean, est.estimate(40000).tilt_rad, 1e-7);
  est.reset();
  CHECK(est.on_mocap(sample(tipped, 0.04)) == SampleStatus::Accepted);
  DOUBLES_EQUAL(0.0, est.estimate(50000).tilt_rad, 1e-7);
}
