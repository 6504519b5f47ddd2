#include "hal/can/socketcan_bus.hpp"

namespace locopush::hal {

namespace {

constexpr int kMaxRepliesPerLeg = 32;  // a receive() reads at most this many data frames per bus

/// The more serious of two outcomes, for calls that combine several buses.
Status worse(Status a, Status b) {
  auto rank = [](Status s) {
    switch (s) {
      case Status::Ok: return 0;
      case Status::NoData: return 1;
      case Status::WouldBlock: return 2;
      case Status::BadFrame: return 3;
      case Status::InvalidCommand: return 4;
      case Status::DeviceError: return 5;
      case Status::Closed: return 6;
      case Status::BadConfig: return 7;
    }
    return 7;
  };
  return rank(b) > rank(a) ? b : a;
}

}  // namespace

SocketCanMotorBus::SocketCanMotorBus(const MotorBusConfig& config, const Clock& clock,
                                     CanSocketOpener& opener, CanLog* log)
    : config_(config), clock_(clock), opener_(opener), log_(log) {
  for (TimeUs& t : last_reply_us_) t = -1;
}

bool SocketCanMotorBus::config_is_valid() const {
  if (!ranges_are_valid(config_.ranges) || config_.reply_timeout_us <= 0 ||
      config_.master_id > kCanSffMask) {
    return false;
  }
  for (int a = 0; a < kJointsPerLeg; ++a) {
    const std::uint8_t id = config_.motor_ids[a];
    if (id == 0 || id == config_.master_id || id > kCanSffMask) return false;
    for (int b = 0; b < a; ++b) {
      if (config_.motor_ids[b] == id) return false;
    }
  }
  for (const char* name : config_.interfaces) {
    if (name == nullptr) return false;
  }
  return true;
}

Status SocketCanMotorBus::open() {
  if (!config_is_valid()) return Status::BadConfig;
  const CanIdFilter replies[] = {exact_standard_id(config_.master_id)};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Status s = channel_[leg].open(opener_, static_cast<std::uint8_t>(leg),
                                        config_.interfaces[leg], replies, 1, &stats_, log_);
    if (s != Status::Ok) {
      last_errno_ = channel_[leg].last_errno();
      close();
      return s;
    }
  }
  return Status::Ok;
}

void SocketCanMotorBus::close() {
  for (CanChannel& c : channel_) c.close();
}

int SocketCanMotorBus::joint_of(int leg, std::uint8_t motor_id) const {
  for (int a = 0; a < kJointsPerLeg; ++a) {
    if (config_.motor_ids[a] == motor_id) return leg * kJointsPerLeg + a;
  }
  return -1;
}

Status SocketCanMotorBus::send(const MotorCommands& commands) {
  if (!commands_are_valid(commands, config_.limits)) {
    ++stats_.rejected_values;
    return Status::InvalidCommand;
  }
  CanFrame frames[kNumLegs][kJointsPerLeg];
  for (int j = 0; j < kNumJoints; ++j) {
    const int leg = j / kJointsPerLeg;
    const int axis = j % kJointsPerLeg;
    if (encode_command(config_.motor_ids[axis], commands.joint[j], config_.ranges,
                       frames[leg][axis]) != Status::Ok) {
      ++stats_.rejected_values;  // unreachable after the check above; kept as a guard
      return Status::InvalidCommand;
    }
  }
  const TimeUs now = clock_.now_us();
  if (commanding_since_us_ < 0) commanding_since_us_ = now;
  Status result = Status::Ok;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    result = worse(result, channel_[leg].send(frames[leg], kJointsPerLeg, now));
  }
  return result;
}

Status SocketCanMotorBus::send_control(MotorControl what) {
  CanFrame frames[kJointsPerLeg];
  for (int a = 0; a < kJointsPerLeg; ++a) frames[a] = encode_control(config_.motor_ids[a], what);
  const TimeUs now = clock_.now_us();
  Status result = Status::Ok;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    result = worse(result, channel_[leg].send(frames, kJointsPerLeg, now));
  }
  return result;
}

Status SocketCanMotorBus::enable(bool on) {
  if (on) {
    commanding_since_us_ = clock_.now_us();  // the motors answer mode changes too
  } else {
    commanding_since_us_ = -1;
    for (bool& o : overdue_) o = false;
  }
  return send_control(on ? MotorControl::EnterMotorMode : MotorControl::ExitMotorMode);
}

Status SocketCanMotorBus::zero_positions() { return send_control(MotorControl::ZeroPosition); }

void SocketCanMotorBus::accept(int leg, const CanFrame& f, TimeUs now, MotorStates& states,
                               bool& any) {
  MotorReply reply;
  const bool on_master_id = is_standard_data_frame(f) && f.id == config_.master_id;
  const int joint = on_master_id ? joint_of(leg, f.data[0]) : -1;
  if (joint < 0 || decode_reply(f, config_.ranges, reply) != Status::Ok) {
    ++stats_.bad_frames;
    return;
  }
  JointState& s = states.joint[joint];
  s.q = reply.q;
  s.dq = reply.dq;
  s.tau = reply.tau;
  s.stamp_us = now;
  last_reply_us_[joint] = now;
  overdue_[joint] = false;
  any = true;
}

void SocketCanMotorBus::check_timeouts(TimeUs now) {
  if (commanding_since_us_ < 0) return;
  for (int j = 0; j < kNumJoints; ++j) {
    const TimeUs since =
        last_reply_us_[j] > commanding_since_us_ ? last_reply_us_[j] : commanding_since_us_;
    if (now - since > config_.reply_timeout_us && !overdue_[j]) {
      overdue_[j] = true;
      ++stats_.timeouts;
    }
  }
}

Status SocketCanMotorBus::receive(MotorStates& states) {
  const TimeUs now = clock_.now_us();
  bool any = false;
  bool bus_off = false;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    CanFrame frames[kMaxRepliesPerLeg];
    const int n = channel_[leg].receive(frames, kMaxRepliesPerLeg, now);
    for (int i = 0; i < n; ++i) accept(leg, frames[i], now, states, any);
    const bool off = channel_[leg].state() == BusState::BusOff;
    for (int a = 0; a < kJointsPerLeg; ++a) states.joint[leg * kJointsPerLeg + a].fault = off;
    bus_off = bus_off || off;
  }
  check_timeouts(now);
  if (bus_off) return Status::DeviceError;
  return any ? Status::Ok : Status::NoData;
}

}  // namespace locopush::hal
