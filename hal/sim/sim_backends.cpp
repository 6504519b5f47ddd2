#include "hal/sim/sim_backends.hpp"

#include <time.h>

#include <cstring>

namespace locopush::hal::sim {

namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void spin_for_us(std::uint32_t us) {
  const std::int64_t until = monotonic_ns() + static_cast<std::int64_t>(us) * 1000;
  for (int i = 0; i < 100000000 && monotonic_ns() < until; ++i) {
  }
}

constexpr int kChunk = 256;          // wire bytes per move into the decoder, as SerialMocap reads
constexpr int kMaxFillsPerRead = 4;  // at most 1 KiB per read() call, as SerialMocap

bool same_float(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

Status SimMotorBus::send(const MotorCommands& commands) {
  if (send_delay_us_ > 0) spin_for_us(send_delay_us_);
  if (bus_off_) {
    ++stats_.frames_dropped;
    return Status::DeviceError;
  }
  if (!commands_are_valid(commands, limits_)) {
    ++stats_.rejected_values;
    return Status::InvalidCommand;
  }
  commands_ = commands;
  have_commands_ = true;
  stats_.frames_sent += kNumJoints;
  return Status::Ok;
}

Status SimMotorBus::receive(MotorStates& states) {
  if (receive_delay_us_ > 0) spin_for_us(receive_delay_us_);
  if (bus_off_) {
    ++stats_.device_errors;
    return Status::DeviceError;
  }
  bool any = false;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!fresh_[j]) continue;
    states.joint[j] = pending_[j];
    states.joint[j].fault = fault_[j];
    fresh_[j] = false;
    ++stats_.frames_received;
    any = true;
  }
  return any ? Status::Ok : Status::NoData;
}

Status SimMotorBus::enable(bool on) {
  enabled_ = on;
  return Status::Ok;
}

void SimMotorBus::deliver(const MotorStates& replies, TimeUs now_us) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (now_us < drop_until_us_[j]) {
      ++stats_.timeouts;
      continue;
    }
    pending_[j] = replies.joint[j];
    pending_[j].stamp_us = now_us;
    pending_[j].q += offset_rad_[j];
    if (corrupt_[j]) {
      // A quiet NaN without arithmetic: the pattern 0x7ff8... (no floating-point flag raised).
      pending_[j].q = __builtin_nan("");
      corrupt_[j] = false;
    }
    fresh_[j] = true;
  }
}

bool SimMotorBus::latest_commands(MotorCommands& out) const {
  if (!have_commands_) return false;
  out = commands_;
  return true;
}

void SimMotorBus::drop_replies(int joint, TimeUs until_us) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (joint < 0 || joint == j) drop_until_us_[j] = until_us;
  }
}

void SimMotorBus::set_motor_fault(int joint, bool fault) {
  if (joint >= 0 && joint < kNumJoints) fault_[joint] = fault;
  if (fault) ++stats_.device_errors;
}

Status SimImu::read(ImuSample& sample) {
  if (!fresh_) return Status::NoData;
  sample = sample_;
  fresh_ = false;
  ++stats_.frames_received;
  return Status::Ok;
}

void SimImu::deliver(const ImuSample& sample) {
  if (fresh_) ++stats_.frames_dropped;  // the previous sample was never read
  sample_ = sample;
  fresh_ = true;
}

Status SimMocap::read(MocapPose& pose) {
  if (byte_stream()) {
    const TimeUs now = clock_->now_us();
    const bool got = take_pose(now, pose);
    decoder_.end_read(now, got, stats_);
    return got ? Status::Ok : Status::NoData;
  }
  if (head_ == tail_) return Status::NoData;
  pose = queue_[tail_ % kQueue];
  ++tail_;
  ++stats_.frames_received;
  return Status::Ok;
}

void SimMocap::deliver(const MocapPose& pose) {
  MocapPose p = pose;
  bool& nan_next = nan_next_[static_cast<int>(pose.body) % kNumMocapBodies];
  if (nan_next) {
    p.position[0] = __builtin_nan("");  // a quiet NaN, no floating-point flag raised
    nan_next = false;
  }
  if (byte_stream()) {
    send_frame(p);
    return;
  }
  if (head_ - tail_ >= static_cast<std::uint32_t>(kQueue)) {
    ++stats_.frames_dropped;
    return;
  }
  queue_[head_ % kQueue] = p;
  ++head_;
}

void SimMocap::use_byte_stream(const Clock& clock, const SimMocapStreamConfig& config) {
  clock_ = &clock;
  stream_ = config;
  MocapDecoderConfig d;
  d.bodies = config.bodies;
  d.stale_after_us = config.stale_after_us;
  d.transport_latency_us = config.transport_latency_us;
  decoder_ = MocapStreamDecoder(d);
  decoder_.start(clock.now_us());
  corruptor_.reseed(config.seed);
}

void SimMocap::send_frame(const MocapPose& pose) {
  // World (x forward, y left, z up; FLU body) back to what the sender sends: NED, FRD body.
  const int b = static_cast<int>(pose.body) % kNumMocapBodies;
  AttPosMocap m;
  m.sysid = stream_.sysid;
  m.compid = pose.body == MocapBody::Robot ? stream_.bodies.robot_compid : stream_.bodies.box_compid;
  m.seq = seq_[b]++;
  const TimeUs t = pose.sample_time_us > 0 ? pose.sample_time_us : 0;
  m.time_usec = static_cast<std::uint64_t>(t) + stream_.sender_clock_offset_us;
  m.q[0] = static_cast<float>(pose.quat_wxyz[0]);
  m.q[1] = static_cast<float>(pose.quat_wxyz[1]);
  m.q[2] = static_cast<float>(-pose.quat_wxyz[2]);
  m.q[3] = static_cast<float>(-pose.quat_wxyz[3]);
  m.x = static_cast<float>(pose.position[0]);
  m.y = static_cast<float>(-pose.position[1]);
  m.z = static_cast<float>(-pose.position[2]);
  sent_[sent_head_] = m;
  sent_head_ = (sent_head_ + 1) % kSentHistory;
  if (sent_count_ < kSentHistory) ++sent_count_;

  std::uint8_t frame[kMavlinkMaxFrame];
  const std::size_t n = encode_att_pos_mocap(m, frame, sizeof frame);
  std::uint8_t wire[FrameCorruptor::kMaxOutput];
  const std::size_t k = corruptor_.pass(clock_->now_us(), frame, n, wire);
  for (std::size_t i = 0; i < k; ++i) {
    if (wire_head_ - wire_tail_ >= static_cast<std::uint32_t>(kWireBytes)) {
      wire_overflow_bytes_ += static_cast<std::uint32_t>(k - i);
      break;
    }
    wire_[wire_head_ % kWireBytes] = wire[i];
    ++wire_head_;
  }
}

bool SimMocap::fill_decoder() {
  std::uint32_t n = wire_head_ - wire_tail_;
  if (n == 0) return false;
  if (n > static_cast<std::uint32_t>(kChunk)) n = kChunk;
  if (n > decoder_.space()) n = static_cast<std::uint32_t>(decoder_.space());
  if (n == 0) return false;  // the parser is full; it drains on the next call
  std::uint8_t chunk[kChunk];
  for (std::uint32_t i = 0; i < n; ++i) chunk[i] = wire_[(wire_tail_ + i) % kWireBytes];
  wire_tail_ += n;
  decoder_.write(chunk, n);
  return true;
}

bool SimMocap::was_sent(const AttPosMocap& m) const {
  for (int i = 0; i < sent_count_; ++i) {
    const AttPosMocap& s = sent_[i];
    if (s.sysid != m.sysid || s.compid != m.compid || s.seq != m.seq || s.time_usec != m.time_usec) continue;
    bool same = same_float(s.x, m.x) && same_float(s.y, m.y) && same_float(s.z, m.z);
    for (int j = 0; j < 4; ++j) same = same && same_float(s.q[j], m.q[j]);
    if (same) return true;
  }
  return false;
}

bool SimMocap::take_pose(TimeUs now, MocapPose& pose) {
  // As SerialMocap::read: the buffered bytes first, then more from the wire.
  AttPosMocap raw;
  for (int fills = 0; fills <= kMaxFillsPerRead; ++fills) {
    if (decoder_.next_pose(now, pose, &raw)) {
      if (!was_sent(raw)) ++poses_not_sent_;
      return true;
    }
    if (fills == kMaxFillsPerRead || !fill_decoder()) break;
  }
  return false;
}

}  // namespace locopush::hal::sim
