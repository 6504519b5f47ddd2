// The firmware as a target of run_cyclic(), with the way a program ends: a stop request first
// brings the robot to a standstill (Push and Approach go to Hold; Balance stays standing), and
// stop_hold_ticks later the firmware is told to damp. Before the robot stands (Boot,
// WaitSensors, StandUp) it damps at once. The target counts as stopped once a whole tick ran
// in Damping: the tick that enters Damping still sends the commands of the mode before (the
// mode is decided after leg control), so one more tick puts damping commands on the bus.
//
// `Ticker` is what advances one millisecond: the firmware itself on the robot, the closed loop
// (plant + simulated HAL + firmware) in the dry run. `Fw` is the firmware inside it.
#pragma once

#include <cstdint>

#include "firmware/loop/firmware.hpp"

namespace locopush::robot {

template <class Ticker, class Fw>
class FirmwareTarget {
 public:
  FirmwareTarget(Ticker& ticker, Fw& firmware, std::uint32_t stop_hold_ticks)
      : ticker_(ticker), firmware_(firmware), stop_hold_ticks_(stop_hold_ticks) {}

  void tick() {
    const bool damping_before = firmware_.mode() == loop::Mode::Damping;
    ticker_.tick();
    if (damping_before) damped_ticks_ += damped_ticks_ < 1000000u ? 1u : 0u;
    if (!stopping_ || damping_requested_) return;
    ++ticks_since_stop_;
    const loop::Mode m = firmware_.mode();
    const bool not_standing = m == loop::Mode::Boot || m == loop::Mode::WaitSensors || m == loop::Mode::StandUp;
    if (not_standing || ticks_since_stop_ >= stop_hold_ticks_) {
      firmware_.request_damping();
      damping_requested_ = true;
    }
  }

  void request_stop() {
    if (stopping_) return;
    stopping_ = true;
    firmware_.request_stop();
  }

  bool stopped() const { return damped_ticks_ > 0; }

  bool stopping() const { return stopping_; }
  bool damping_requested() const { return damping_requested_; }
  /// Ticks from the stop request to the damping request.
  std::uint32_t ticks_since_stop() const { return ticks_since_stop_; }

 private:
  Ticker& ticker_;
  Fw& firmware_;
  std::uint32_t stop_hold_ticks_;
  bool stopping_ = false;
  bool damping_requested_ = false;
  std::uint32_t ticks_since_stop_ = 0;
  std::uint32_t damped_ticks_ = 0;  ///< ticks that began in Damping (saturates)
};

}  // namespace locopush::robot
