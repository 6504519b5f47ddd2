// The twelve A1 actuators on four SocketCAN buses, one leg each (FR, FL, RR, RL on can0..can3
// by default), speaking the Mini-Cheetah protocol (motor_codec.hpp). Implements MotorBus.
//
// Return rules (beyond interfaces.hpp):
//  send()    InvalidCommand: some command failed command_is_valid; nothing was sent.
//            WouldBlock: a bus's queue was full (EAGAIN/ENOBUFS); that bus's remaining
//            frames were dropped and counted, the other buses still got theirs.
//            DeviceError: a bus refused frames for another reason (e.g. interface down).
//  receive() DeviceError while any bus is bus-off (its joints also carry fault = true);
//            else Ok when at least one reply was accepted, NoData when none.
//            A joint whose last reply is older than reply_timeout_us while the motors are
//            being commanded is overdue: counted once in stats().timeouts per silence, its
//            stamp_us shows how old its data is (the firmware damps beyond 2 ms).
// Every frame is checked whatever the kernel filters let through: a reply must come on the
// master id, be 6 bytes long and name one of the leg's motors; anything else is bad_frames.
#pragma once

#include "hal/can/can_log.hpp"
#include "hal/can/motor_codec.hpp"
#include "hal/can/socketcan.hpp"
#include "hal/interfaces.hpp"

namespace locopush::hal {

struct MotorBusConfig {
  const char* interfaces[kNumLegs] = {"can0", "can1", "can2", "can3"};  ///< FR, FL, RR, RL
  std::uint8_t motor_ids[kJointsPerLeg] = {1, 2, 3};  ///< hip, thigh, calf on every leg
  std::uint32_t master_id = 0x000;                    ///< 11-bit id the motors reply on
  MotorRanges ranges;
  JointLimits limits = a1_joint_limits();
  TimeUs reply_timeout_us = 2000;
};

class SocketCanMotorBus : public MotorBus {
 public:
  /// `log`, if given, receives every frame sent and received, bus index = leg.
  SocketCanMotorBus(const MotorBusConfig& config, const Clock& clock, CanSocketOpener& opener,
                    CanLog* log = nullptr);

  /// Opens the four buses. BadConfig if the configuration is inconsistent or a socket
  /// cannot be made (all are closed again then).
  Status open();
  void close();

  Status send(const MotorCommands& commands) override;
  Status receive(MotorStates& states) override;
  Status enable(bool on) override;
  /// Makes every motor's present position its zero (calibration; never in the loop).
  Status zero_positions();

  const LinkStats& stats() const override { return stats_; }
  const CanBusStats& bus_stats(int leg) const { return channel_[leg].stats(); }
  bool reply_overdue(int joint) const { return overdue_[joint]; }
  int last_errno() const { return last_errno_; }

 private:
  bool config_is_valid() const;
  int joint_of(int leg, std::uint8_t motor_id) const;
  Status send_control(MotorControl what);
  void accept(int leg, const CanFrame& f, TimeUs now, MotorStates& states, bool& any);
  void check_timeouts(TimeUs now);

  MotorBusConfig config_;
  const Clock& clock_;
  CanSocketOpener& opener_;
  CanLog* log_;
  CanChannel channel_[kNumLegs];
  LinkStats stats_;
  TimeUs commanding_since_us_ = -1;  ///< -1 while the motors are not being commanded
  TimeUs last_reply_us_[kNumJoints];
  bool overdue_[kNumJoints] = {};
  int last_errno_ = 0;
};

}  // namespace locopush::hal
