// Supervision of the push beyond the head-on-face geometry: is the box still being pushed, is
// the push getting anywhere, is it still safe. A pure class fed once per tick while the robot
// pushes; its verdicts go to the supervisor (firmware/loop/supervisor.hpp), which decides.
//
//   contact lost  the box jumped (moved or turned by hand: the estimator restarted on it), the
//                 box turned away from the path by more than turned_away_rad, or a push was
//                 planned (f_c above min_push_N) while the box stood still for not_following_s
//   stall         the box's progress along the path (toward its end point near the end) stayed
//                 below stall_progress_m for stall_s, the end not reached
//   unsafe        the trunk tilts beyond tilt_warning_rad (a third of the 30 degree damping
//                 limit), or the plan asks the feet for more push than they can hold for
//                 overload_s: stop pushing and keep the balance first
//   box tipping   the box leans (its mocap attitude) beyond box_tilt_max_rad for box_tilt_s:
//                 pushed on, it turns over its front edge (a push too high for its friction)
#pragma once

#include <cstdint>

#include "hal/types.hpp"

namespace locopush::loop {

struct PushMonitorParams {
  /// Box heading off the wanted heading by this: lost. The pushed face is chosen within 45
  /// degrees of it, so this is a box that turned further away while pushed.
  double turned_away_rad = 1.1;
  double settle_s = 0.5;            ///< a push this young is not judged turned away yet
  double min_push_N = 8.0;          ///< a planned push above this that moves nothing...
  double still_mps = 0.01;          ///< ...while the box is slower than this...
  double not_following_s = 0.6;     ///< ...for this long: lost
  double stall_progress_m = 0.03;   ///< progress along the path below this...
  double stall_s = 4.0;             ///< ...for this long (while the reference wants to move): stall
  double tilt_warning_rad = 0.17;   ///< 10 degrees (pushing tilts the trunk by 2-3)
  double max_push_N = 0.0;          ///< what the feet can hold (0: not checked)
  double overload_s = 0.2;
  hal::TimeUs jump_grace_us = 100000;  ///< a jump this recent counts
  /// A box that leans this far under the push, for this long, is turning over its front edge
  /// (4 degrees). The pushes that delivered their box in a 200-run sweep on the multibody
  /// plant leaned 2.4 degrees at most, 0.2 in the median run (docs/model-notes.md, "What the
  /// A1 can push").
  double box_tilt_max_rad = 0.07;
  double box_tilt_s = 0.03;           ///< three mocap samples
};

enum class ContactLoss : std::uint8_t { None, Jumped, TurnedAway, NotFollowing };
const char* to_string(ContactLoss c);

struct PushMonitorInput {
  hal::TimeUs now_us = 0;
  bool pushing = false;             ///< in Push this tick (the monitor restarts otherwise)
  double s_box_m = 0.0;             ///< the box's projection on the path
  double heading_error_rad = 0.0;   ///< box heading minus the path's tangent there, wrapped
  double box_speed_mps = 0.0;
  double planned_push_N = 0.0;      ///< the push the plan applies now
  double reference_speed_mps = 0.0; ///< the path's speed where the reference is
  bool done = false;                ///< the box is at the path's end
  hal::TimeUs box_jumped_at_us = -1;
  double tilt_rad = 0.0;
  double box_tilt_rad = 0.0;        ///< the box's lean (estimation::BoxEstimate::tilt_rad)
};

struct PushVerdict {
  ContactLoss contact = ContactLoss::None;
  bool stalled = false;
  bool unsafe = false;
  bool box_tipping = false;
};

class PushMonitor {
 public:
  void configure(const PushMonitorParams& p) { params_ = p; }
  const PushMonitorParams& params() const { return params_; }
  void reset() { active_ = false; }
  PushVerdict update(const PushMonitorInput& in);

 private:
  PushMonitorParams params_{};
  bool active_ = false;
  hal::TimeUs start_us_ = 0;
  hal::TimeUs progress_at_us_ = 0;  ///< when the box last made stall_progress_m of progress
  double progress_s_m_ = 0.0;       ///< the path position it made it from
  hal::TimeUs still_since_us_ = -1;
  hal::TimeUs overload_since_us_ = -1;
  hal::TimeUs leaning_since_us_ = -1;
};

}  // namespace locopush::loop
