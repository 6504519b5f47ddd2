// Test support for the CAN backends: a socket opener that hands out
// socketpair(AF_UNIX, SOCK_SEQPACKET) ends carrying `struct can_frame` records, and an
// emulator of the twelve Mini-Cheetah actuators at the far end of the four buses (it works
// on PF_CAN sockets too: the UML integration test runs it as its own process).
#pragma once

#include "hal/can/motor_codec.hpp"
#include "hal/can/socketcan.hpp"
#include "hal/interfaces.hpp"
#include "test_clock.hpp"

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace locopush::testing {

/// Hands out one end of a socketpair per bus and keeps the other ("far") end.
class SocketpairOpener final : public hal::CanSocketOpener {
 public:
  explicit SocketpairOpener(int buses);
  ~SocketpairOpener() override;

  int open(int bus, const char* ifname, const hal::CanIdFilter* filters, int n_filters) override;

  int far_end(int bus) const { return far_[bus]; }
  /// The fd the backend got for `bus` (owned by the backend), -1 before open().
  int backend_end(int bus) const { return handed_[bus]; }
  /// The next open() of this bus fails with `err`.
  void fail_bus(int bus, int err) { fail_[bus] = err; }

  std::vector<std::string> names;              ///< interface names asked for, in order
  std::vector<hal::CanIdFilter> last_filters;  ///< filters of the last open()

 private:
  std::vector<int> near_, far_, fail_, handed_;
};

/// Writes one record to a socket, as a CAN_RAW socket would deliver it.
bool write_can_frame(int fd, const can_frame& f);
can_frame make_can_frame(canid_t id, std::initializer_list<unsigned> bytes);
can_frame to_can_frame(const hal::CanFrame& f);
/// Reads every waiting record (non-blocking).
std::vector<can_frame> read_can_frames(int fd);
/// Sends records with one sendmmsg (non-blocking); returns how many went out.
int write_can_frames(int fd, const std::vector<can_frame>& frames);

/// Twelve actuators, three per bus. A command is answered with a reply carrying the commanded
/// position and velocity and the feed-forward torque (an ideal, stiff motor); control frames
/// are answered with the present state, as the reference firmware does.
class MotorEmulator {
 public:
  MotorEmulator(const std::array<int, hal::kNumLegs>& fds, const hal::MotorRanges& ranges = {},
                std::uint32_t master_id = 0, std::array<std::uint8_t, 3> motor_ids = {1, 2, 3});

  /// Reads and answers every waiting frame (non-blocking). Returns the frames read.
  int serve();

  struct Motor {
    hal::JointCommand last{};
    int commands = 0;
    int control_frames = 0;
    bool motor_mode = false;
    int zeroed = 0;
  };
  std::array<Motor, hal::kNumJoints> motor{};
  int foreign_frames = 0;  ///< frames that were no command to one of the leg's motors
  int replies_sent = 0;

  /// The next `n` replies of `joint` are lost (-1: all of them, until called with 0).
  void drop_replies(int joint, int n = -1) { drop_[joint] = n; }
  /// Replies of `joint` are held back until release_held().
  void hold_replies(int joint, bool hold) { hold_[joint] = hold; }
  int release_held();
  /// Any frame, as the bus would carry it (garbled frames, error frames).
  bool inject(int leg, const can_frame& f) { return write_can_frame(fds_[leg], f); }

 private:
  void answer(int leg, int axis, std::vector<can_frame>& replies);

  std::array<int, hal::kNumLegs> fds_;
  hal::MotorRanges ranges_;
  std::uint32_t master_id_;
  std::array<std::uint8_t, 3> ids_;
  std::array<int, hal::kNumJoints> drop_{};
  std::array<bool, hal::kNumJoints> hold_{};
  std::vector<std::pair<int, can_frame>> held_;
};

}  // namespace locopush::testing
