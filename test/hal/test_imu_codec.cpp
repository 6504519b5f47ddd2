// The IMU frame layout (imu_codec.hpp): hand-computed frames, round trips, clamping, and the
// assembler that only publishes a sample whose three parts carry the same sequence.
#include "hal/can/imu_codec.hpp"

#include <CppUTest/TestHarness.h>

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

ImuSample sample(double qw, double qx, double qy, double qz) {
  ImuSample s;
  s.quat_wxyz[0] = qw;
  s.quat_wxyz[1] = qx;
  s.quat_wxyz[2] = qy;
  s.quat_wxyz[3] = qz;
  return s;
}

}  // namespace

TEST_GROUP(ImuCodec) {
  CanFrame frames[kImuFramesPerSample];
  ImuAssembler assembler;
  ImuSample out;
};

// q = (1, 0, 0, 0): qw code 16383 = 0x3FFF in bits 0..14, seq 0x2A -> low nibble 0xA in bits
// 60..63: the word is 0xA000'0000'0000'3FFF, little endian FF 3F 00 00 00 00 00 A0.
// gyro (0.001, -0.002, 1.0) rad/s = (1, -2, 1000) LSB = 01 00 | FE FF | E8 03, then seq 2A.
// accel z 9.81 m/s^2 = 1962 LSB = 0x07AA -> AA 07.
TEST(ImuCodec, EncodesAHandComputedSample) {
  ImuSample s = sample(1, 0, 0, 0);
  s.gyro[0] = 0.001;
  s.gyro[1] = -0.002;
  s.gyro[2] = 1.0;
  s.accel[2] = 9.81;
  CHECK(encode_imu(s, 0x2A, 0x100, frames) == Status::Ok);
  UNSIGNED_LONGS_EQUAL(0x100, frames[0].id);
  UNSIGNED_LONGS_EQUAL(0x101, frames[1].id);
  UNSIGNED_LONGS_EQUAL(0x102, frames[2].id);
  check_bytes(frames[0], {0xFF, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0xA0});
  check_bytes(frames[1], {0x01, 0x00, 0xFE, 0xFF, 0xE8, 0x03, 0x2A});
  check_bytes(frames[2], {0x00, 0x00, 0x00, 0x00, 0xAA, 0x07, 0x2A});
}

// q = (0.6, -0.8, 0, 0): 9829.8 -> 9830 = 0x2666; -13106.4 -> -13106, as 15 bits
// 32768 - 13106 = 0x4CCE, shifted by 15: 0x2667'0000. Word 0x7000'0000'2667'2666 (seq 7).
TEST(ImuCodec, PacksNegativeQuaternionComponentsAsFifteenBitTwosComplement) {
  CHECK(encode_imu(sample(0.6, -0.8, 0, 0), 7, 0x100, frames) == Status::Ok);
  check_bytes(frames[0], {0x66, 0x26, 0x67, 0x26, 0x00, 0x00, 0x00, 0x70});
}

TEST(ImuCodec, RoundTripsWithinHalfAnLsb) {
  for (int i = 0; i < 2000; ++i) {
    const double a = -1.0 + i / 1000.0;  // -1 .. 1
    ImuSample s = sample(a, -a * 0.5, 0.25, -0.125);
    for (int k = 0; k < 3; ++k) {
      s.gyro[k] = a * 32.0 * (k + 1) / 3;
      s.accel[k] = -a * 160.0 * (k + 1) / 3;
    }
    const auto seq = static_cast<std::uint8_t>(i);
    CHECK(encode_imu(s, seq, kImuDefaultBaseId, frames) == Status::Ok);
    CHECK(assembler.push(frames[0], 5, out) == Status::NoData);
    CHECK(assembler.push(frames[1], 6, out) == Status::NoData);
    CHECK(assembler.push(frames[2], 7, out) == Status::Ok);
    LONGS_EQUAL(7, out.stamp_us);
    for (int k = 0; k < 4; ++k)
      DOUBLES_EQUAL(s.quat_wxyz[k], out.quat_wxyz[k], kImuQuatLsb / 2 + 1e-12);
    for (int k = 0; k < 3; ++k) {
      DOUBLES_EQUAL(s.gyro[k], out.gyro[k], kImuGyroLsb / 2 + 1e-12);
      DOUBLES_EQUAL(s.accel[k], out.accel[k], kImuAccelLsb / 2 + 1e-12);
    }
  }
  UNSIGNED_LONGS_EQUAL(0, assembler.discarded_parts());
}

TEST(ImuCodec, ClampsValuesBeyondTheSignalRange) {
  ImuSample s = sample(1, 0, 0, 0);
  s.gyro[0] = 100.0;
  s.accel[1] = -1000.0;
  CHECK(encode_imu(s, 0, 0x100, frames) == Status::Ok);
  for (const CanFrame& f : frames) assembler.push(f, 0, out);
  DOUBLES_EQUAL(32.767, out.gyro[0], 1e-9);
  DOUBLES_EQUAL(-163.835, out.accel[1], 1e-9);
}

TEST(ImuCodec, RefusesNonFiniteSamples) {
  ImuSample s = sample(1, 0, 0, 0);
  s.accel[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK(encode_imu(s, 0, 0x100, frames) == Status::InvalidCommand);
  s.accel[2] = 0.0;
  s.quat_wxyz[1] = std::numeric_limits<double>::infinity();
  CHECK(encode_imu(s, 0, 0x100, frames) == Status::InvalidCommand);
}

TEST(ImuCodec, PublishesWhateverOrderThePartsArriveIn) {
  CHECK(encode_imu(sample(1, 0, 0, 0), 3, 0x100, frames) == Status::Ok);
  CHECK(assembler.push(frames[2], 1, out) == Status::NoData);
  CHECK(assembler.push(frames[0], 2, out) == Status::NoData);
  CHECK(assembler.push(frames[1], 3, out) == Status::Ok);
}

TEST(ImuCodec, DiscardsPartsOfASampleThatNeverCompleted) {
  CanFrame older[kImuFramesPerSample];
  CHECK(encode_imu(sample(1, 0, 0, 0), 10, 0x100, older) == Status::Ok);
  CHECK(encode_imu(sample(0, 1, 0, 0), 11, 0x100, frames) == Status::Ok);
  assembler.push(older[0], 0, out);
  assembler.push(older[1], 0, out);  // sample 10 loses its accel frame
  CHECK(assembler.push(frames[0], 1, out) == Status::NoData);
  CHECK(assembler.push(frames[1], 1, out) == Status::NoData);
  CHECK(assembler.push(frames[2], 1, out) == Status::Ok);
  DOUBLES_EQUAL(1.0, out.quat_wxyz[1], kImuQuatLsb);
  UNSIGNED_LONGS_EQUAL(2, assembler.discarded_parts());
}

// The quaternion carries only seq mod 16; gyro and accel carry seq mod 256, so parts 16
// samples apart are still told apart by those two.
TEST(ImuCodec, TellsSamplesSixteenApartByTheFullSequence) {
  CanFrame later[kImuFramesPerSample];
  CHECK(encode_imu(sample(1, 0, 0, 0), 0x05, 0x100, frames) == Status::Ok);
  CHECK(encode_imu(sample(1, 0, 0, 0), 0x15, 0x100, later) == Status::Ok);
  assembler.push(frames[0], 0, out);
  assembler.push(later[1], 0, out);
  CHECK(assembler.push(frames[2], 0, out) == Status::NoData);  // gyro 0x15 vs accel 0x05
  UNSIGNED_LONGS_EQUAL(1, assembler.discarded_parts());
}

TEST(ImuCodec, RejectsForeignIdsAndWrongLengths) {
  CHECK(encode_imu(sample(1, 0, 0, 0), 0, 0x100, frames) == Status::Ok);
  CanFrame f = frames[1];
  f.dlc = 8;
  CHECK(assembler.push(f, 0, out) == Status::BadFrame);
  f = frames[0];
  f.dlc = 7;
  CHECK(assembler.push(f, 0, out) == Status::BadFrame);
  f.id = 0x103;
  CHECK(assembler.push(f, 0, out) == Status::BadFrame);
  f = frames[0];
  f.id |= kCanEffFlag;
  CHECK(assembler.push(f, 0, out) == Status::BadFrame);
}
