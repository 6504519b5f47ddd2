#include "hal/mocap/mocap_decoder.hpp"

namespace locopush::hal {

MocapStreamDecoder::MocapStreamDecoder(const MocapDecoderConfig& config) : config_(config) {
  for (SenderClock& c : sender_clock_) c = SenderClock(1, config.transport_latency_us);
}

bool MocapStreamDecoder::next_pose(TimeUs now_us, MocapPose& pose, AttPosMocap* raw) {
  AttPosMocap m;
  while (parser_.next(m) == Status::Ok) {  // each message consumes >= 12 buffered bytes
    MocapBody body;
    MocapPose p;
    if (!body_of_component(m.compid, config_.bodies, body) ||
        !ned_to_world(m, p.position, p.quat_wxyz)) {
      ++rejected_poses_;
      continue;
    }
    p.body = body;
    p.arrival_us = now_us;
    p.sample_time_us = sender_clock_[static_cast<int>(body)].map(m.time_usec, now_us);
    pose = p;
    if (raw != nullptr) *raw = m;
    return true;
  }
  return false;
}

void MocapStreamDecoder::end_read(TimeUs now_us, bool got_pose, LinkStats& stats) {
  if (got_pose) {
    last_pose_us_ = now_us;
    overdue_ = false;
  } else if (last_pose_us_ >= 0 && now_us - last_pose_us_ > config_.stale_after_us && !overdue_) {
    overdue_ = true;
    ++stats.timeouts;
  }
  const MavlinkCounters& c = parser_.counters();
  stats.frames_received = c.accepted;
  stats.bad_frames = c.bad_crc + c.bad_length + c.bad_header;
  stats.frames_dropped = c.duplicates + c.out_of_order + c.stale_time;
  stats.rejected_values = c.non_finite + rejected_poses_;
}

}  // namespace locopush::hal
