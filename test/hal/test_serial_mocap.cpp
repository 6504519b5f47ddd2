// The termios mocap backend through a pseudo-terminal: raw mode, poses, garbage, split and
// concatenated frames, a hang-up and the reopen, and the rate of reopen attempts.
#include "hal/mocap/serial_mocap.hpp"

#include "alloc_counter.hpp"
#include "mavlink_test_support.hpp"
#include "pty_test_support.hpp"
#include "test_clock.hpp"

#include <CppUTest/TestHarness.h>

#include <termios.h>
#include <unistd.h>

#include <string>
#include <vector>

using namespace locopush::hal;
using locopush::testing::TestClock;
using locopush::testing::append;
using locopush::testing::frame_bytes;
using locopush::testing::mocap;
using locopush::testing::Pty;

namespace {

std::string link_name() { return "/tmp/locopush_test_mocap_" + std::to_string(::getpid()); }

}  // namespace

TEST_GROUP(SerialMocap) {
  TestClock clock;
  Pty* pty = nullptr;
  SerialMocapConfig config;
  SerialMocap* mocap_link = nullptr;
  std::string path;
  MocapPose pose;

  void setup() override {
    path = link_name();
    pty = new Pty(path);
    config.path = path.c_str();
    config.baud = 115200;
    mocap_link = new SerialMocap(config, clock);
    CHECK(mocap_link->open() == Status::Ok);
  }
  void teardown() override {
    delete mocap_link;
    delete pty;
  }
  /// Reads until NoData (bounded), returning the poses.
  std::vector<MocapPose> drain() {
    std::vector<MocapPose> poses;
    for (int i = 0; i < 100 && mocap_link->read(pose) == Status::Ok; ++i) poses.push_back(pose);
    return poses;
  }
};

TEST(SerialMocap, PutsTheTtyInRawModeAtTheConfiguredRate) {
  struct termios tio;
  CHECK(::tcgetattr(pty->slave, &tio) == 0);
  UNSIGNED_LONGS_EQUAL(1, tio.c_cc[VMIN]);
  UNSIGNED_LONGS_EQUAL(0, tio.c_cc[VTIME]);
  CHECK((tio.c_lflag & (ICANON | ECHO | ISIG)) == 0);
  CHECK((tio.c_cflag & CLOCAL) != 0);
  CHECK(::cfgetispeed(&tio) == B115200);
}

TEST(SerialMocap, DeliversRobotAndBoxPosesInTheWorldFrame) {
  std::vector<std::uint8_t> bytes = frame_bytes(mocap(1, 1, 1000, 1.0f, 2.0f, -0.3f));
  append(bytes, frame_bytes(mocap(2, 1, 1000, 3.0f, -1.0f, -0.2f)));
  pty->send(bytes);
  clock.advance(500);
  const std::vector<MocapPose> poses = drain();
  CHECK_EQUAL(2u, poses.size());
  CHECK(poses[0].body == MocapBody::Robot);
  DOUBLES_EQUAL(-2.0, poses[0].position[1], 1e-6);
  DOUBLES_EQUAL(0.3, poses[0].position[2], 1e-6);
  CHECK(poses[1].body == MocapBody::Box);
  DOUBLES_EQUAL(3.0, poses[1].position[0], 1e-6);
  LONGS_EQUAL(clock.now_us(), poses[1].arrival_us);
  CHECK(poses[1].sample_time_us <= poses[1].arrival_us);
  UNSIGNED_LONGS_EQUAL(2, mocap_link->stats().frames_received);
  CHECK(mocap_link->read(pose) == Status::NoData);
}

TEST(SerialMocap, CopesWithGarbageSplitAndConcatenatedFrames) {
  const std::vector<std::uint8_t> first = frame_bytes(mocap(1, 1, 1000));
  std::vector<std::uint8_t> bytes = {0xFD, 0x00, 0x42, 0xFE, 0x13};
  bytes.insert(bytes.end(), first.begin(), first.begin() + 20);
  pty->send(bytes);
  CHECK(mocap_link->read(pose) == Status::NoData);

  bytes.assign(first.begin() + 20, first.end());
  append(bytes, frame_bytes(mocap(1, 2, 2000)));
  append(bytes, frame_bytes(mocap(2, 1, 2000)));
  pty->send(bytes);
  CHECK_EQUAL(3u, drain().size());
  CHECK(mocap_link->parser_counters().garbage_bytes >= 4);
}

TEST(SerialMocap, DropsAndCountsPosesOfUnknownBodiesAndBadFrames) {
  std::vector<std::uint8_t> bytes = frame_bytes(mocap(7, 1, 1000));  // nobody's compid
  std::vector<std::uint8_t> corrupt = frame_bytes(mocap(1, 1, 1000));
  corrupt[15] ^= 0xFF;
  append(bytes, corrupt);
  pty->send(bytes);
  CHECK(drain().empty());
  UNSIGNED_LONGS_EQUAL(1, mocap_link->stats().rejected_values);
  UNSIGNED_LONGS_EQUAL(1, mocap_link->stats().bad_frames);
}

TEST(SerialMocap, ReportsAHangUpAndReopensAtABoundedRate) {
  pty->send(frame_bytes(mocap(1, 1, 1000)));
  CHECK_EQUAL(1u, drain().size());

  pty->close_pair();  // the adapter is unplugged
  CHECK(mocap_link->read(pose) == Status::Closed);
  CHECK_FALSE(mocap_link->is_open());
  UNSIGNED_LONGS_EQUAL(1, mocap_link->hangups());

  pty->make();  // plugged in again under the same name
  clock.advance(config.reopen_interval_us / 2);
  CHECK(mocap_link->read(pose) == Status::Closed);  // too early to try again
  clock.advance(config.reopen_interval_us / 2);
  CHECK(mocap_link->read(pose) == Status::NoData);  // reopened, nothing sent yet
  CHECK_TRUE(mocap_link->is_open());
  UNSIGNED_LONGS_EQUAL(1, mocap_link->reopens());

  pty->send(frame_bytes(mocap(1, 2, 2000)));
  CHECK(mocap_link->read(pose) == Status::Ok);
}

TEST(SerialMocap, KeepsTryingADeviceThatIsNotThereYet) {
  SerialMocapConfig missing = config;
  const std::string nowhere = path + "_absent";
  missing.path = nowhere.c_str();
  SerialMocap absent(missing, clock);
  CHECK(absent.open() == Status::Closed);
  CHECK(absent.read(pose) == Status::Closed);
  UNSIGNED_LONGS_EQUAL(0, absent.reopens());
}

TEST(SerialMocap, RefusesABaudRateTermiosDoesNotKnow) {
  SerialMocapConfig odd = config;
  odd.baud = 123456;
  SerialMocap link(odd, clock);
  CHECK(link.open() == Status::BadConfig);
}

TEST(SerialMocap, CountsASilenceLongerThanTheStaleLimitOnce) {
  for (int i = 0; i < 10; ++i) {
    clock.advance(10000);
    mocap_link->read(pose);
  }
  UNSIGNED_LONGS_EQUAL(1, mocap_link->stats().timeouts);
}

TEST(SerialMocap, ReadsWithoutTouchingTheHeap) {
  std::vector<std::uint8_t> bytes;
  for (int i = 1; i <= 10; ++i) append(bytes, frame_bytes(mocap(1, i, 1000 * i)));
  pty->send(bytes);
  int poses = 0;
  {
    locopush::testing::HeapWindow window;
    for (int i = 0; i < 20; ++i) poses += mocap_link->read(pose) == Status::Ok;
    UNSIGNED_LONGS_EQUAL(0, window.counts().allocations());
  }
  LONGS_EQUAL(10, poses);
}
