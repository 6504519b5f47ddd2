#include "hal/sim/sim_backends.hpp"

namespace locopush::hal::sim {

Status SimMotorBus::send(const MotorCommands& commands) {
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
  if (head_ == tail_) return Status::NoData;
  pose = queue_[tail_ % kQueue];
  ++tail_;
  ++stats_.frames_received;
  return Status::Ok;
}

void SimMocap::deliver(const MocapPose& pose) {
  if (head_ - tail_ >= static_cast<std::uint32_t>(kQueue)) {
    ++stats_.frames_dropped;
    return;
  }
  queue_[head_ % kQueue] = pose;
  ++head_;
}

}  // namespace locopush::hal::sim
