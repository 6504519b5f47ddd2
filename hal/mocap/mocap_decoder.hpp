// From MAVLink bytes to MocapPoses in the firmware's frame, without any I/O: the parser
// (mavlink.hpp), the component-id mapping and the NED -> world conversion (mocap_frames.hpp),
// the sender-clock mapping, the silence watch and the counters. SerialMocap feeds it from a
// tty; the simulated mocap (hal/sim) feeds it the byte stream a simulation encodes, so both
// take the same path from a byte to a pose.
#pragma once

#include "hal/interfaces.hpp"
#include "hal/mocap/mavlink.hpp"
#include "hal/mocap/mocap_frames.hpp"

#include <cstddef>
#include <cstdint>

namespace locopush::hal {

struct MocapDecoderConfig {
  MocapBodyIds bodies;
  TimeUs stale_after_us = 50000;    ///< a longer silence counts once in LinkStats::timeouts
  TimeUs transport_latency_us = 0;  ///< subtracted from mapped sample times
};

class MocapStreamDecoder {
 public:
  explicit MocapStreamDecoder(const MocapDecoderConfig& config = {});

  /// Takes up to space() bytes; returns how many (the rest count in overflow_bytes).
  std::size_t write(const std::uint8_t* data, std::size_t n) { return parser_.write(data, n); }
  std::size_t space() const { return parser_.space(); }
  /// Forgets buffered bytes (after a hang-up); counters, streams and clocks stay.
  void drop_buffered() { parser_.drop_buffered(); }

  /// The silence watch starts now (the link was opened).
  void start(TimeUs now_us) {
    last_pose_us_ = now_us;
    overdue_ = false;
  }

  /// The next pose in the buffered bytes, arriving at `now_us`; false when they hold no
  /// further one. Messages of unknown component ids or with a quaternion far from unit
  /// length are dropped and counted. `raw`, if given, receives the message as received.
  bool next_pose(TimeUs now_us, MocapPose& pose, AttPosMocap* raw = nullptr);

  /// Ends one read() of the backend: `got_pose` says whether it delivered a pose. Counts a
  /// silence longer than stale_after_us once in `stats.timeouts`, and copies the parser's
  /// and the conversion's counters into `stats` (frames_received, bad_frames,
  /// frames_dropped, rejected_values; the other fields are the backend's).
  void end_read(TimeUs now_us, bool got_pose, LinkStats& stats);

  const MavlinkCounters& parser_counters() const { return parser_.counters(); }
  /// Messages dropped after parsing: unknown body or bad quaternion.
  std::uint32_t rejected_poses() const { return rejected_poses_; }

 private:
  MocapDecoderConfig config_;
  MavlinkParser parser_;
  SenderClock sender_clock_[kNumMocapBodies];
  TimeUs last_pose_us_ = -1;
  bool overdue_ = false;
  std::uint32_t rejected_poses_ = 0;
};

}  // namespace locopush::hal
