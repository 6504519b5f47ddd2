#include "hal/mocap/mocap_frames.hpp"

#include <cmath>

namespace locopush::hal {

bool body_of_component(std::uint8_t compid, const MocapBodyIds& ids, MocapBody& body) {
  if (compid == ids.robot_compid) {
    body = MocapBody::Robot;
    return true;
  }
  if (compid == ids.box_compid) {
    body = MocapBody::Box;
    return true;
  }
  return false;
}

bool ned_to_world(const AttPosMocap& m, double position[3], double quat_wxyz[4]) {
  const double w = m.q[0], x = m.q[1], y = m.q[2], z = m.q[3];
  const double norm = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(norm >= 0.99 && norm <= 1.01)) return false;
  position[0] = m.x;
  position[1] = -static_cast<double>(m.y);
  position[2] = -static_cast<double>(m.z);
  quat_wxyz[0] = w / norm;
  quat_wxyz[1] = x / norm;
  quat_wxyz[2] = -y / norm;
  quat_wxyz[3] = -z / norm;
  return true;
}

TimeUs SenderClock::map(std::uint64_t time_usec, TimeUs arrival_us) {
  constexpr std::uint64_t kMaxTime = std::uint64_t{1} << 62;  // keeps the sums below in range
  const auto t = static_cast<TimeUs>(time_usec < kMaxTime ? time_usec : kMaxTime);
  if (have_offset_ && time_usec < last_time_usec_) have_offset_ = false;  // sender restarted
  const TimeUs offset = arrival_us - t;
  const TimeUs allowed = offset_us_ + drift_us_;
  offset_us_ = (!have_offset_ || offset < allowed) ? offset : allowed;
  have_offset_ = true;
  last_time_usec_ = time_usec;
  return t + offset_us_ - latency_us_;
}

}  // namespace locopush::hal
