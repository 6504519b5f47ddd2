// State estimation for the push: the robot trunk and the box, from the IMU (1 kHz) and motion
// capture (100 Hz, delayed).
//
// Robot: orientation and angular rate come from the IMU. Position and velocity come from a
// linear Kalman filter per world axis, predicted with the IMU's acceleration every tick and
// corrected by mocap positions. A mocap sample is taken some milliseconds before it arrives:
// the filter keeps the last kHistoryTicks predictions, rewinds to the sample's time, applies the
// correction there and replays the IMU accelerations up to now, so latency costs no accuracy.
// Yaw is the IMU's yaw plus an offset that mocap keeps honest (an IMU's yaw drifts).
//
// Box: a constant-velocity Kalman filter per planar coordinate (x, y, yaw) corrected by mocap,
// extrapolated from the sample's time to now when read, which gives velocity and yaw rate.
//
// Every sample is checked before use. Non-finite values, a quaternion far from unit norm,
// samples older than the history and samples out of order are rejected, counted, and leave the
// estimate untouched. Staleness is reported, never hidden: `*_age_us` and `*_stale` say how
// old the newest accepted mocap sample is.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "firmware/estimation/kalman.hpp"
#include "hal/types.hpp"

namespace locopush::estimation {

using hal::TimeUs;

enum class SampleStatus : std::uint8_t {
  Accepted,
  NonFinite,      ///< a NaN or Inf in the sample
  BadQuaternion,  ///< |q| not within 1 +- max_quat_norm_error
  OutOfOrder,     ///< not newer than the last accepted sample
  TooOld,         ///< older than the replay history (robot) — cannot be fused any more
  NoImuYet,       ///< robot mocap before the first IMU sample: nothing to anchor it to
};

const char* to_string(SampleStatus s);

struct EstimatorParams {
  double imu_accel_sigma_mps2 = 0.5;   ///< robot process noise: IMU acceleration error
  double mocap_pos_sigma_m = 0.003;    ///< mocap position noise (both bodies)
  double mocap_yaw_sigma_rad = 0.01;   ///< box yaw noise from mocap
  double yaw_offset_gain = 0.1;        ///< robot: fraction of a yaw innovation taken per sample
  double box_accel_sigma_mps2 = 1.5;   ///< box process noise (constant-velocity model)
  double box_alpha_sigma_radps2 = 6.0;
  /// A box sample this far from the prediction (position or yaw) is a jump, not noise: the box
  /// was moved by hand or knocked. The filter restarts at the sample and the jump is reported.
  double box_jump_m = 0.08;
  double box_jump_rad = 0.3;
  double max_quat_norm_error = 0.05;
  double max_imu_gap_s = 0.1;          ///< longer IMU gaps are predicted over this much at most
  TimeUs stale_after_us = 50000;       ///< mocap older than this is stale (SPEC section 5)
};

/// Ticks of IMU prediction kept for replaying delayed mocap samples (1 kHz: 128 ms).
inline constexpr int kHistoryTicks = 128;

struct Counters {
  std::uint32_t imu_accepted = 0;
  std::uint32_t imu_rejected = 0;
  std::uint32_t mocap_accepted = 0;
  std::uint32_t mocap_rejected = 0;   ///< non-finite or bad quaternion
  std::uint32_t mocap_out_of_order = 0;
  std::uint32_t mocap_too_old = 0;
  std::uint32_t box_jumps = 0;        ///< box samples far from the prediction: filter restarted
};

struct RobotEstimate {
  Eigen::Matrix3d R_world_body = Eigen::Matrix3d::Identity();  ///< yaw fused with mocap
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();           ///< roll, pitch, fused yaw
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_world_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();        ///< world
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();      ///< world
  /// The trunk's acceleration (world, gravity removed), from the newest IMU sample and the
  /// fused yaw: what the box-parameter estimator's force balance needs.
  Eigen::Vector3d accel_world_mps2 = Eigen::Vector3d::Zero();
  bool imu_valid = false;        ///< at least one IMU sample accepted
  bool position_valid = false;   ///< at least one mocap sample fused
  bool mocap_stale = true;
  TimeUs imu_age_us = -1;        ///< now - newest accepted IMU stamp (-1: never)
  TimeUs mocap_age_us = -1;      ///< now - arrival of the newest accepted mocap sample
};

struct BoxEstimate {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  double vx_mps = 0.0, vy_mps = 0.0, yaw_rate_radps = 0.0;
  bool valid = false;
  bool stale = true;
  TimeUs age_us = -1;
  TimeUs jumped_at_us = -1;  ///< arrival of the last sample that jumped (-1: none yet)
  /// How far the box leans, from the newest sample: the angle between the world's vertical and
  /// the box axis that was vertical in its first sample (so whatever axes the mocap body has).
  /// A box pushed too high tilts about its front edge before it tips over.
  double tilt_rad = 0.0;
};

class RobotEstimator {
 public:
  void configure(const EstimatorParams& p) { params_ = p; }
  void reset();

  /// One IMU sample; predicts position and velocity to its stamp.
  SampleStatus on_imu(const hal::ImuSample& s);
  /// One robot mocap pose (world frame); fused at its sample time.
  SampleStatus on_mocap(const hal::MocapPose& pose);

  RobotEstimate estimate(TimeUs now_us) const;
  const Counters& counters() const { return counters_; }

 private:
  struct Snapshot {
    TimeUs t_us = 0;
    Eigen::Vector3d accel_world = Eigen::Vector3d::Zero();  ///< used over (t_prev, t]
    double yaw_imu = 0.0;
    AxisFilter axis[3];
  };
  const Snapshot& at(int age) const;  ///< age 0 = newest
  Snapshot& at(int age);

  EstimatorParams params_{};
  Counters counters_{};
  Snapshot history_[kHistoryTicks];
  int newest_ = -1;   ///< index of the newest snapshot, -1 before the first IMU sample
  int count_ = 0;     ///< valid snapshots (<= kHistoryTicks)
  bool position_valid_ = false;
  double yaw_offset_ = 0.0;
  bool yaw_offset_valid_ = false;
  Eigen::Matrix3d R_imu_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();
  TimeUs last_mocap_sample_us_ = -1;
  TimeUs last_mocap_arrival_us_ = -1;
};

class BoxEstimator {
 public:
  void configure(const EstimatorParams& p) { params_ = p; }
  void reset();
  SampleStatus on_mocap(const hal::MocapPose& pose);
  BoxEstimate estimate(TimeUs now_us) const;
  /// Arrival time of the last sample that restarted the filter (-1: none yet); the same as
  /// estimate(t).jumped_at_us, without the prediction.
  TimeUs jumped_at_us() const { return jumped_at_us_; }
  const Counters& counters() const { return counters_; }

 private:
  EstimatorParams params_{};
  Counters counters_{};
  AxisFilter x_, y_, yaw_;
  bool valid_ = false;
  TimeUs last_sample_us_ = -1;
  TimeUs last_arrival_us_ = -1;
  TimeUs jumped_at_us_ = -1;
  Eigen::Vector3d up_body_ = Eigen::Vector3d::UnitZ();  ///< the box axis vertical in its first sample
  double tilt_rad_ = 0.0;
};

/// Yaw of a body-to-world quaternion (w, x, y, z) [rad].
double yaw_of(const double q_wxyz[4]);
/// Angle wrapped into [-pi, pi).
double wrap_angle(double a);

}  // namespace locopush::estimation
