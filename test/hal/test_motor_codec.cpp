// The Mini-Cheetah codec against the protocol definition: hand-computed frames, round trips
// over every field's whole range, clamping, control frames and refused inputs.
#include "hal/can/motor_codec.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>

using namespace locopush::hal;

namespace {

void check_bytes(const CanFrame& f, std::initializer_list<unsigned> expected) {
  UNSIGNED_LONGS_EQUAL(expected.size(), f.dlc);
  int i = 0;
  for (unsigned b : expected) {
    UNSIGNED_LONGS_EQUAL(b, f.data[i]);
    ++i;
  }
}

JointCommand command(double q, double dq, double kp, double kd, double tau) {
  JointCommand c;
  c.q = q;
  c.dq = dq;
  c.kp = kp;
  c.kd = kd;
  c.tau_ff = tau;
  return c;
}

}  // namespace

TEST_GROUP(MotorCodec) {
  MotorRanges r;  // defaults: p ±12.5, v ±30, kp 0..500, kd 0..5, t ±40
  CanFrame f;
};

TEST(MotorCodec, MapsRangeEndsToTheFirstAndLastCode) {
  UNSIGNED_LONGS_EQUAL(0, float_to_uint(-12.5, -12.5, 12.5, 16));
  UNSIGNED_LONGS_EQUAL(65535, float_to_uint(12.5, -12.5, 12.5, 16));
  UNSIGNED_LONGS_EQUAL(4095, float_to_uint(5.0, 0.0, 5.0, 12));
  DOUBLES_EQUAL(-40.0, uint_to_float(0, -40.0, 40.0, 12), 0.0);
  DOUBLES_EQUAL(40.0, uint_to_float(4095, -40.0, 40.0, 12), 0.0);
  DOUBLES_EQUAL(40.0, uint_to_float(9999, -40.0, 40.0, 12), 0.0);  // above the top code
}

// q = 1.0:  p  = round((1 + 12.5) * 65535 / 25) = round(35388.9)  = 35389 = 0x8A3D
// dq = -2:  v  = round((-2 + 30) * 4095 / 60)   = 1911            = 0x777
// kp = 40:  kp = round(40 * 4095 / 500)         = round(327.6)    = 328   = 0x148
// kd = 1:   kd = round(1 * 4095 / 5)            = 819             = 0x333
// tau = 5:  t  = round((5 + 40) * 4095 / 80)    = round(2303.44)  = 2303  = 0x8FF
// bytes: 8A 3D | 77 | 7<<4|1 = 71 | 48 | 33 | 3<<4|8 = 38 | FF
TEST(MotorCodec, EncodesAHandComputedCommand) {
  CHECK(encode_command(2, command(1.0, -2.0, 40.0, 1.0, 5.0), r, f) == Status::Ok);
  UNSIGNED_LONGS_EQUAL(2, f.id);
  check_bytes(f, {0x8A, 0x3D, 0x77, 0x71, 0x48, 0x33, 0x38, 0xFF});
}

// All zero: p = round(32767.5) = 32768 = 0x8000, v = round(2047.5) = 0x800, kp = kd = 0,
// t = round(2047.5) = 0x800: 80 00 80 00 00 00 08 00.
TEST(MotorCodec, EncodesAnAllZeroCommandAtMidScale) {
  CHECK(encode_command(1, JointCommand{}, r, f) == Status::Ok);
  check_bytes(f, {0x80, 0x00, 0x80, 0x00, 0x00, 0x00, 0x08, 0x00});
}

// Reply 02 70 A3 8C C6 80: id 2, p = 0x70A3 = 28835 -> -12.5 + 28835 * 25 / 65535 = -1.50015,
// v = 0x8CC = 2252 -> -30 + 2252 * 60 / 4095 = 2.99634, t = 0x680 = 1664 -> -40 + 1664 * 80 / 4095
// = -7.49206 (the encoding of q = -1.5, dq = 3, tau = -7.5: see the next test).
TEST(MotorCodec, DecodesAHandComputedReply) {
  f.id = 0;
  f.dlc = 6;
  const std::uint8_t bytes[] = {0x02, 0x70, 0xA3, 0x8C, 0xC6, 0x80};
  for (int i = 0; i < 6; ++i) f.data[i] = bytes[i];
  MotorReply reply;
  CHECK(decode_reply(f, r, reply) == Status::Ok);
  UNSIGNED_LONGS_EQUAL(2, reply.motor_id);
  DOUBLES_EQUAL(-12.5 + 28835 * 25.0 / 65535, reply.q, 1e-12);
  DOUBLES_EQUAL(-30.0 + 2252 * 60.0 / 4095, reply.dq, 1e-12);
  DOUBLES_EQUAL(-40.0 + 1664 * 80.0 / 4095, reply.tau, 1e-12);
}

TEST(MotorCodec, EncodesTheReplyOfTheSameValues) {
  MotorReply reply{2, -1.5, 3.0, -7.5};
  CHECK(encode_reply(reply, 0x000, r, f) == Status::Ok);
  UNSIGNED_LONGS_EQUAL(0, f.id);
  check_bytes(f, {0x02, 0x70, 0xA3, 0x8C, 0xC6, 0x80});
}

TEST(MotorCodec, RoundTripsEveryCommandFieldOverItsRangeWithinHalfAStep) {
  struct Field {
    double JointCommand::*member;
    double lo, hi;
    int bits;
  };
  const Field fields[] = {{&JointCommand::q, r.p_min, r.p_max, kPositionBits},
                          {&JointCommand::dq, r.v_min, r.v_max, kVelocityBits},
                          {&JointCommand::kp, r.kp_min, r.kp_max, kGainBits},
                          {&JointCommand::kd, r.kd_min, r.kd_max, kGainBits},
                          {&JointCommand::tau_ff, r.t_min, r.t_max, kTorqueBits}};
  constexpr int kSamples = 20000;  // several per code for the 12-bit fields
  for (const Field& field : fields) {
    const double half_step = quantisation_step(field.lo, field.hi, field.bits) / 2;
    for (int i = 0; i <= kSamples; ++i) {
      JointCommand c;
      c.*field.member = field.lo + (field.hi - field.lo) * i / kSamples;
      JointCommand back;
      CHECK(encode_command(1, c, r, f) == Status::Ok);
      CHECK(decode_command(f, r, back) == Status::Ok);
      DOUBLES_EQUAL(c.*field.member, back.*field.member, half_step * (1 + 1e-9));
    }
  }
}

TEST(MotorCodec, RoundTripsEveryReplyFieldOverItsRangeWithinHalfAStep) {
  constexpr int kSamples = 20000;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = static_cast<double>(i) / kSamples;
    MotorReply in{3, r.p_min + 25.0 * s, r.v_min + 60.0 * s, r.t_min + 80.0 * s};
    MotorReply out;
    CHECK(encode_reply(in, 0, r, f) == Status::Ok);
    CHECK(decode_reply(f, r, out) == Status::Ok);
    UNSIGNED_LONGS_EQUAL(3, out.motor_id);
    DOUBLES_EQUAL(in.q, out.q, quantisation_step(r.p_min, r.p_max, 16) / 2 * (1 + 1e-9));
    DOUBLES_EQUAL(in.dq, out.dq, quantisation_step(r.v_min, r.v_max, 12) / 2 * (1 + 1e-9));
    DOUBLES_EQUAL(in.tau, out.tau, quantisation_step(r.t_min, r.t_max, 12) / 2 * (1 + 1e-9));
  }
}

TEST(MotorCodec, ClampsOutOfRangeValuesToTheRangeEnds) {
  JointCommand back;
  CHECK(encode_command(1, command(100.0, -100.0, -5.0, 9.0, 1e6), r, f) == Status::Ok);
  CHECK(decode_command(f, r, back) == Status::Ok);
  DOUBLES_EQUAL(r.p_max, back.q, 0.0);
  DOUBLES_EQUAL(r.v_min, back.dq, 0.0);
  DOUBLES_EQUAL(r.kp_min, back.kp, 0.0);
  DOUBLES_EQUAL(r.kd_max, back.kd, 0.0);
  DOUBLES_EQUAL(r.t_max, back.tau_ff, 0.0);
}

TEST(MotorCodec, HonoursConfiguredRanges) {
  MotorRanges wide;
  wide.v_min = -45.0;
  wide.v_max = 45.0;
  JointCommand back;
  CHECK(encode_command(1, command(0.0, 40.0, 0.0, 0.0, 0.0), wide, f) == Status::Ok);
  CHECK(decode_command(f, wide, back) == Status::Ok);
  DOUBLES_EQUAL(40.0, back.dq, quantisation_step(-45.0, 45.0, 12));
  CHECK_TRUE(ranges_are_valid(wide));
  wide.kp_max = wide.kp_min;
  CHECK_FALSE(ranges_are_valid(wide));
}

TEST(MotorCodec, RefusesNonFiniteCommandsAndLeavesTheFrameAlone) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  double JointCommand::*members[] = {&JointCommand::q, &JointCommand::dq, &JointCommand::kp,
                                     &JointCommand::kd, &JointCommand::tau_ff};
  for (double v : bad) {
    for (auto m : members) {
      JointCommand c;
      c.*m = v;
      CanFrame untouched;
      untouched.id = 0x7AB;
      CHECK(encode_command(1, c, r, untouched) == Status::InvalidCommand);
      UNSIGNED_LONGS_EQUAL(0x7AB, untouched.id);
      UNSIGNED_LONGS_EQUAL(0, untouched.dlc);
    }
  }
  MotorReply reply;
  reply.tau = std::numeric_limits<double>::quiet_NaN();
  CHECK(encode_reply(reply, 0, r, f) == Status::InvalidCommand);
}

TEST(MotorCodec, BuildsAndRecognisesTheThreeControlFrames) {
  const MotorControl all[] = {MotorControl::EnterMotorMode, MotorControl::ExitMotorMode,
                              MotorControl::ZeroPosition};
  const unsigned last_byte[] = {0xFC, 0xFD, 0xFE};
  for (int i = 0; i < 3; ++i) {
    f = encode_control(3, all[i]);
    UNSIGNED_LONGS_EQUAL(3, f.id);
    check_bytes(f, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, last_byte[i]});
    MotorControl what;
    CHECK_TRUE(decode_control(f, what));
    CHECK(what == all[i]);
    JointCommand c;
    CHECK(decode_command(f, r, c) == Status::BadFrame);  // never read as a command
  }
}

// p, v, kp, kd at their maxima and tau = 39.97 (t = round(79.97 * 4095 / 80) = 4093 = 0xFFD)
// would put FF FF FF FF FF FF FF FD on the bus: "exit motor mode".
TEST(MotorCodec, RefusesACommandThatWouldReadAsAControlFrame) {
  CHECK(encode_command(1, command(12.5, 30.0, 500.0, 5.0, 39.97), r, f) == Status::InvalidCommand);
  CHECK(encode_command(1, command(12.5, 30.0, 500.0, 5.0, 39.90), r, f) == Status::Ok);
}

TEST(MotorCodec, RejectsFramesOfTheWrongShape) {
  MotorReply reply;
  JointCommand c;
  CHECK(encode_reply(MotorReply{1, 0.0, 0.0, 0.0}, 0, r, f) == Status::Ok);
  f.dlc = 5;
  CHECK(decode_reply(f, r, reply) == Status::BadFrame);
  f.dlc = 8;
  CHECK(decode_reply(f, r, reply) == Status::BadFrame);
  CHECK(decode_command(f, r, c) == Status::Ok);
  f.id |= kCanRtrFlag;
  CHECK(decode_command(f, r, c) == Status::BadFrame);
  f.id = 1 | kCanEffFlag;
  CHECK(decode_command(f, r, c) == Status::BadFrame);
  f.id = 1 | kCanErrFlag;
  CHECK(decode_command(f, r, c) == Status::BadFrame);
}
