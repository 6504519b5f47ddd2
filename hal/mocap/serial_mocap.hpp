// Motion capture over a UART: MAVLink v2 ATT_POS_MOCAP frames (mavlink.hpp) read from a tty
// in raw mode. Implements MocapSource.
//
// The tty is opened O_RDWR | O_NOCTTY | O_NONBLOCK, cfmakeraw, VMIN = 1, VTIME = 0, and only
// read after poll() with a zero timeout says so. (With VMIN = 0 an empty read returns 0, which
// could not be told from a hang-up.)
//
// Return rules (beyond interfaces.hpp): read() returns Ok and one pose per call (call until
// NoData); Closed after a hang-up (POLLHUP, read returning 0, EIO) or while the device
// cannot be opened. While closed, each read() tries to reopen at most once per
// reopen_interval_us. Poses of unknown component ids, with a bad quaternion, duplicated,
// out of order or with stale time stamps are dropped and counted. A silence of more than
// stale_after_us counts once in stats().timeouts.
#pragma once

#include "hal/interfaces.hpp"
#include "hal/mocap/mocap_decoder.hpp"

namespace locopush::hal {

struct SerialMocapConfig {
  const char* path = "/dev/ttyUSB0";
  int baud = 921600;
  MocapBodyIds bodies;
  TimeUs reopen_interval_us = 500000;
  TimeUs stale_after_us = 50000;
  TimeUs transport_latency_us = 0;  ///< subtracted from mapped sample times
};

class SerialMocap : public MocapSource {
 public:
  SerialMocap(const SerialMocapConfig& config, const Clock& clock);
  ~SerialMocap() override { close(); }
  SerialMocap(const SerialMocap&) = delete;
  SerialMocap& operator=(const SerialMocap&) = delete;

  /// BadConfig for a baud rate termios does not know; Closed if the device cannot be
  /// opened now (read() keeps trying); Ok otherwise.
  Status open();
  void close();
  bool is_open() const { return fd_ >= 0; }

  Status read(MocapPose& pose) override;
  const LinkStats& stats() const override { return stats_; }
  const MavlinkCounters& parser_counters() const { return decoder_.parser_counters(); }
  std::uint32_t hangups() const { return hangups_; }
  std::uint32_t reopens() const { return reopens_; }

 private:
  Status open_device(TimeUs now);
  bool reopen(TimeUs now);                      ///< at most one attempt per reopen_interval_us
  Status read_pose(TimeUs now, MocapPose& pose);
  void hang_up(TimeUs now);
  Status fill(TimeUs now);  ///< moves waiting bytes into the decoder: Ok, NoData or Closed

  SerialMocapConfig config_;
  const Clock& clock_;
  int fd_ = -1;
  TimeUs last_open_attempt_us_ = -1;
  MocapStreamDecoder decoder_;  ///< parser, body ids, NED -> world, sender clocks, silence
  LinkStats stats_;
  std::uint32_t hangups_ = 0;
  std::uint32_t reopens_ = 0;
};

}  // namespace locopush::hal
