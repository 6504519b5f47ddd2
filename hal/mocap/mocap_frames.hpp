// From ATT_POS_MOCAP as received to the firmware's MocapPose. Pure.
//
// Frames: MAVLink gives the position in NED (x north, y east, z down) and the body's
// orientation as the rotation from its FRD axes (forward, right, down) to NED. The firmware's
// world is x forward, y left, z up, and its trunk axes are FLU. Both changes are the same
// half turn about x, C = diag(1, -1, -1), so
//   p_world = C p_ned = (x, -y, -z)
//   R_world_FLU = C R_ned_FRD C, which for a quaternion (w, x, y, z) is (w, x, -y, -z).
// The mocap's x axis (north) is taken as the world's forward direction: align the mocap's
// frame so that its x axis points where the robot faces at start.
#pragma once

#include "hal/mocap/mavlink.hpp"
#include "hal/types.hpp"

#include <cstdint>

namespace locopush::hal {

/// Which MAVLink component id streams which body (any system id).
struct MocapBodyIds {
  std::uint8_t robot_compid = 1;
  std::uint8_t box_compid = 2;
};

/// False if `compid` is neither body.
bool body_of_component(std::uint8_t compid, const MocapBodyIds& ids, MocapBody& body);

/// Converts to the world frame and normalises the quaternion. False (outputs untouched) if
/// the quaternion's norm is not within 1% of one.
bool ned_to_world(const AttPosMocap& m, double position[3], double quat_wxyz[4]);

/// Maps the sender's time_usec onto the HAL clock without clock synchronisation: the offset
/// is the smallest (arrival - time_usec) seen, which is the clock offset plus the link's
/// fastest latency. It may rise by `drift_us_per_sample` per sample so that clock drift of
/// either sign is followed. sample time = time_usec + offset - transport_latency_us.
class SenderClock {
 public:
  SenderClock(TimeUs drift_us_per_sample = 1, TimeUs transport_latency_us = 0)
      : drift_us_(drift_us_per_sample), latency_us_(transport_latency_us) {}

  TimeUs map(std::uint64_t time_usec, TimeUs arrival_us);
  void reset() { have_offset_ = false; }

 private:
  TimeUs drift_us_;
  TimeUs latency_us_;
  bool have_offset_ = false;
  TimeUs offset_us_ = 0;
  std::uint64_t last_time_usec_ = 0;
};

}  // namespace locopush::hal
