#include "firmware/loop/push_monitor.hpp"

#include <cmath>

namespace locopush::loop {

const char* to_string(ContactLoss c) {
  switch (c) {
    case ContactLoss::None: return "none";
    case ContactLoss::Jumped: return "box_jumped";
    case ContactLoss::TurnedAway: return "box_turned_away";
    case ContactLoss::NotFollowing: return "box_not_following";
  }
  return "unknown";
}

PushVerdict PushMonitor::update(const PushMonitorInput& in) {
  PushVerdict v;
  if (!in.pushing || !std::isfinite(in.s_box_m)) {
    active_ = false;
    return v;
  }
  const double us_to_s = 1e-6;
  if (!active_) {
    active_ = true;
    start_us_ = progress_at_us_ = in.now_us;
    progress_s_m_ = in.s_box_m;
    still_since_us_ = overload_since_us_ = leaning_since_us_ = -1;
  }
  // Contact.
  if (in.box_jumped_at_us >= start_us_ && in.now_us - in.box_jumped_at_us <= params_.jump_grace_us) {
    v.contact = ContactLoss::Jumped;
  } else if ((in.now_us - start_us_) * us_to_s >= params_.settle_s &&
             (!std::isfinite(in.heading_error_rad) || std::fabs(in.heading_error_rad) > params_.turned_away_rad)) {
    v.contact = ContactLoss::TurnedAway;
  } else {
    const bool still = !std::isfinite(in.box_speed_mps) || in.box_speed_mps < params_.still_mps;
    const bool pushed_still = std::isfinite(in.planned_push_N) && in.planned_push_N > params_.min_push_N && still;
    if (!pushed_still) {
      still_since_us_ = -1;
    } else if (still_since_us_ < 0) {
      still_since_us_ = in.now_us;
    } else if ((in.now_us - still_since_us_) * us_to_s >= params_.not_following_s) {
      v.contact = ContactLoss::NotFollowing;
    }
  }
  // Progress: only while the reference wants the box to move.
  if (in.s_box_m - progress_s_m_ >= params_.stall_progress_m || in.done) {
    progress_s_m_ = in.s_box_m;
    progress_at_us_ = in.now_us;
  } else if ((in.now_us - progress_at_us_) * us_to_s >= params_.stall_s) {
    v.stalled = true;
  }
  // Safety first.
  const bool overload = params_.max_push_N > 0.0 && std::isfinite(in.planned_push_N) && in.planned_push_N > params_.max_push_N;
  if (!overload) {
    overload_since_us_ = -1;
  } else if (overload_since_us_ < 0) {
    overload_since_us_ = in.now_us;
  }
  v.unsafe = !std::isfinite(in.tilt_rad) || in.tilt_rad > params_.tilt_warning_rad ||
             (overload_since_us_ >= 0 && (in.now_us - overload_since_us_) * us_to_s >= params_.overload_s);
  // The box: a lean that lasts is a box turning over, not a noisy sample.
  const bool leaning = !std::isfinite(in.box_tilt_rad) || in.box_tilt_rad > params_.box_tilt_max_rad;
  if (!leaning) {
    leaning_since_us_ = -1;
  } else if (leaning_since_us_ < 0) {
    leaning_since_us_ = in.now_us;
  }
  v.box_tipping = leaning_since_us_ >= 0 && (in.now_us - leaning_since_us_) * us_to_s >= params_.box_tilt_s;
  return v;
}

}  // namespace locopush::loop
