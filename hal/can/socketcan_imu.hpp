// The IMU on its own SocketCAN bus (can4 by default), frames as in imu_codec.hpp.
// Implements ImuSource.
//
// Return rules (beyond interfaces.hpp): read() returns Ok with the newest complete sample
// that arrived since the last call (older complete ones are superseded, not queued), NoData
// when none, DeviceError while the bus is bus-off. A gap of more than sample_timeout_us
// between complete samples counts once in stats().timeouts. A quaternion whose norm is off
// by more than 1% is refused (rejected_values).
#pragma once

#include "hal/can/can_log.hpp"
#include "hal/can/imu_codec.hpp"
#include "hal/can/socketcan.hpp"
#include "hal/interfaces.hpp"

namespace locopush::hal {

struct CanImuConfig {
  const char* interface = "can4";
  std::uint32_t base_id = kImuDefaultBaseId;
  TimeUs sample_timeout_us = 3000;
  std::uint8_t log_bus = 4;  ///< bus index of this bus's frames in the CanLog
};

class SocketCanImu : public ImuSource {
 public:
  SocketCanImu(const CanImuConfig& config, const Clock& clock, CanSocketOpener& opener,
               CanLog* log = nullptr);

  Status open();  ///< BadConfig if the socket cannot be made
  void close();

  Status read(ImuSample& sample) override;
  const LinkStats& stats() const override { return stats_; }
  const CanBusStats& bus_stats() const { return channel_.stats(); }
  std::uint32_t discarded_parts() const { return assembler_.discarded_parts(); }

 private:
  CanImuConfig config_;
  const Clock& clock_;
  CanSocketOpener& opener_;
  CanLog* log_;
  CanChannel channel_;
  ImuAssembler assembler_;
  LinkStats stats_;
  TimeUs last_sample_us_ = -1;
  bool overdue_ = false;
};

}  // namespace locopush::hal
