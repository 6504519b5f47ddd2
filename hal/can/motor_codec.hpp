// The open Mini-Cheetah actuator protocol (Ben Katz's motor controller firmware), as pure
// functions: values in, CAN frames out, and back. No I/O.
//
// Command, 8 bytes, sent to CAN id = motor id:
//   p[15:8] p[7:0] v[11:4] v[3:0]|kp[11:8] kp[7:0] kd[11:4] kd[3:0]|t[11:8] t[7:0]
// Reply, 6 bytes, sent by the motor to the master id (0 by default), motor id in byte 0:
//   id p[15:8] p[7:0] v[11:4] v[3:0]|t[11:8] t[7:0]
// Control frames: FF FF FF FF FF FF FF FC enters motor mode, ...FD exits, ...FE sets zero.
//
// Each value is clamped to its range first, then mapped linearly onto 0..(1<<bits)-1 and
// rounded to the nearest code (the reference firmware truncates; decoding is the same linear
// map either way, rounding halves the error). A decoded value is within half a step of the
// clamped input, step = (max - min) / ((1<<bits) - 1).
#pragma once

#include "hal/can/can_frame.hpp"
#include "hal/status.hpp"
#include "hal/types.hpp"

#include <cstdint>

namespace locopush::hal {

/// Ranges of the five command fields and the three reply fields. The actuator's firmware
/// must be built with the same numbers.
struct MotorRanges {
  double p_min = -12.5, p_max = 12.5;   ///< [rad]
  double v_min = -30.0, v_max = 30.0;   ///< [rad/s]
  double kp_min = 0.0, kp_max = 500.0;  ///< [N·m/rad]
  double kd_min = 0.0, kd_max = 5.0;    ///< [N·m·s/rad]
  double t_min = -40.0, t_max = 40.0;   ///< [N·m]
};

constexpr int kPositionBits = 16;
constexpr int kVelocityBits = 12;
constexpr int kGainBits = 12;
constexpr int kTorqueBits = 12;
constexpr std::uint8_t kCommandLength = 8;
constexpr std::uint8_t kReplyLength = 6;

/// Every range finite with min < max.
bool ranges_are_valid(const MotorRanges& r);

/// Clamps x to [min, max] and maps it to the nearest of the (1<<bits) codes. x must be finite.
std::uint32_t float_to_uint(double x, double min, double max, int bits);
/// The value of a code (codes above the top one are treated as the top one).
double uint_to_float(std::uint32_t code, double min, double max, int bits);
/// The value difference between neighbouring codes.
double quantisation_step(double min, double max, int bits);

/// What a motor reports.
struct MotorReply {
  std::uint8_t motor_id = 0;
  double q = 0.0;    ///< [rad]
  double dq = 0.0;   ///< [rad/s]
  double tau = 0.0;  ///< [N·m]
};

/// Builds the command frame for `motor_id`. InvalidCommand (frame untouched) if a field is not
/// finite, or if the clamped command would read as a control frame (p, v, kp, kd at their
/// maxima and t in the top three codes: never a valid A1 command).
Status encode_command(std::uint8_t motor_id, const JointCommand& c, const MotorRanges& r,
                      CanFrame& out);
/// Reads a command frame back (emulators, replay). BadFrame unless an 8-byte standard data
/// frame that is not a control frame.
Status decode_command(const CanFrame& f, const MotorRanges& r, JointCommand& c);

/// Builds a reply frame (emulators, tests). InvalidCommand if a value is not finite.
Status encode_reply(const MotorReply& reply, std::uint32_t master_id, const MotorRanges& r,
                    CanFrame& out);
/// Reads a reply. BadFrame unless a 6-byte standard data frame. The CAN id is not checked.
Status decode_reply(const CanFrame& f, const MotorRanges& r, MotorReply& reply);

enum class MotorControl : std::uint8_t {
  EnterMotorMode = 0xFC,
  ExitMotorMode = 0xFD,
  ZeroPosition = 0xFE,
};

CanFrame encode_control(std::uint8_t motor_id, MotorControl what);
/// True (and `what` set) if `f` is one of the three control frames.
bool decode_control(const CanFrame& f, MotorControl& what);

}  // namespace locopush::hal
