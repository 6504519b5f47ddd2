#include "hal/can/imu_codec.hpp"

#include <cmath>

namespace locopush::hal {

namespace {

constexpr std::uint8_t kQuatLength = 8;
constexpr std::uint8_t kVectorLength = 7;
constexpr int kQuatBits = 15;
constexpr std::int32_t kQuatMax = (1 << (kQuatBits - 1)) - 1;  // 16383

std::int32_t to_signed(double value, double lsb, std::int32_t limit) {
  const double code = std::round(value / lsb);
  if (code > limit) return limit;
  if (code < -limit) return -limit;
  return static_cast<std::int32_t>(code);
}

bool finite3(const double v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

void put_vector(const double v[3], double lsb, std::uint8_t seq, std::uint32_t id, CanFrame& f) {
  f = CanFrame{};
  f.id = id;
  f.dlc = kVectorLength;
  for (int i = 0; i < 3; ++i) {
    const auto code = static_cast<std::uint16_t>(to_signed(v[i], lsb, 32767));
    f.data[2 * i] = static_cast<std::uint8_t>(code);
    f.data[2 * i + 1] = static_cast<std::uint8_t>(code >> 8);
  }
  f.data[6] = seq;
}

void get_vector(const CanFrame& f, double lsb, double v[3]) {
  for (int i = 0; i < 3; ++i) {
    const auto code = static_cast<std::int16_t>(f.data[2 * i] | (f.data[2 * i + 1] << 8));
    v[i] = code * lsb;
  }
}

std::uint64_t load_le64(const std::uint8_t d[8]) {
  std::uint64_t w = 0;
  for (int i = 7; i >= 0; --i) w = (w << 8) | d[i];
  return w;
}

void store_le64(std::uint64_t w, std::uint8_t d[8]) {
  for (int i = 0; i < 8; ++i) d[i] = static_cast<std::uint8_t>(w >> (8 * i));
}

}  // namespace

Status encode_imu(const ImuSample& s, std::uint8_t seq, std::uint32_t base_id,
                  CanFrame out[kImuFramesPerSample]) {
  const bool quat_finite = std::isfinite(s.quat_wxyz[0]) && std::isfinite(s.quat_wxyz[1]) &&
                           std::isfinite(s.quat_wxyz[2]) && std::isfinite(s.quat_wxyz[3]);
  if (!(quat_finite && finite3(s.gyro) && finite3(s.accel))) return Status::InvalidCommand;

  std::uint64_t w = 0;
  for (int i = 0; i < 4; ++i) {
    const auto code = static_cast<std::uint64_t>(to_signed(s.quat_wxyz[i], kImuQuatLsb, kQuatMax));
    w |= (code & 0x7FFF) << (kQuatBits * i);
  }
  w |= std::uint64_t{seq & 0xFu} << 60;
  out[0] = CanFrame{};
  out[0].id = base_id;
  out[0].dlc = kQuatLength;
  store_le64(w, out[0].data);
  put_vector(s.gyro, kImuGyroLsb, seq, base_id + 1, out[1]);
  put_vector(s.accel, kImuAccelLsb, seq, base_id + 2, out[2]);
  return Status::Ok;
}

bool ImuAssembler::same_sample(int a, int b) const {
  // The quaternion frame carries only the low four bits of the sequence.
  const std::uint8_t mask = (a == Quat || b == Quat) ? 0x0F : 0xFF;
  return (seq_[a] & mask) == (seq_[b] & mask);
}

Status ImuAssembler::push(const CanFrame& f, TimeUs arrival_us, ImuSample& out) {
  if (!is_standard_data_frame(f) || f.id < base_id_ || f.id >= base_id_ + kImuFramesPerSample) {
    return Status::BadFrame;
  }
  const int part = static_cast<int>(f.id - base_id_);
  if (f.dlc != (part == Quat ? kQuatLength : kVectorLength)) return Status::BadFrame;

  if (part == Quat) {
    const std::uint64_t w = load_le64(f.data);
    for (int i = 0; i < 4; ++i) {
      std::int32_t code = static_cast<std::int32_t>((w >> (kQuatBits * i)) & 0x7FFF);
      if (code > kQuatMax) code -= 1 << kQuatBits;  // sign-extend 15 bits
      pending_.quat_wxyz[i] = code * kImuQuatLsb;
    }
    seq_[Quat] = static_cast<std::uint8_t>(w >> 60);
  } else {
    get_vector(f, part == Gyro ? kImuGyroLsb : kImuAccelLsb,
               part == Gyro ? pending_.gyro : pending_.accel);
    seq_[part] = f.data[6];
  }

  if (have_[part]) ++discarded_;  // the older copy of this part never found its partners
  have_[part] = true;
  for (int other = 0; other < kImuFramesPerSample; ++other) {
    if (other != part && have_[other] && !same_sample(part, other)) {
      have_[other] = false;
      ++discarded_;
    }
  }
  if (!(have_[Quat] && have_[Gyro] && have_[Accel])) return Status::NoData;

  for (bool& h : have_) h = false;
  pending_.stamp_us = arrival_us;
  out = pending_;
  return Status::Ok;
}

}  // namespace locopush::hal
