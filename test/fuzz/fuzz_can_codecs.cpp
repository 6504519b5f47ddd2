// libFuzzer target: the Mini-Cheetah and IMU codecs and the error-frame decoder. The first
// byte picks a case; the rest is a frame (id, dlc, data) or raw doubles for the encoders.
// Decoders must never produce a non-finite value; encoders must refuse non-finite input and
// otherwise round-trip within half a step of the clamped value.
#include "hal/can/can_frame.hpp"
#include "hal/can/imu_codec.hpp"
#include "hal/can/motor_codec.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace locopush::hal;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

CanFrame frame_from(const std::uint8_t* d, std::size_t n) {
  CanFrame f;
  if (n >= 4) std::memcpy(&f.id, d, 4);
  if (n >= 5) f.dlc = d[4] % 9;
  for (std::size_t i = 0; i < 8 && 5 + i < n; ++i) f.data[i] = d[5 + i];
  return f;
}

double clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

void near(double want, double got, double lo, double hi, int bits) {
  require(std::fabs(clamp(want, lo, hi) - got) <= quantisation_step(lo, hi, bits) * 0.5000001);
}

void encode_command_case(const std::uint8_t* d, std::size_t n) {
  double v[5] = {};
  std::memcpy(v, d, n < sizeof(v) ? n : sizeof(v));
  JointCommand c{v[0], v[1], v[2], v[3], v[4]};
  const MotorRanges r;
  CanFrame f;
  const bool finite = std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) &&
                      std::isfinite(v[3]) && std::isfinite(v[4]);
  const Status s = encode_command(1, c, r, f);
  if (!finite) {
    require(s == Status::InvalidCommand);
    return;
  }
  if (s != Status::Ok) return;  // the one refused shape: it would read as a control frame
  JointCommand back;
  require(decode_command(f, r, back) == Status::Ok);
  near(c.q, back.q, r.p_min, r.p_max, kPositionBits);
  near(c.dq, back.dq, r.v_min, r.v_max, kVelocityBits);
  near(c.kp, back.kp, r.kp_min, r.kp_max, kGainBits);
  near(c.kd, back.kd, r.kd_min, r.kd_max, kGainBits);
  near(c.tau_ff, back.tau_ff, r.t_min, r.t_max, kTorqueBits);
}

void decode_case(const CanFrame& f) {
  const MotorRanges r;
  MotorReply reply;
  if (decode_reply(f, r, reply) == Status::Ok) {
    require(std::isfinite(reply.q) && std::isfinite(reply.dq) && std::isfinite(reply.tau));
    require(reply.q >= r.p_min && reply.q <= r.p_max);
  }
  JointCommand c;
  MotorControl what;
  const bool control = decode_control(f, what);
  const bool command = decode_command(f, r, c) == Status::Ok;
  require(!(control && command));
  if (command) require(std::isfinite(c.q) && c.kp >= r.kp_min && c.kd <= r.kd_max);
  CanErrorReport report;
  if (decode_error_frame(f, report)) {
    const BusState s = next_bus_state(BusState::Active, report);
    require(s <= BusState::BusOff);
  }
}

void imu_case(const std::uint8_t* d, std::size_t n) {
  static ImuAssembler assembler;
  ImuSample out;
  for (std::size_t at = 0; at + 13 <= n; at += 13) {
    CanFrame f = frame_from(d + at, 13);
    f.id = kImuDefaultBaseId + (f.id % 4);  // mostly the three IMU ids
    if (assembler.push(f, 0, out) == Status::Ok) {
      for (double q : out.quat_wxyz) require(std::isfinite(q) && std::fabs(q) <= 1.0001);
      for (int i = 0; i < 3; ++i)
        require(std::isfinite(out.gyro[i]) && std::isfinite(out.accel[i]));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t* d = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 3) {
    case 0: encode_command_case(d, n); break;
    case 1: decode_case(frame_from(d, n)); break;
    case 2: imu_case(d, n); break;
  }
  return 0;
}
