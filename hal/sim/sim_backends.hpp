// Simulated backends: the HAL interfaces over mailboxes that a simulation fills. The firmware
// sees exactly what it sees on the robot (MotorBus, ImuSource, MocapSource, Clock); the
// simulation harness moves frames between these mailboxes and the plant, and injects faults
// here, at the bus level (lost replies, motor error flags, bus-off, slow calls) and on the
// mocap link (NaN values; in byte-stream mode, corrupted bytes).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/interfaces.hpp"
#include "hal/mocap/mocap_decoder.hpp"
#include "hal/sim/byte_faults.hpp"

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
  /// Fault injection: the replies of `joint` report its position off by `offset_rad` (a
  /// slipped encoder) until set back to 0.
  void set_position_offset(int joint, double offset_rad) {
    if (joint >= 0 && joint < kNumJoints) offset_rad_[joint] = offset_rad;
  }
  /// Fault injection: every receive() takes at least `us` of real time (a slow driver call),
  /// 0 to stop.
  void set_receive_delay_us(std::uint32_t us) { receive_delay_us_ = us; }
  /// Fault injection: every send() takes at least `us` of real time, 0 to stop.
  void set_send_delay_us(std::uint32_t us) { send_delay_us_ = us; }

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
  double offset_rad_[kNumJoints] = {};
  TimeUs drop_until_us_[kNumJoints] = {};
  std::uint32_t receive_delay_us_ = 0;
  std::uint32_t send_delay_us_ = 0;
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

/// How the simulated mocap system and link behave in byte-stream mode.
struct SimMocapStreamConfig {
  MocapBodyIds bodies{};    ///< component ids the sender uses and the decoder expects
  std::uint8_t sysid = 1;
  std::uint64_t sender_clock_offset_us = 1000000000;  ///< sender's time_usec = sample time + this
  TimeUs transport_latency_us = 0;  ///< what the decoder subtracts (SerialMocapConfig's field)
  TimeUs stale_after_us = 50000;    ///< SerialMocapConfig's field
  std::uint32_t seed = 1;           ///< the corruptor's random numbers
};

/// The mocap link. Pose mode (default): poses pass through a queue as the simulation hands
/// them over. Byte-stream mode: each pose is encoded as the real system sends it (MAVLink v2
/// ATT_POS_MOCAP, NED, a sequence number per body, the sender's own clock), passes the
/// corruptor onto a wire buffer (the UART's receive buffer), and read() takes the bytes
/// through MocapStreamDecoder, the same parser, body mapping, frame conversion and
/// counters SerialMocap uses; sample times are mapped as there.
class SimMocap final : public MocapSource {
 public:
  static constexpr int kQueue = 16;
  static constexpr std::size_t kWireBytes = 4096;  ///< a power of two
  static constexpr int kSentHistory = 32;          ///< clean frames kept for poses_not_sent

  Status read(MocapPose& pose) override;
  const LinkStats& stats() const override { return stats_; }
  /// A pose the mocap system took (world frame). Pose mode: it arrives now, a full queue
  /// drops it (counted). Byte-stream mode: it is encoded and sent at the clock's time.
  void deliver(const MocapPose& pose);

  /// Switches to byte-stream mode (before the first deliver()); `clock` stamps the bytes.
  void use_byte_stream(const Clock& clock, const SimMocapStreamConfig& config);
  bool byte_stream() const { return clock_ != nullptr; }
  /// Byte-stream mode: the injector between sender and wire (add windows to it).
  FrameCorruptor& corruptor() { return corruptor_; }
  const FrameCorruptor& corruptor() const { return corruptor_; }
  const MocapStreamDecoder& decoder() const { return decoder_; }
  /// Byte-stream mode: poses the decoder accepted whose values no clean frame carried (a
  /// corruption that got through). Stays 0 unless the checks fail.
  std::uint32_t poses_not_sent() const { return poses_not_sent_; }
  /// Byte-stream mode: bytes lost because the wire buffer was full.
  std::uint32_t wire_overflow_bytes() const { return wire_overflow_bytes_; }

  /// Fault injection: the next pose of `body` carries a NaN x position (either mode).
  void nan_in_next_pose(MocapBody body) { nan_next_[static_cast<int>(body)] = true; }

 private:
  void send_frame(const MocapPose& pose);
  bool take_pose(TimeUs now, MocapPose& pose);
  bool fill_decoder();  ///< moves wire bytes into the decoder; false when there were none
  bool was_sent(const AttPosMocap& m) const;

  LinkStats stats_{};
  MocapPose queue_[kQueue]{};
  std::uint32_t head_ = 0, tail_ = 0;
  bool nan_next_[kNumMocapBodies] = {};

  const Clock* clock_ = nullptr;
  SimMocapStreamConfig stream_{};
  MocapStreamDecoder decoder_{};
  FrameCorruptor corruptor_{};
  std::uint8_t seq_[kNumMocapBodies] = {};
  std::uint8_t wire_[kWireBytes] = {};
  std::uint32_t wire_head_ = 0, wire_tail_ = 0;
  std::uint32_t wire_overflow_bytes_ = 0;
  AttPosMocap sent_[kSentHistory]{};
  int sent_head_ = 0, sent_count_ = 0;
  std::uint32_t poses_not_sent_ = 0;
};

}  // namespace locopush::hal::sim
