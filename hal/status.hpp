// Return values of every HAL call: errors are values, each with a name for logs and reports.
#pragma once

#include <cstdint>

namespace locopush::hal {

enum class Status : std::uint8_t {
  Ok = 0,
  NoData,          ///< nothing arrived since the last call (not an error by itself)
  WouldBlock,      ///< the device queue is full; nothing was sent (counted)
  InvalidCommand,  ///< a command was non-finite or outside its range; nothing was sent
  BadFrame,        ///< a frame failed its checks (length, CRC, id); dropped and counted
  DeviceError,     ///< the device reported an error (bus-off, motor fault, ...)
  Closed,          ///< the device went away (hang-up); the backend may reopen it
  BadConfig,       ///< the backend could not be set up from its configuration
};

constexpr const char* status_name(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::NoData: return "no-data";
    case Status::WouldBlock: return "would-block";
    case Status::InvalidCommand: return "invalid-command";
    case Status::BadFrame: return "bad-frame";
    case Status::DeviceError: return "device-error";
    case Status::Closed: return "closed";
    case Status::BadConfig: return "bad-config";
  }
  return "unknown";
}

}  // namespace locopush::hal
