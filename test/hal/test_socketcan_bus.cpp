// The SocketCAN motor bus against twelve emulated actuators over socketpairs
// (SOCK_SEQPACKET keeps message boundaries, like CAN_RAW): normal exchange, dropped, late and
// garbled replies, error frames, a full send queue, control frames and the traffic log.
#include "hal/can/socketcan_bus.hpp"

#include "alloc_counter.hpp"
#include "can_emulator.hpp"

#include <CppUTest/TestHarness.h>

#include <linux/can/error.h>
#include <sys/socket.h>

#include <limits>

using namespace locopush::hal;
using locopush::testing::MotorEmulator;
using locopush::testing::SocketpairOpener;
using locopush::testing::TestClock;
using locopush::testing::make_can_frame;

TEST_GROUP(SocketCanMotorBus) {
  TestClock clock;
  SocketpairOpener opener{kNumLegs};
  MotorBusConfig config;
  SocketCanMotorBus* bus = nullptr;
  MotorEmulator* motors = nullptr;
  MotorCommands commands;
  MotorStates states;

  void setup() override {
    bus = new SocketCanMotorBus(config, clock, opener);
    CHECK(bus->open() == Status::Ok);
    motors = new MotorEmulator(
        {opener.far_end(0), opener.far_end(1), opener.far_end(2), opener.far_end(3)});
    // A distinct, valid set point per joint, so a mix-up of joints shows.
    for (int j = 0; j < kNumJoints; ++j) {
      JointCommand& c = commands.joint[j];
      c.q = (j % 3 == 2) ? -1.0 - 0.1 * j : 0.05 * j;
      c.dq = 0.5 * j - 3.0;
      c.kp = 20.0 + j;
      c.kd = 0.5;
      c.tau_ff = 1.0 - 0.25 * j;
    }
  }
  void teardown() override {
    delete motors;
    delete bus;
  }

  /// One control period: send, the motors answer, 1 ms later the replies are read.
  Status tick() {
    bus->send(commands);
    motors->serve();
    clock.advance(1000);
    return bus->receive(states);
  }
};

TEST(SocketCanMotorBus, OpensOneBusPerLegWithTheReplyFilter) {
  CHECK_EQUAL(4u, opener.names.size());
  STRCMP_EQUAL("can0", opener.names[0].c_str());
  STRCMP_EQUAL("can3", opener.names[3].c_str());
  CHECK_EQUAL(1u, opener.last_filters.size());
  UNSIGNED_LONGS_EQUAL(0x000, opener.last_filters[0].id);
  UNSIGNED_LONGS_EQUAL(kCanSffMask | kCanEffFlag | kCanRtrFlag, opener.last_filters[0].mask);
}

TEST(SocketCanMotorBus, SendsEachJointsCommandToItsMotorOnItsLegsBus) {
  CHECK(bus->send(commands) == Status::Ok);
  motors->serve();
  MotorRanges r;
  for (int j = 0; j < kNumJoints; ++j) {
    LONGS_EQUAL(1, motors->motor[j].commands);
    DOUBLES_EQUAL(commands.joint[j].q, motors->motor[j].last.q,
                  quantisation_step(r.p_min, r.p_max, 16));
    DOUBLES_EQUAL(commands.joint[j].kp, motors->motor[j].last.kp,
                  quantisation_step(r.kp_min, r.kp_max, 12));
  }
  UNSIGNED_LONGS_EQUAL(12, bus->stats().frames_sent);
  LONGS_EQUAL(0, motors->foreign_frames);
}

TEST(SocketCanMotorBus, RepliesUpdateEveryJointWithItsArrivalStamp) {
  CHECK(tick() == Status::Ok);
  MotorRanges r;
  for (int j = 0; j < kNumJoints; ++j) {
    DOUBLES_EQUAL(commands.joint[j].q, states.joint[j].q, quantisation_step(r.p_min, r.p_max, 16));
    DOUBLES_EQUAL(commands.joint[j].tau_ff, states.joint[j].tau,
                  quantisation_step(r.t_min, r.t_max, 12));
    LONGS_EQUAL(clock.now_us(), states.joint[j].stamp_us);
    CHECK_FALSE(states.joint[j].fault);
  }
  UNSIGNED_LONGS_EQUAL(12, bus->stats().frames_received);
  UNSIGNED_LONGS_EQUAL(0, bus->stats().bad_frames);
  CHECK(bus->receive(states) == Status::NoData);
}

TEST(SocketCanMotorBus, SendsNothingWhenAnyCommandIsInvalid) {
  commands.joint[7].tau_ff = std::numeric_limits<double>::quiet_NaN();
  CHECK(bus->send(commands) == Status::InvalidCommand);
  commands.joint[7].tau_ff = 0.0;
  commands.joint[2].q = 0.5;  // a calf outside its range
  CHECK(bus->send(commands) == Status::InvalidCommand);
  LONGS_EQUAL(0, motors->serve());
  UNSIGNED_LONGS_EQUAL(2, bus->stats().rejected_values);
  UNSIGNED_LONGS_EQUAL(0, bus->stats().frames_sent);
}

TEST(SocketCanMotorBus, CountsAMissingReplyOnceAfterTwoMilliseconds) {
  CHECK(tick() == Status::Ok);
  const TimeUs last_heard = states.joint[4].stamp_us;
  motors->drop_replies(4);
  tick();  // 1 ms without a reply
  tick();  // 2 ms: not yet late
  CHECK_FALSE(bus->reply_overdue(4));
  tick();  // 3 ms
  CHECK_TRUE(bus->reply_overdue(4));
  UNSIGNED_LONGS_EQUAL(1, bus->stats().timeouts);
  tick();
  UNSIGNED_LONGS_EQUAL(1, bus->stats().timeouts);  // one count per silence
  LONGS_EQUAL(last_heard, states.joint[4].stamp_us);
  LONGS_EQUAL(4000, clock.now_us() - states.joint[4].stamp_us);  // the age the firmware sees
  CHECK_FALSE(bus->reply_overdue(5));
  LONGS_EQUAL(clock.now_us(), states.joint[5].stamp_us);

  motors->drop_replies(4, 0);
  tick();
  CHECK_FALSE(bus->reply_overdue(4));
  LONGS_EQUAL(clock.now_us(), states.joint[4].stamp_us);
}

TEST(SocketCanMotorBus, ALateReplyCarriesItsOwnArrivalTime) {
  motors->hold_replies(2, true);
  CHECK(tick() == Status::Ok);
  LONGS_EQUAL(-1, states.joint[2].stamp_us);
  LONGS_EQUAL(clock.now_us(), states.joint[1].stamp_us);
  clock.advance(700);
  motors->release_held();
  CHECK(bus->receive(states) == Status::Ok);
  LONGS_EQUAL(clock.now_us(), states.joint[2].stamp_us);
}

TEST(SocketCanMotorBus, CountsGarbledFramesAndLeavesTheJointsAlone) {
  const int fd = opener.far_end(1);
  motors->inject(1, make_can_frame(0x000, {0x02, 0x80, 0x00, 0x80, 0x08}));        // 5 bytes
  motors->inject(1, make_can_frame(0x000, {0x09, 0x80, 0x00, 0x80, 0x08, 0x00}));  // motor 9
  motors->inject(1, make_can_frame(0x055, {0x02, 0x80, 0x00, 0x80, 0x08, 0x00}));  // wrong id
  motors->inject(1, make_can_frame(0x000 | CAN_EFF_FLAG, {0x02, 0x80, 0x00, 0x80, 0x08, 0x00}));
  motors->inject(1, make_can_frame(0x000 | CAN_RTR_FLAG, {}));
  const char short_record[5] = {1, 2, 3, 4, 5};  // a datagram that is no can_frame
  ::send(fd, short_record, sizeof(short_record), 0);
  can_frame long_dlc = make_can_frame(0x000, {0x02, 0, 0, 0, 0, 0});
  long_dlc.can_dlc = 12;
  motors->inject(1, long_dlc);

  CHECK(bus->receive(states) == Status::NoData);
  UNSIGNED_LONGS_EQUAL(7, bus->stats().bad_frames);
  UNSIGNED_LONGS_EQUAL(2, bus->bus_stats(1).bad_records);
  for (const JointState& s : states.joint) LONGS_EQUAL(-1, s.stamp_us);
}

TEST(SocketCanMotorBus, FollowsErrorPassiveAndBusOffFromErrorFrames) {
  can_frame passive =
      make_can_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0});
  motors->inject(2, passive);
  CHECK(tick() == Status::Ok);
  CHECK(bus->bus_stats(2).state == BusState::Passive);
  UNSIGNED_LONGS_EQUAL(1, bus->bus_stats(2).error_passive);

  motors->inject(2, make_can_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0}));
  CHECK(bus->receive(states) == Status::DeviceError);
  CHECK(bus->bus_stats(2).state == BusState::BusOff);
  for (int j = 0; j < kNumJoints; ++j) CHECK_EQUAL(j / 3 == 2, states.joint[j].fault);
  UNSIGNED_LONGS_EQUAL(2, bus->stats().device_errors);

  motors->inject(2, make_can_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, {0, 0, 0, 0, 0, 0, 0, 0}));
  CHECK(tick() == Status::Ok);
  CHECK(bus->bus_stats(2).state == BusState::Active);
  UNSIGNED_LONGS_EQUAL(1, bus->bus_stats(2).restarts);
  CHECK_FALSE(states.joint[7].fault);
}

TEST(SocketCanMotorBus, DropsAndCountsFramesWhenTheQueueIsFullWithoutBlocking) {
  // A tiny send buffer and no one reading the far end: the queue fills within a few ticks.
  int small = 1;  // the kernel rounds it up to its minimum
  for (int leg = 0; leg < kNumLegs; ++leg) {
    ::setsockopt(opener.backend_end(leg), SOL_SOCKET, SO_SNDBUF, &small, sizeof(small));
  }
  Status last = Status::Ok;
  int ticks = 0;
  for (; ticks < 2000 && last == Status::Ok; ++ticks) last = bus->send(commands);
  CHECK(last == Status::WouldBlock);
  CHECK(bus->stats().frames_dropped > 0);
  CHECK(bus->bus_stats(0).send_would_block > 0);
  UNSIGNED_LONGS_EQUAL(12u * ticks, bus->stats().frames_sent + bus->stats().frames_dropped);
  motors->serve();  // the queue drains: sending works again
  CHECK(bus->send(commands) == Status::Ok);
}

TEST(SocketCanMotorBus, EntersAndLeavesMotorModeAndZeroesPositions) {
  CHECK(bus->enable(true) == Status::Ok);
  motors->serve();
  for (const auto& m : motors->motor) {
    CHECK_TRUE(m.motor_mode);
    LONGS_EQUAL(1, m.control_frames);
  }
  CHECK(bus->zero_positions() == Status::Ok);
  CHECK(bus->enable(false) == Status::Ok);
  motors->serve();
  for (const auto& m : motors->motor) {
    CHECK_FALSE(m.motor_mode);
    LONGS_EQUAL(1, m.zeroed);
  }
}

TEST(SocketCanMotorBus, NoTimeoutsWhileTheMotorsAreNotCommanded) {
  for (int i = 0; i < 10; ++i) {
    clock.advance(1000);
    bus->receive(states);
  }
  UNSIGNED_LONGS_EQUAL(0, bus->stats().timeouts);
}

TEST(SocketCanMotorBus, ExchangesWithoutTouchingTheHeap) {
  tick();
  locopush::testing::HeapWindow window;
  for (int i = 0; i < 50; ++i) {
    bus->send(commands);
    clock.advance(1000);
    bus->receive(states);
  }
  UNSIGNED_LONGS_EQUAL(0, window.counts().allocations());
}

TEST(SocketCanMotorBus, LogsEveryFrameItSendsAndReceives) {
  static CanLogRecord storage[64];
  CanLog log{storage, 64};
  SocketpairOpener other{kNumLegs};
  SocketCanMotorBus logged{config, clock, other, &log};
  CHECK(logged.open() == Status::Ok);
  MotorEmulator far({other.far_end(0), other.far_end(1), other.far_end(2), other.far_end(3)});
  logged.send(commands);
  far.serve();
  logged.receive(states);
  UNSIGNED_LONGS_EQUAL(24, log.size());
  CanLogRecord r;
  CHECK_TRUE(log.pop(r));
  UNSIGNED_LONGS_EQUAL(0, r.bus);
  UNSIGNED_LONGS_EQUAL(1, r.frame.id);  // FR hip's command comes first
}

TEST(SocketCanMotorBus, FailsToOpenCleanlyWhenASocketCannotBeMade) {
  SocketpairOpener failing{kNumLegs};
  failing.fail_bus(2, ENODEV);
  SocketCanMotorBus broken{config, clock, failing};
  CHECK(broken.open() == Status::BadConfig);
  LONGS_EQUAL(ENODEV, broken.last_errno());
  CHECK(broken.send(commands) == Status::Closed);
}

TEST(SocketCanMotorBus, RefusesAnInconsistentConfiguration) {
  MotorBusConfig bad = config;
  bad.motor_ids[2] = bad.motor_ids[1];
  SocketCanMotorBus b1{bad, clock, opener};
  CHECK(b1.open() == Status::BadConfig);
  bad = config;
  bad.motor_ids[0] = 0;  // the master id
  SocketCanMotorBus b2{bad, clock, opener};
  CHECK(b2.open() == Status::BadConfig);
}
