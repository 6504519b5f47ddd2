#include "hal/can/motor_codec.hpp"

#include <cmath>

namespace locopush::hal {

namespace {

constexpr std::uint32_t top_code(int bits) { return (1u << bits) - 1u; }

bool range_ok(double lo, double hi) { return std::isfinite(lo) && std::isfinite(hi) && lo < hi; }

bool all_finite(const JointCommand& c) {
  return std::isfinite(c.q) && std::isfinite(c.dq) && std::isfinite(c.kp) && std::isfinite(c.kd) &&
         std::isfinite(c.tau_ff);
}

bool looks_like_control(const std::uint8_t d[8]) {
  for (int i = 0; i < 7; ++i) {
    if (d[i] != 0xFF) return false;
  }
  return d[7] >= 0xFC && d[7] <= 0xFE;
}

}  // namespace

bool ranges_are_valid(const MotorRanges& r) {
  return range_ok(r.p_min, r.p_max) && range_ok(r.v_min, r.v_max) && range_ok(r.kp_min, r.kp_max) &&
         range_ok(r.kd_min, r.kd_max) && range_ok(r.t_min, r.t_max);
}

std::uint32_t float_to_uint(double x, double min, double max, int bits) {
  if (!(max > min)) return 0;
  const double clamped = x < min ? min : (x > max ? max : x);
  const double code = std::round((clamped - min) * top_code(bits) / (max - min));
  return code >= top_code(bits) ? top_code(bits) : static_cast<std::uint32_t>(code);
}

double uint_to_float(std::uint32_t code, double min, double max, int bits) {
  const std::uint32_t c = code > top_code(bits) ? top_code(bits) : code;
  return min + c * (max - min) / top_code(bits);
}

double quantisation_step(double min, double max, int bits) { return (max - min) / top_code(bits); }

Status encode_command(std::uint8_t motor_id, const JointCommand& c, const MotorRanges& r,
                      CanFrame& out) {
  if (!all_finite(c)) return Status::InvalidCommand;
  const std::uint32_t p = float_to_uint(c.q, r.p_min, r.p_max, kPositionBits);
  const std::uint32_t v = float_to_uint(c.dq, r.v_min, r.v_max, kVelocityBits);
  const std::uint32_t kp = float_to_uint(c.kp, r.kp_min, r.kp_max, kGainBits);
  const std::uint32_t kd = float_to_uint(c.kd, r.kd_min, r.kd_max, kGainBits);
  const std::uint32_t t = float_to_uint(c.tau_ff, r.t_min, r.t_max, kTorqueBits);

  CanFrame f;
  f.id = motor_id;
  f.dlc = kCommandLength;
  f.data[0] = static_cast<std::uint8_t>(p >> 8);
  f.data[1] = static_cast<std::uint8_t>(p);
  f.data[2] = static_cast<std::uint8_t>(v >> 4);
  f.data[3] = static_cast<std::uint8_t>(((v & 0xF) << 4) | (kp >> 8));
  f.data[4] = static_cast<std::uint8_t>(kp);
  f.data[5] = static_cast<std::uint8_t>(kd >> 4);
  f.data[6] = static_cast<std::uint8_t>(((kd & 0xF) << 4) | (t >> 8));
  f.data[7] = static_cast<std::uint8_t>(t);
  if (looks_like_control(f.data)) return Status::InvalidCommand;
  out = f;
  return Status::Ok;
}

Status decode_command(const CanFrame& f, const MotorRanges& r, JointCommand& c) {
  if (!is_standard_data_frame(f) || f.dlc != kCommandLength || looks_like_control(f.data)) {
    return Status::BadFrame;
  }
  const std::uint8_t* d = f.data;
  const std::uint32_t p = (std::uint32_t{d[0]} << 8) | d[1];
  const std::uint32_t v = (std::uint32_t{d[2]} << 4) | (d[3] >> 4);
  const std::uint32_t kp = ((std::uint32_t{d[3]} & 0xF) << 8) | d[4];
  const std::uint32_t kd = (std::uint32_t{d[5]} << 4) | (d[6] >> 4);
  const std::uint32_t t = ((std::uint32_t{d[6]} & 0xF) << 8) | d[7];
  c.q = uint_to_float(p, r.p_min, r.p_max, kPositionBits);
  c.dq = uint_to_float(v, r.v_min, r.v_max, kVelocityBits);
  c.kp = uint_to_float(kp, r.kp_min, r.kp_max, kGainBits);
  c.kd = uint_to_float(kd, r.kd_min, r.kd_max, kGainBits);
  c.tau_ff = uint_to_float(t, r.t_min, r.t_max, kTorqueBits);
  return Status::Ok;
}

Status encode_reply(const MotorReply& reply, std::uint32_t master_id, const MotorRanges& r,
                    CanFrame& out) {
  if (!(std::isfinite(reply.q) && std::isfinite(reply.dq) && std::isfinite(reply.tau))) {
    return Status::InvalidCommand;
  }
  const std::uint32_t p = float_to_uint(reply.q, r.p_min, r.p_max, kPositionBits);
  const std::uint32_t v = float_to_uint(reply.dq, r.v_min, r.v_max, kVelocityBits);
  const std::uint32_t t = float_to_uint(reply.tau, r.t_min, r.t_max, kTorqueBits);
  CanFrame f;
  f.id = master_id;
  f.dlc = kReplyLength;
  f.data[0] = reply.motor_id;
  f.data[1] = static_cast<std::uint8_t>(p >> 8);
  f.data[2] = static_cast<std::uint8_t>(p);
  f.data[3] = static_cast<std::uint8_t>(v >> 4);
  f.data[4] = static_cast<std::uint8_t>(((v & 0xF) << 4) | (t >> 8));
  f.data[5] = static_cast<std::uint8_t>(t);
  out = f;
  return Status::Ok;
}

Status decode_reply(const CanFrame& f, const MotorRanges& r, MotorReply& reply) {
  if (!is_standard_data_frame(f) || f.dlc != kReplyLength) return Status::BadFrame;
  const std::uint8_t* d = f.data;
  const std::uint32_t p = (std::uint32_t{d[1]} << 8) | d[2];
  const std::uint32_t v = (std::uint32_t{d[3]} << 4) | (d[4] >> 4);
  const std::uint32_t t = ((std::uint32_t{d[4]} & 0xF) << 8) | d[5];
  reply.motor_id = d[0];
  reply.q = uint_to_float(p, r.p_min, r.p_max, kPositionBits);
  reply.dq = uint_to_float(v, r.v_min, r.v_max, kVelocityBits);
  reply.tau = uint_to_float(t, r.t_min, r.t_max, kTorqueBits);
  return Status::Ok;
}

CanFrame encode_control(std::uint8_t motor_id, MotorControl what) {
  CanFrame f;
  f.id = motor_id;
  f.dlc = kCommandLength;
  for (int i = 0; i < 7; ++i) f.data[i] = 0xFF;
  f.data[7] = static_cast<std::uint8_t>(what);
  return f;
}

bool decode_control(const CanFrame& f, MotorControl& what) {
  if (!is_standard_data_frame(f) || f.dlc != kCommandLength || !looks_like_control(f.data)) {
    return false;
  }
  what = static_cast<MotorControl>(f.data[7]);
  return true;
}

}  // namespace locopush::hal
