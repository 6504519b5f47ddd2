// A classic CAN frame as the HAL's codecs see it, and the decoding of SocketCAN error frames.
// Pure: no sockets here. The id and its flag bits use the values of <linux/can.h>, so the
// SocketCAN backend converts to and from `struct can_frame` field by field.
#pragma once

#include <cstdint>

namespace locopush::hal {

struct CanFrame {
  std::uint32_t id = 0;  ///< 11-bit (or 29-bit with kCanEffFlag) id plus the flag bits below
  std::uint8_t dlc = 0;  ///< payload length, 0..8
  std::uint8_t data[8] = {};
};

constexpr std::uint32_t kCanEffFlag = 0x80000000u;  ///< extended 29-bit id
constexpr std::uint32_t kCanRtrFlag = 0x40000000u;  ///< remote transmission request
constexpr std::uint32_t kCanErrFlag = 0x20000000u;  ///< error frame (made by the driver)
constexpr std::uint32_t kCanSffMask = 0x000007FFu;
constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFu;

/// A data frame with an 11-bit id: what the motor and IMU protocols use.
constexpr bool is_standard_data_frame(const CanFrame& f) {
  return (f.id & (kCanEffFlag | kCanRtrFlag | kCanErrFlag)) == 0 && f.dlc <= 8;
}

/// Controller state of one bus, worst first when compared (BusOff > Passive > Warning > Active).
enum class BusState : std::uint8_t { Active = 0, Warning, Passive, BusOff };

constexpr const char* bus_state_name(BusState s) {
  switch (s) {
    case BusState::Active: return "error-active";
    case BusState::Warning: return "error-warning";
    case BusState::Passive: return "error-passive";
    case BusState::BusOff: return "bus-off";
  }
  return "unknown";
}

/// What one error frame says (<linux/can/error.h>: the class bits in the id, details in data).
struct CanErrorReport {
  bool bus_off = false;
  bool restarted = false;            ///< the controller came back after bus-off
  bool error_passive = false;        ///< rx or tx error counter reached 128
  bool error_warning = false;        ///< rx or tx error counter reached 96
  bool back_to_active = false;       ///< the controller is error-active again
  bool controller_overflow = false;  ///< rx or tx buffer overflow in the controller
  bool protocol_violation = false;   ///< bit, stuff, form or CRC error seen on the bus
  bool no_ack = false;               ///< nobody acknowledged our frame (cable, no node)
  bool tx_timeout = false;
  bool transceiver = false;
  bool lost_arbitration = false;
};

/// Decodes an error frame; returns false (report untouched) if `f` is not one.
bool decode_error_frame(const CanFrame& f, CanErrorReport& report);

/// The bus state after an error report, from the state before it.
BusState next_bus_state(BusState before, const CanErrorReport& report);

}  // namespace locopush::hal
