// Simulated backends: the HAL interfaces over mailboxes that a simulation fills. The firmware
// sees exactly what it sees on the robot (MotorBus, ImuSource, MocapSource, Clock); the
// simulation harness moves frames between these mailboxes and the plant, and injects faults
// here, at the bus level (lost replies, motor error flags, bus-off).
#pragma once

#include <cstdint>

#include "hal/interfaces.hpp"

namespace locopush::hal::sim {

/// Simulated time, advanced by the harness: the loop runs as fast as the CPU allows.
class ManualClock final : public Clock {
 public:
  void set(TimeUs t_us) { now_us_ = t_us; }
  TimeUs now_us() const override { return now_us_; }
  TimeUs sleep_until(TimeUs deadline_us) override {
    const TimeUs late = now_us_ > deadline_us ? now_us_ - deadline_us : 0;
    if (deadline_us > now_us_) now_us_ = deadline_us;
    return late;
  }

 private:
  TimeUs now_us_ = 0;
};

class SimMotorBus final : public MotorBus {
 public:
  explicit SimMotorBus(const JointLimits& limits) : limits_(limits) {}

  // ---- MotorBus (the firmware's side) ----
  Status send(const MotorCommands& commands) override;
  Status receive(MotorStates& states) override;
  Status enable(bool on) override;
  const LinkStats& stats() const override { return stats_; }

  // ---- the simulation's side ----
  /// Replies from the actuators, arriving at `now_us`. Joints whose replies are being dropped
  /// keep their previous reply.
  void deliver(const MotorStates& replies, TimeUs now_us);
  /// The newest valid command set (false until the firmware sent one).
  bool latest_commands(MotorCommands& out) const;
  bool enabled() const { return enabled_; }

  /// Fault injection: drop the replies of joint `joint` (or all, with -1) until `until_us`.
  void drop_replies(int joint, TimeUs until_us);
  /// Fault injection: the actuator reports an error flag from now on.
  void set_motor_fault(int joint, bool fault);
  /// Fault injection: the bus goes off (receive reports DeviceError, nothing is sent).
  void set_bus_off(bool off) { bus_off_ = off; }
  /// Fault injection: the next reply of `joint` carries a NaN position.
  void corrupt_next_reply(int joint) {
    if (joint >= 0 && joint < kNumJoints) corrupt_[joint] = true;
  }

 private:
  JointLimits limits_;
  LinkStats stats_{};
  MotorCommands commands_{};
  bool have_commands_ = false;
  bool enabled_ = false;
  bool bus_off_ = false;
  JointState pending_[kNumJoints]{};
  bool fresh_[kNumJoints] = {};
  bool fault_[kNumJoints] = {};
  bool corrupt_[kNumJoints] = {};
  TimeUs drop_until_us_[kNumJoints] = {};
};

class SimImu final : public ImuSource {
 public:
  Status read(ImuSample& sample) override;
  const LinkStats& stats() const override { return stats_; }
  void deliver(const ImuSample& sample);

 private:
  LinkStats stats_{};
  ImuSample sample_{};
  bool fresh_ = false;
};

class SimMocap final : public MocapSource {
 public:
  static constexpr int kQueue = 16;
  Status read(MocapPose& pose) override;
  const LinkStats& stats() const override { return stats_; }
  /// A pose arriving now; a full queue drops it (counted).
  void deliver(const MocapPose& pose);

 private:
  LinkStats stats_{};
  MocapPose queue_[kQueue]{};
  std::uint32_t head_ = 0, tail_ = 0;
};

}  // namespace locopush::hal::sim
