// SocketCAN error frames (<linux/can/error.h>) decoded into reports and a bus state.
#include "hal/can/can_frame.hpp"

#include <CppUTest/TestHarness.h>

#include <linux/can/error.h>

using namespace locopush::hal;

namespace {

CanFrame error_frame(std::uint32_t classes, std::uint8_t controller = 0) {
  CanFrame f;
  f.id = kCanErrFlag | classes;
  f.dlc = CAN_ERR_DLC;
  f.data[1] = controller;
  return f;
}

}  // namespace

TEST_GROUP(CanErrors) { CanErrorReport r; };

TEST(CanErrors, IgnoresDataFrames) {
  CanFrame f;
  f.id = 0x123;
  CHECK_FALSE(decode_error_frame(f, r));
}

TEST(CanErrors, ReadsBusOffAndRestart) {
  CHECK_TRUE(decode_error_frame(error_frame(CAN_ERR_BUSOFF), r));
  CHECK_TRUE(r.bus_off);
  CHECK(next_bus_state(BusState::Passive, r) == BusState::BusOff);
  CHECK_TRUE(decode_error_frame(error_frame(CAN_ERR_RESTARTED), r));
  CHECK_TRUE(r.restarted);
  CHECK(next_bus_state(BusState::BusOff, r) == BusState::Active);
}

TEST(CanErrors, ReadsControllerStatesFromDataByteOne) {
  CHECK_TRUE(decode_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE), r));
  CHECK_TRUE(r.error_passive);
  CHECK(next_bus_state(BusState::Active, r) == BusState::Passive);
  decode_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING), r);
  CHECK(next_bus_state(BusState::Passive, r) == BusState::Warning);  // counters went down
  decode_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE), r);
  CHECK(next_bus_state(BusState::Warning, r) == BusState::Active);
  decode_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW), r);
  CHECK_TRUE(r.controller_overflow);
  CHECK(next_bus_state(BusState::Warning, r) == BusState::Warning);
}

TEST(CanErrors, ReadsTheOtherClassesWithoutChangingTheState) {
  CHECK_TRUE(decode_error_frame(
      error_frame(CAN_ERR_PROT | CAN_ERR_ACK | CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_TRX),
      r));
  CHECK_TRUE(r.protocol_violation);
  CHECK_TRUE(r.no_ack);
  CHECK_TRUE(r.tx_timeout);
  CHECK_TRUE(r.lost_arbitration);
  CHECK_TRUE(r.transceiver);
  CHECK_FALSE(r.bus_off);
  CHECK(next_bus_state(BusState::Passive, r) == BusState::Passive);
}

TEST(CanErrors, ToleratesAShortErrorFrame) {
  CanFrame f = error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  f.dlc = 1;  // data[1] missing: reads as zero
  CHECK_TRUE(decode_error_frame(f, r));
  CHECK_FALSE(r.error_passive);
}
