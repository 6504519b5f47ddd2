// The robot config parser: a complete file, defaults, comments, and every error with its line.
#include "firmware/robot/robot_config.hpp"

#include <CppUTest/TestHarness.h>

#include <cstring>
#include <string>

using namespace locopush;
using robot::RobotConfig;
using robot::RobotConfigResult;
using robot::RobotConfigStatus;

namespace {

const char* const kFullFile =
    "# the lab's A1\n"
    "can_fr = vcan0\n"
    "can_fl=vcan1\n"
    "  can_rr =\tvcan2   \n"
    "can_rl = vcan3 # trailing comment\n"
    "can_imu = vcan9\r\n"
    "\n"
    "mocap_device = /dev/ttyACM1\n"
    "mocap_baud = 115200\n"
    "mocap_robot_id = 7\n"
    "mocap_box_id = 9\n"
    "path_file = paths/lab.csv\n"
    "box_mass_kg = 12.5\n"
    "box_depth_m = 0.6\n"
    "box_width_m = 0.5\n"
    "box_mu = 0.25\n"
    "controller = heuristic\n"
    "cpu = 2\n"
    "priority = 90\n"
    "realtime = best_effort\n"
    "duration_s = 30\n"
    "late_threshold_us = 150\n"
    "prefault_stack_kib = 512\n"
    "stop_hold_ms = 750\n"
    "alloc_guard = abort\n";

RobotConfigResult parse(const std::string& text, RobotConfig& c) {
  return robot::parse_robot_config(text.data(), text.size(), c);
}

RobotConfigResult parse(const std::string& text) {
  RobotConfig c;
  return parse(text, c);
}

}  // namespace

TEST_GROUP(RobotConfig) {
  // One error case: the status, the line and the key the parser names.
  void expect_error(const std::string& text, RobotConfigStatus status, int line, const char* key) {
    const RobotConfigResult r = parse(text);
    STRCMP_EQUAL(robot::to_string(status), robot::to_string(r.status));
    LONGS_EQUAL(line, r.line);
    STRCMP_EQUAL(key, r.key);
    CHECK_TRUE(r.message != nullptr && std::strlen(r.message) > 0);
  }
};

TEST(RobotConfig, ReadsEveryKeyOfAFullFile) {
  RobotConfig c;
  const RobotConfigResult r = parse(kFullFile, c);
  CHECK_TRUE(r.ok());
  LONGS_EQUAL(0, r.line);
  STRCMP_EQUAL("vcan0", c.can_leg[0]);
  STRCMP_EQUAL("vcan1", c.can_leg[1]);
  STRCMP_EQUAL("vcan2", c.can_leg[2]);
  STRCMP_EQUAL("vcan3", c.can_leg[3]);
  STRCMP_EQUAL("vcan9", c.can_imu);
  STRCMP_EQUAL("/dev/ttyACM1", c.mocap_device);
  LONGS_EQUAL(115200, c.mocap_baud);
  LONGS_EQUAL(7, c.mocap_robot_id);
  LONGS_EQUAL(9, c.mocap_box_id);
  STRCMP_EQUAL("paths/lab.csv", c.path_file);
  DOUBLES_EQUAL(12.5, c.box_mass_kg, 0.0);
  DOUBLES_EQUAL(0.6, c.box_depth_m, 0.0);
  DOUBLES_EQUAL(0.5, c.box_width_m, 0.0);
  DOUBLES_EQUAL(0.25, c.box_mu, 0.0);
  CHECK(c.controller == loop::ControllerKind::Heuristic);
  LONGS_EQUAL(2, c.cpu);
  LONGS_EQUAL(90, c.priority);
  CHECK(c.realtime == robot::RealtimeMode::BestEffort);
  DOUBLES_EQUAL(30.0, c.duration_s, 0.0);
  LONGS_EQUAL(150, c.late_threshold_us);
  LONGS_EQUAL(512, c.prefault_stack_kib);
  LONGS_EQUAL(750, c.stop_hold_ms);
  CHECK(c.alloc_guard == robot::AllocGuardMode::Abort);
}

TEST(RobotConfig, KeysNotGivenKeepTheDocumentedDefaults) {
  RobotConfig c;
  CHECK_TRUE(parse("path_file = p.csv\n", c).ok());
  STRCMP_EQUAL("can0", c.can_leg[0]);
  STRCMP_EQUAL("can3", c.can_leg[3]);
  STRCMP_EQUAL("can4", c.can_imu);
  STRCMP_EQUAL("/dev/ttyUSB0", c.mocap_device);
  LONGS_EQUAL(921600, c.mocap_baud);
  CHECK(c.controller == loop::ControllerKind::Hmpc);
  CHECK(c.realtime == robot::RealtimeMode::Strict);
  LONGS_EQUAL(-1, c.cpu);
  DOUBLES_EQUAL(0.0, c.duration_s, 0.0);
  CHECK(c.alloc_guard == robot::AllocGuardMode::Count);
}

TEST(RobotConfig, ALastLineWithoutNewlineAndCommentOnlyFilesAreFine) {
  RobotConfig c;
  CHECK_TRUE(parse("# only\n\n   # comments\npath_file=x.csv", c).ok());
  STRCMP_EQUAL("x.csv", c.path_file);
}

TEST(RobotConfig, TheTextNeedNotEndInANul) {
  // The buffer holds more than the length given: only `length` bytes count.
  const char text[] = "path_file = a.csv\ncpu = 1\ncpu = 2\n";
  RobotConfig c;
  const std::size_t first_two_lines = std::strlen("path_file = a.csv\ncpu = 1\n");
  CHECK_TRUE(robot::parse_robot_config(text, first_two_lines, c).ok());
  LONGS_EQUAL(1, c.cpu);
}

TEST(RobotConfig, TheControllerWordsMapToTheFirmwaresKinds) {
  RobotConfig c;
  CHECK_TRUE(parse("path_file = p\ncontroller = fixed\n", c).ok());
  CHECK(c.controller == loop::ControllerKind::FixedContact);
  const loop::FirmwareConfig f = robot::firmware_config(c);
  CHECK(f.controller == loop::ControllerKind::FixedContact);
}

TEST(RobotConfig, TheBoxGoesIntoTheFirmwareConfig) {
  RobotConfig c;
  CHECK_TRUE(parse("path_file = p\nbox_mass_kg = 8\nbox_depth_m = 0.3\nbox_width_m = 0.7\nbox_mu = 0.1\n", c).ok());
  const loop::FirmwareConfig f = robot::firmware_config(c);
  DOUBLES_EQUAL(8.0, f.box.mass_kg, 0.0);
  DOUBLES_EQUAL(0.3, f.box.depth_m, 0.0);
  DOUBLES_EQUAL(0.7, f.box.width_m, 0.0);
  DOUBLES_EQUAL(0.1, f.box.mu, 0.0);
}

TEST(RobotConfig, TheRobotsForceBalanceKnowsTheA1sLegsHaveMassAndFriction) {
  RobotConfig c;
  CHECK_TRUE(parse("path_file = p\n", c).ok());
  const loop::BalanceModel b = robot::firmware_config(c).box_learning.balance;
  DOUBLES_EQUAL(13.74, b.robot_mass_kg, 1e-9);  // 6 kg trunk and four legs of 1.935 kg
  CHECK_TRUE(b.joint_friction_Nm > 0.0);
  CHECK_TRUE(b.observer_gain_per_s > 0.0);  // the feet from the legs' momentum
}

TEST(RobotConfig, TheRobotsStageTwoKnowsTheA1sCentreOfMassIsOffItsTrunkOrigin) {
  RobotConfig c;
  CHECK_TRUE(parse("path_file = p\n", c).ok());
  const Eigen::Vector3d com = robot::firmware_config(c).robot.com_offset_body_m;
  DOUBLES_EQUAL(0.00179, com.y(), 1e-5);  // the trunk's 4.1 mm to the left, 6 kg of 13.74
  CHECK_TRUE(loop::FirmwareConfig{}.robot.com_offset_body_m.isZero());  // the SRBD plant's body
}

TEST(RobotConfig, TheBoxHeightGoesIntoTheFirmwareConfig) {
  RobotConfig c;
  DOUBLES_EQUAL(0.4, c.box_height_m, 0.0);
  CHECK_TRUE(parse("path_file = p\nbox_height_m = 0.5\n", c).ok());
  DOUBLES_EQUAL(0.5, robot::firmware_config(c).box.height_m, 0.0);
}

TEST(RobotConfig, TheDefaultBoxIsPushable) {
  RobotConfig c;
  CHECK_TRUE(parse("path_file = p\n", c).ok());
}

// A box the A1 cannot push: refused on the line of the key it is about, with the figure and
// the limit it breaks (the limits: firmware/control/push_limits.hpp).
TEST(RobotConfig, ABoxTheA1CannotPushIsRefusedOnItsKeysLine) {
  const std::string ok = "path_file = p.csv\n# two\n";
  expect_error(ok + "box_width_m = 0.1\n", RobotConfigStatus::Unpushable, 3, "box_width_m");
  expect_error(ok + "box_width_m = 3\nbox_depth_m = 3\n", RobotConfigStatus::Unpushable, 3, "box_width_m");
  expect_error(ok + "box_depth_m = 4\nbox_width_m = 0.25\n", RobotConfigStatus::Unpushable, 3, "box_depth_m");
  expect_error(ok + "box_mass_kg = 20\n", RobotConfigStatus::Unpushable, 3, "box_mass_kg");
  expect_error(ok + "box_height_m = 0.25\n", RobotConfigStatus::Unpushable, 3, "box_height_m");
  expect_error(ok + "box_height_m = 1.0\n", RobotConfigStatus::Unpushable, 3, "box_height_m");  // 0.4 / 0.5 = 0.8 m
  expect_error(ok + "box_mu = 0.8\n", RobotConfigStatus::Unpushable, 3, "box_mu");   // tips under the push
  // A key left at its default is named without a line: here the default 5 kg at mu 1.2 needs
  // 1.2 * 5 * 9.81 + 5 * 0.4 = 60.9 N of push.
  expect_error(ok + "box_mu = 1.2\nbox_depth_m = 0.6\n", RobotConfigStatus::Unpushable, 0, "box_mass_kg");
  RobotConfig c;
  const RobotConfigResult r = parse(ok + "box_mass_kg = 20\n", c);
  // mu m g + m a = 0.5 * 20 * 9.81 + 20 * 0.4 = 106.1 N against stage 1's 60 N.
  DOUBLES_EQUAL(106.1, r.value, 0.05);
  DOUBLES_EQUAL(60.0, r.limit, 1e-9);
  STRCMP_EQUAL("N", r.unit);
}

TEST(RobotConfig, NamesTheLineOfEveryKindOfError) {
  const std::string ok = "path_file = p.csv\n# two\n";  // lines 1-2; the error goes on line 3
  expect_error(ok + "can_fr can0\n", RobotConfigStatus::MissingEquals, 3, "");
  expect_error(ok + " = can0\n", RobotConfigStatus::EmptyKey, 3, "");
  expect_error(ok + "can_fr =  # nothing\n", RobotConfigStatus::EmptyValue, 3, "can_fr");
  expect_error(ok + "can_front = can0\n", RobotConfigStatus::UnknownKey, 3, "can_front");
  expect_error(ok + "path_file = q.csv\n", RobotConfigStatus::DuplicateKey, 3, "path_file");
  expect_error(ok + "cpu = two\n", RobotConfigStatus::BadNumber, 3, "cpu");
  expect_error(ok + "cpu = 1.5\n", RobotConfigStatus::BadNumber, 3, "cpu");
  expect_error(ok + "box_mass_kg = 5kg\n", RobotConfigStatus::BadNumber, 3, "box_mass_kg");
  expect_error(ok + "box_mu = nan\n", RobotConfigStatus::BadNumber, 3, "box_mu");
  expect_error(ok + "priority = 100\n", RobotConfigStatus::OutOfRange, 3, "priority");
  expect_error(ok + "cpu = -2\n", RobotConfigStatus::OutOfRange, 3, "cpu");
  expect_error(ok + "box_mass_kg = 0\n", RobotConfigStatus::OutOfRange, 3, "box_mass_kg");
  expect_error(ok + "box_mu = -0.1\n", RobotConfigStatus::OutOfRange, 3, "box_mu");
  expect_error(ok + "mocap_robot_id = 256\n", RobotConfigStatus::OutOfRange, 3, "mocap_robot_id");
  expect_error(ok + "prefault_stack_kib = 4096\n", RobotConfigStatus::OutOfRange, 3, "prefault_stack_kib");
  expect_error(ok + "controller = mpc\n", RobotConfigStatus::BadChoice, 3, "controller");
  expect_error(ok + "realtime = yes\n", RobotConfigStatus::BadChoice, 3, "realtime");
  expect_error(ok + "alloc_guard = ignore\n", RobotConfigStatus::BadChoice, 3, "alloc_guard");
  expect_error(ok + "mocap_baud = 100000\n", RobotConfigStatus::BadChoice, 3, "mocap_baud");
  expect_error(ok + "can_imu = can/4\n", RobotConfigStatus::BadChoice, 3, "can_imu");
  expect_error(ok + "can_imu = can 4\n", RobotConfigStatus::BadChoice, 3, "can_imu");
  expect_error(ok + "can_fl = a_very_long_ifname\n", RobotConfigStatus::ValueTooLong, 3, "can_fl");
  expect_error(ok + "mocap_device = /" + std::string(255, 'd') + "\n", RobotConfigStatus::LineTooLong, 3, "");
  expect_error(ok + "mocap_device = /" + std::string(230, 'd') + "\n", RobotConfigStatus::Ok, 0, "");
  expect_error(ok + "cpu = 1\x01\n", RobotConfigStatus::BadCharacter, 3, "");
  expect_error(ok + std::string("cpu = 1\0\n", 9), RobotConfigStatus::BadCharacter, 3, "");
}

TEST(RobotConfig, ANameExactlyFillingItsFieldFits) {
  RobotConfig c;
  CHECK_TRUE(parse("path_file = p\ncan_fr = abcdefghijklmno\n", c).ok());  // 15 characters
  STRCMP_EQUAL("abcdefghijklmno", c.can_leg[0]);
  expect_error("path_file = p\ncan_fr = abcdefghijklmnop\n", RobotConfigStatus::ValueTooLong, 2, "can_fr");
}

TEST(RobotConfig, AMissingPathFileIsNamedWithoutALine) {
  expect_error("cpu = 1\n", RobotConfigStatus::MissingKey, 0, "path_file");
  expect_error("", RobotConfigStatus::MissingKey, 0, "path_file");
}

TEST(RobotConfig, RobotAndBoxNeedDifferentMocapIds) {
  expect_error("path_file = p\nmocap_robot_id = 3\nmocap_box_id = 3\n", RobotConfigStatus::BadChoice, 3,
               "mocap_box_id");
  // Only the robot's id given, equal to the box's default: its line is named.
  expect_error("path_file = p\nmocap_robot_id = 2\n", RobotConfigStatus::BadChoice, 2, "mocap_robot_id");
}

TEST(RobotConfig, TheFirstErrorWinsAndEarlierLinesAreKept) {
  RobotConfig c;
  const RobotConfigResult r = parse("cpu = 3\npriority = 200\ncontroller = nope\n", c);
  CHECK(r.status == RobotConfigStatus::OutOfRange);
  LONGS_EQUAL(2, r.line);
  LONGS_EQUAL(3, c.cpu);
  LONGS_EQUAL(80, c.priority);
}

TEST(RobotConfig, CrLfLineEndsCountLinesLikeLf) {
  expect_error("path_file = p\r\n\r\ncpu = x\r\n", RobotConfigStatus::BadNumber, 3, "cpu");
}

TEST(RobotConfig, TheLogIsOffUnlessItsFilesAreNamed) {
  RobotConfig c;
  CHECK_TRUE(parse("path_file = p\n", c).ok());
  STRCMP_EQUAL("", c.log_csv);
  STRCMP_EQUAL("", c.can_log);
  CHECK_TRUE(parse("path_file = p\nlog_csv = /var/log/a1/run.csv\ncan_log = can.log\nlog_period_ms = 20\n"
                   "log_cpu = 1\npriority = 80\nlog_priority = 10\n",
                   c)
                 .ok());
  STRCMP_EQUAL("/var/log/a1/run.csv", c.log_csv);
  STRCMP_EQUAL("can.log", c.can_log);
  LONGS_EQUAL(20, c.log_period_ms);
  LONGS_EQUAL(1, c.log_cpu);
  LONGS_EQUAL(10, c.log_priority);
}

TEST(RobotConfig, TheDrainThreadMayNotRunAtOrAboveTheLoopsPriority) {
  expect_error("path_file = p\npriority = 50\nlog_priority = 50\n", RobotConfigStatus::OutOfRange, 3, "log_priority");
  expect_error("path_file = p\nlog_priority = 60\npriority = 40\n", RobotConfigStatus::OutOfRange, 2, "log_priority");
  expect_error("path_file = p\npriority = 0\nlog_priority = 1\n", RobotConfigStatus::OutOfRange, 3, "log_priority");
  CHECK_TRUE(parse("path_file = p\npriority = 50\nlog_priority = 49\n").ok());
  expect_error("path_file = p\nlog_period_ms = 0\n", RobotConfigStatus::OutOfRange, 2, "log_period_ms");
}
