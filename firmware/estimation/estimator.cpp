#include "firmware/estimation/estimator.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/model/angles.hpp"

#include <Eigen/Geometry>

namespace locopush::estimation {

namespace {

constexpr double kGravity_mps2 = 9.81;
constexpr double kUsToS = 1e-6;

bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

bool unit_quaternion(const double q[4], double tolerance) {
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  return std::fabs(std::sqrt(n2) - 1.0) <= tolerance;
}

/// NonFinite or BadQuaternion for a pose no estimator may use, Accepted otherwise.
SampleStatus check_pose(const hal::MocapPose& pose, double quat_tolerance) {
  if (!all_finite(pose.position, 3) || !all_finite(pose.quat_wxyz, 4)) return SampleStatus::NonFinite;
  if (!unit_quaternion(pose.quat_wxyz, quat_tolerance)) return SampleStatus::BadQuaternion;
  return SampleStatus::Accepted;
}

Eigen::Matrix3d rotation_of(const double q[4]) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R) {
  // Z-Y-X (yaw, pitch, roll) angles of R = Rz(yaw) Ry(pitch) Rx(roll).
  const double pitch = std::asin(std::fmax(-1.0, std::fmin(1.0, -R(2, 0))));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Eigen::Vector3d(roll, pitch, yaw);
}

}  // namespace

const char* to_string(SampleStatus s) {
  switch (s) {
    case SampleStatus::Accepted: return "accepted";
    case SampleStatus::NonFinite: return "non-finite";
    case SampleStatus::BadQuaternion: return "bad-quaternion";
    case SampleStatus::OutOfOrder: return "out-of-order";
    case SampleStatus::TooOld: return "too-old";
    case SampleStatus::NoImuYet: return "no-imu-yet";
  }
  return "unknown";
}

double wrap_angle(double a) {
  if (!std::isfinite(a)) return 0.0;
  return model::wrap_pi(a);
}

double yaw_of(const double q[4]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

// ---- Robot ------------------------------------------------------------------------------------

void RobotEstimator::reset() {
  const EstimatorParams p = params_;
  *this = RobotEstimator{};
  params_ = p;
}

const RobotEstimator::Snapshot& RobotEstimator::at(int age) const {
  return history_[(newest_ - age + kHistoryTicks) % kHistoryTicks];
}

RobotEstimator::Snapshot& RobotEstimator::at(int age) {
  return history_[(newest_ - age + kHistoryTicks) % kHistoryTicks];
}

SampleStatus RobotEstimator::on_imu(const hal::ImuSample& s) {
  if (!all_finite(s.quat_wxyz, 4) || !all_finite(s.gyro, 3) || !all_finite(s.accel, 3)) {
    ++counters_.imu_rejected;
    return SampleStatus::NonFinite;
  }
  if (!unit_quaternion(s.quat_wxyz, params_.max_quat_norm_error)) {
    ++counters_.imu_rejected;
    return SampleStatus::BadQuaternion;
  }
  if (newest_ >= 0 && s.stamp_us <= at(0).t_us) {
    ++counters_.imu_rejected;
    return SampleStatus::OutOfOrder;
  }

  R_imu_ = rotation_of(s.quat_wxyz);
  gyro_ = Eigen::Vector3d(s.gyro[0], s.gyro[1], s.gyro[2]);
  const Eigen::Vector3d accel_world =
      R_imu_ * Eigen::Vector3d(s.accel[0], s.accel[1], s.accel[2]) -
      Eigen::Vector3d(0.0, 0.0, kGravity_mps2);
  const double yaw_imu = rpy_of(R_imu_)(2);

  if (newest_ < 0) {
    newest_ = 0;
    count_ = 1;
    Snapshot& first = history_[0];
    first.t_us = s.stamp_us;
    first.accel_world = accel_world;
    first.yaw_imu = yaw_imu;
    for (AxisFilter& f : first.axis) f.reset(0.0, 0.0, 1e2, 1e2);
    ++counters_.imu_accepted;
    return SampleStatus::Accepted;
  }

  const Snapshot& prev = at(0);
  double dt = static_cast<double>(s.stamp_us - prev.t_us) * kUsToS;
  if (dt > params_.max_imu_gap_s) dt = params_.max_imu_gap_s;
  Snapshot next = prev;
  next.t_us = s.stamp_us;
  next.accel_world = accel_world;
  next.yaw_imu = yaw_imu;
  for (int i = 0; i < 3; ++i) next.axis[i].predict(dt, accel_world(i), params_.imu_accel_sigma_mps2);
  newest_ = (newest_ + 1) % kHistoryTicks;
  if (count_ < kHistoryTicks) ++count_;
  history_[newest_] = next;
  ++counters_.imu_accepted;
  return SampleStatus::Accepted;
}

SampleStatus RobotEstimator::on_mocap(const hal::MocapPose& pose) {
  if (const SampleStatus s = check_pose(pose, params_.max_quat_norm_error); s != SampleStatus::Accepted) {
    ++counters_.mocap_rejected;
    return s;
  }
  if (last_mocap_sample_us_ >= 0 && pose.sample_time_us <= last_mocap_sample_us_) {
    ++counters_.mocap_out_of_order;
    return SampleStatus::OutOfOrder;
  }
  if (newest_ < 0) {
    ++counters_.mocap_rejected;
    return SampleStatus::NoImuYet;
  }

  // The newest snapshot at or before the sample time; the replay starts after it.
  int age = 0;
  while (age < count_ && at(age).t_us > pose.sample_time_us) ++age;
  if (age >= count_) {
    ++counters_.mocap_too_old;
    return SampleStatus::TooOld;
  }

  const double z[3] = {pose.position[0], pose.position[1], pose.position[2]};
  const double r = params_.mocap_pos_sigma_m * params_.mocap_pos_sigma_m;
  Snapshot& base = at(age);
  if (!position_valid_) {
    // First fix: position from mocap, velocity unknown (zero, with a loose variance).
    for (int i = 0; i < 3; ++i) base.axis[i].reset(z[i], 0.0, r, 1.0);
  } else {
    // Advance to the sample time inside the next interval, correct, finish the interval.
    const double a_next[3] = {age > 0 ? at(age - 1).accel_world(0) : base.accel_world(0),
                              age > 0 ? at(age - 1).accel_world(1) : base.accel_world(1),
                              age > 0 ? at(age - 1).accel_world(2) : base.accel_world(2)};
    const double lead = static_cast<double>(pose.sample_time_us - base.t_us) * kUsToS;
    const double step = age > 0 ? static_cast<double>(at(age - 1).t_us - base.t_us) * kUsToS : 0.0;
    const double into = (age > 0 && lead < step) ? lead : 0.0;
    for (int i = 0; i < 3; ++i) {
      AxisFilter f = base.axis[i];
      if (into > 0.0) f.predict(into, a_next[i], params_.imu_accel_sigma_mps2);
      f.correct(z[i] - f.x(0), r);
      if (age > 0) {
        if (step - into > 0.0) f.predict(step - into, a_next[i], params_.imu_accel_sigma_mps2);
        at(age - 1).axis[i] = f;
      } else {
        base.axis[i] = f;
      }
    }
  }
  // Replay the IMU accelerations recorded since, up to the newest snapshot.
  const int first_replayed = position_valid_ ? age - 2 : age - 1;
  for (int a = first_replayed; a >= 0; --a) {
    const Snapshot& from = at(a + 1);
    Snapshot& to = at(a);
    const double dt = static_cast<double>(to.t_us - from.t_us) * kUsToS;
    for (int i = 0; i < 3; ++i) {
      to.axis[i] = from.axis[i];
      to.axis[i].predict(dt, to.accel_world(i), params_.imu_accel_sigma_mps2);
    }
  }
  position_valid_ = true;

  // Yaw offset: mocap yaw against the IMU's yaw at the sample time.
  const double innovation = wrap_angle(yaw_of(pose.quat_wxyz) - (base.yaw_imu + yaw_offset_));
  yaw_offset_ = wrap_angle(yaw_offset_ + (yaw_offset_valid_ ? params_.yaw_offset_gain : 1.0) * innovation);
  yaw_offset_valid_ = true;

  last_mocap_sample_us_ = pose.sample_time_us;
  last_mocap_arrival_us_ = pose.arrival_us;
  ++counters_.mocap_accepted;
  return SampleStatus::Accepted;
}

RobotEstimate RobotEstimator::estimate(TimeUs now_us) const {
  RobotEstimate e;
  if (newest_ < 0) return e;
  const Snapshot& s = at(0);
  e.imu_valid = true;
  e.imu_age_us = now_us - s.t_us;
  const Eigen::Matrix3d R_yaw =
      Eigen::AngleAxisd(yaw_offset_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  e.R_world_body = R_yaw * R_imu_;
  e.rpy_rad = rpy_of(e.R_world_body);
  e.omega_body_radps = gyro_;
  e.omega_world_radps = e.R_world_body * gyro_;
  e.accel_world_mps2 = R_yaw * s.accel_world;
  e.position_valid = position_valid_;
  if (position_valid_) {
    // Extrapolate from the newest IMU stamp to now at the current velocity.
    const double ahead = static_cast<double>(now_us - s.t_us) * kUsToS;
    for (int i = 0; i < 3; ++i) {
      e.position_m(i) = s.axis[i].x(0) + (ahead > 0.0 ? ahead * s.axis[i].x(1) : 0.0);
      e.velocity_mps(i) = s.axis[i].x(1);
    }
  }
  e.mocap_age_us = last_mocap_arrival_us_ >= 0 ? now_us - last_mocap_arrival_us_ : -1;
  e.mocap_stale = last_mocap_arrival_us_ < 0 || e.mocap_age_us > params_.stale_after_us;
  return e;
}

// ---- Box --------------------------------------------------------------------------------------

void BoxEstimator::reset() {
  const EstimatorParams p = params_;
  *this = BoxEstimator{};
  params_ = p;
}

SampleStatus BoxEstimator::on_mocap(const hal::MocapPose& pose) {
  if (const SampleStatus s = check_pose(pose, params_.max_quat_norm_error); s != SampleStatus::Accepted) {
    ++counters_.mocap_rejected;
    return s;
  }
  if (valid_ && pose.sample_time_us <= last_sample_us_) {
    ++counters_.mocap_out_of_order;
    return SampleStatus::OutOfOrder;
  }
  const double yaw = yaw_of(pose.quat_wxyz);
  const Eigen::Matrix3d R = rotation_of(pose.quat_wxyz);
  if (!valid_) up_body_ = R.row(2).transpose();  // world z in the box's axes
  tilt_rad_ = std::acos(std::clamp(R.row(2).dot(up_body_), -1.0, 1.0));
  const double r_pos = params_.mocap_pos_sigma_m * params_.mocap_pos_sigma_m;
  const double r_yaw = params_.mocap_yaw_sigma_rad * params_.mocap_yaw_sigma_rad;
  if (!valid_) {
    x_.reset(pose.position[0], 0.0, r_pos, 1.0);
    y_.reset(pose.position[1], 0.0, r_pos, 1.0);
    yaw_.reset(yaw, 0.0, r_yaw, 1.0);
    valid_ = true;
  } else {
    const double dt = static_cast<double>(pose.sample_time_us - last_sample_us_) * kUsToS;
    x_.predict(dt, 0.0, params_.box_accel_sigma_mps2);
    y_.predict(dt, 0.0, params_.box_accel_sigma_mps2);
    yaw_.predict(dt, 0.0, params_.box_alpha_sigma_radps2);
    const double ex = pose.position[0] - x_.x(0), ey = pose.position[1] - y_.x(0);
    const double eyaw = wrap_angle(yaw - yaw_.x(0));
    if (std::hypot(ex, ey) > params_.box_jump_m || std::fabs(eyaw) > params_.box_jump_rad) {
      // Moved, not measured badly: start again where it is, at rest.
      x_.reset(pose.position[0], 0.0, r_pos, 1.0);
      y_.reset(pose.position[1], 0.0, r_pos, 1.0);
      yaw_.reset(yaw, 0.0, r_yaw, 1.0);
      jumped_at_us_ = pose.arrival_us;
      ++counters_.box_jumps;
    } else {
      x_.correct(ex, r_pos);
      y_.correct(ey, r_pos);
      yaw_.correct(eyaw, r_yaw);
      yaw_.x(0) = wrap_angle(yaw_.x(0));
    }
  }
  last_sample_us_ = pose.sample_time_us;
  last_arrival_us_ = pose.arrival_us;
  ++counters_.mocap_accepted;
  return SampleStatus::Accepted;
}

BoxEstimate BoxEstimator::estimate(TimeUs now_us) const {
  BoxEstimate e;
  if (!valid_) return e;
  const double ahead = static_cast<double>(now_us - last_sample_us_) * kUsToS;
  e.valid = true;
  e.x_m = x_.x(0) + ahead * x_.x(1);
  e.y_m = y_.x(0) + ahead * y_.x(1);
  e.yaw_rad = wrap_angle(yaw_.x(0) + ahead * yaw_.x(1));
  e.vx_mps = x_.x(1);
  e.vy_mps = y_.x(1);
  e.yaw_rate_radps = yaw_.x(1);
  e.age_us = now_us - last_arrival_us_;
  e.jumped_at_us = jumped_at_us_;
  e.tilt_rad = tilt_rad_;
  e.stale = e.age_us > params_.stale_after_us;
  return e;
}

}  // namespace locopush::estimation
