#include "hal/can/socketcan_imu.hpp"

#include <cmath>

namespace locopush::hal {

namespace {

constexpr int kMaxFramesPerRead = 48;  // 16 samples' worth per read()

bool unit_quaternion(const ImuSample& s) {
  const double* q = s.quat_wxyz;
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  return std::fabs(n2 - 1.0) <= 0.02;  // |q| within 1% of one
}

}  // namespace

SocketCanImu::SocketCanImu(const CanImuConfig& config, const Clock& clock, CanSocketOpener& opener,
                           CanLog* log)
    : config_(config), clock_(clock), opener_(opener), log_(log), assembler_(config.base_id) {}

Status SocketCanImu::open() {
  if (config_.interface == nullptr || config_.base_id + kImuFramesPerSample - 1 > kCanSffMask) {
    return Status::BadConfig;
  }
  const CanIdFilter parts[] = {exact_standard_id(config_.base_id),
                               exact_standard_id(config_.base_id + 1),
                               exact_standard_id(config_.base_id + 2)};
  last_sample_us_ = clock_.now_us();
  return channel_.open(opener_, config_.log_bus, config_.interface, parts, 3, &stats_, log_);
}

void SocketCanImu::close() { channel_.close(); }

Status SocketCanImu::read(ImuSample& sample) {
  const TimeUs now = clock_.now_us();
  CanFrame frames[kMaxFramesPerRead];
  const int n = channel_.receive(frames, kMaxFramesPerRead, now);
  bool fresh = false;
  for (int i = 0; i < n; ++i) {
    ImuSample s;
    const Status st = assembler_.push(frames[i], now, s);
    if (st == Status::BadFrame) {
      ++stats_.bad_frames;
    } else if (st == Status::Ok && !unit_quaternion(s)) {
      ++stats_.rejected_values;
    } else if (st == Status::Ok) {
      sample = s;
      fresh = true;
    }
  }
  if (fresh) {
    last_sample_us_ = now;
    overdue_ = false;
  } else if (last_sample_us_ >= 0 && now - last_sample_us_ > config_.sample_timeout_us &&
             !overdue_) {
    overdue_ = true;
    ++stats_.timeouts;
  }
  if (channel_.state() == BusState::BusOff) return Status::DeviceError;
  return fresh ? Status::Ok : Status::NoData;
}

}  // namespace locopush::hal
