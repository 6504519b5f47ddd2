// IMU samples as three classic CAN frames on the IMU's own bus (can4 by default). Pure.
//
// Ids base+0, base+1, base+2 (base 0x100 by default). Little-endian (Intel) signals:
//
//   frame        id       dlc  signal  start bit  bits  type     LSB
//   IMU_QUAT     base+0   8    qw       0         15    signed   1/16383
//                                qx      15         15    signed   1/16383
//                                qy      30         15    signed   1/16383
//                                qz      45         15    signed   1/16383
//                                seq4    60          4    unsigned sequence mod 16
//   IMU_GYRO     base+1   7    gx, gy, gz  0, 16, 32  16  signed   0.001 rad/s   (±32.767)
//                                seq     48          8    unsigned sequence mod 256
//   IMU_ACCEL    base+2   7    ax, ay, az  0, 16, 32  16  signed   0.005 m/s^2   (±163.8)
//                                seq     48          8    unsigned sequence mod 256
//
// The quaternion (body to world, w first) needs all 8 bytes at 15 bits per component
// (resolution 6.1e-5), which leaves 4 bits for its sequence. A sample is published only when
// all three parts with the same sequence have arrived; parts of different samples are
// discarded and counted. Values beyond a signal's range are clamped by the encoder.
#pragma once

#include "hal/can/can_frame.hpp"
#include "hal/status.hpp"
#include "hal/types.hpp"

#include <cstdint>

namespace locopush::hal {

constexpr std::uint32_t kImuDefaultBaseId = 0x100;
constexpr int kImuFramesPerSample = 3;
constexpr double kImuQuatLsb = 1.0 / 16383.0;
constexpr double kImuGyroLsb = 0.001;   ///< [rad/s]
constexpr double kImuAccelLsb = 0.005;  ///< [m/s^2]

/// Encodes one sample as its three frames (quat, gyro, accel). InvalidCommand (frames
/// untouched) if a value is not finite.
Status encode_imu(const ImuSample& s, std::uint8_t seq, std::uint32_t base_id,
                  CanFrame out[kImuFramesPerSample]);

/// Collects the three parts of a sample.
class ImuAssembler {
 public:
  explicit ImuAssembler(std::uint32_t base_id = kImuDefaultBaseId) : base_id_(base_id) {}

  /// Ok with `out` filled (stamp = arrival of the last part) when `f` completes a sample;
  /// NoData when it was stored as a part; BadFrame if it is no IMU frame or has a wrong
  /// length (nothing stored).
  Status push(const CanFrame& f, TimeUs arrival_us, ImuSample& out);

  /// Parts thrown away because they did not belong with the parts they met.
  std::uint32_t discarded_parts() const { return discarded_; }

 private:
  enum Part { Quat = 0, Gyro = 1, Accel = 2 };
  bool same_sample(int a, int b) const;

  std::uint32_t base_id_;
  bool have_[kImuFramesPerSample] = {};
  std::uint8_t seq_[kImuFramesPerSample] = {};
  ImuSample pending_;
  std::uint32_t discarded_ = 0;
};

}  // namespace locopush::hal
