// The IMU over SocketCAN, through a socketpair: complete samples, lost parts, stalls, a
// garbled quaternion, bus-off.
#include "hal/can/socketcan_imu.hpp"

#include "can_emulator.hpp"

#include <CppUTest/TestHarness.h>

#include <linux/can/error.h>

using namespace locopush::hal;
using locopush::testing::SocketpairOpener;
using locopush::testing::TestClock;
using locopush::testing::make_can_frame;
using locopush::testing::to_can_frame;
using locopush::testing::write_can_frame;

TEST_GROUP(SocketCanImu) {
  TestClock clock;
  SocketpairOpener opener{5};  // the IMU is bus 4
  CanImuConfig config;
  SocketCanImu* imu = nullptr;
  ImuSample out;
  std::uint8_t seq = 0;

  void setup() override {
    imu = new SocketCanImu(config, clock, opener);
    CHECK(imu->open() == Status::Ok);
  }
  void teardown() override { delete imu; }

  /// The IMU sends one sample (all parts, or those in `parts`).
  void publish(double yaw_rate, std::initializer_list<int> parts = {0, 1, 2}) {
    ImuSample s;
    s.gyro[2] = yaw_rate;
    s.accel[2] = 9.81;
    CanFrame frames[kImuFramesPerSample];
    CHECK(encode_imu(s, seq++, config.base_id, frames) == Status::Ok);
    for (int p : parts) CHECK_TRUE(write_can_frame(opener.far_end(4), to_can_frame(frames[p])));
  }
};

TEST(SocketCanImu, OpensCan4WithOneFilterPerPart) {
  STRCMP_EQUAL("can4", opener.names[0].c_str());
  CHECK_EQUAL(3u, opener.last_filters.size());
  UNSIGNED_LONGS_EQUAL(0x102, opener.last_filters[2].id);
}

TEST(SocketCanImu, DeliversTheNewestCompleteSample) {
  CHECK(imu->read(out) == Status::NoData);
  publish(0.1);
  publish(0.2);
  clock.advance(1000);
  CHECK(imu->read(out) == Status::Ok);
  DOUBLES_EQUAL(0.2, out.gyro[2], kImuGyroLsb);
  DOUBLES_EQUAL(9.81, out.accel[2], kImuAccelLsb);
  DOUBLES_EQUAL(1.0, out.quat_wxyz[0], kImuQuatLsb);
  LONGS_EQUAL(clock.now_us(), out.stamp_us);
  CHECK(imu->read(out) == Status::NoData);
  UNSIGNED_LONGS_EQUAL(6, imu->stats().frames_received);
}

TEST(SocketCanImu, DropsASampleWithALostPartAndCountsTheStall) {
  publish(0.1, {0, 2});  // gyro frame lost
  publish(0.3);
  CHECK(imu->read(out) == Status::Ok);
  DOUBLES_EQUAL(0.3, out.gyro[2], kImuGyroLsb);
  UNSIGNED_LONGS_EQUAL(2, imu->discarded_parts());
  for (int ms = 0; ms < 5; ++ms) {
    clock.advance(1000);
    CHECK(imu->read(out) == Status::NoData);
  }
  UNSIGNED_LONGS_EQUAL(1, imu->stats().timeouts);
}

TEST(SocketCanImu, RefusesAQuaternionThatIsNoRotation) {
  CanFrame frames[kImuFramesPerSample];
  ImuSample s;
  s.quat_wxyz[0] = 0.5;  // |q| = 0.5
  CHECK(encode_imu(s, 1, config.base_id, frames) == Status::Ok);
  for (const CanFrame& f : frames) write_can_frame(opener.far_end(4), to_can_frame(f));
  CHECK(imu->read(out) == Status::NoData);
  UNSIGNED_LONGS_EQUAL(1, imu->stats().rejected_values);
}

TEST(SocketCanImu, CountsForeignFramesAndReportsBusOff) {
  write_can_frame(opener.far_end(4), make_can_frame(0x100, {1, 2, 3}));  // quaternion too short
  write_can_frame(opener.far_end(4), make_can_frame(0x200, {1, 2, 3, 4, 5, 6, 7}));
  CHECK(imu->read(out) == Status::NoData);
  UNSIGNED_LONGS_EQUAL(2, imu->stats().bad_frames);
  write_can_frame(opener.far_end(4),
                  make_can_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0}));
  CHECK(imu->read(out) == Status::DeviceError);
  CHECK(imu->bus_stats().state == BusState::BusOff);
}
