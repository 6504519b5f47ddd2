#include "firmware/loop/config.hpp"

#include <cmath>

#include "firmware/control/stand_up.hpp"

namespace locopush::loop {

const char* to_string(ControllerKind c) {
  switch (c) {
    case ControllerKind::FixedContact: return "fixed";
    case ControllerKind::Heuristic: return "heuristic";
    case ControllerKind::Hmpc: return "hmpc";
  }
  return "unknown";
}

const char* to_string(ConfigStatus s) {
  switch (s) {
    case ConfigStatus::Ok: return "ok";
    case ConfigStatus::BadGait: return "bad-gait";
    case ConfigStatus::BadPath: return "bad-path";
    case ConfigStatus::BadParams: return "bad-params";
  }
  return "unknown";
}

ConfigStatus check(const FirmwareConfig& config, int path_waypoints) {
  if (path_waypoints < 2) return ConfigStatus::BadPath;
  const control::BoxParams& b = config.box;
  if (!(b.mass_kg > 0.0 && b.depth_m > 0.0 && b.width_m > 0.0 && b.mu >= 0.0 && b.d_max_m() > 0.0)) {
    return ConfigStatus::BadParams;
  }
  const double rate = config.stage1.d_rate_max_mps;
  if (!std::isfinite(rate) || rate < 0.0) return ConfigStatus::BadParams;
  // The step must be at least the solve period (each solve moves the plan on by at most one
  // step) and short enough for the 0.3 s gait to be seen over the horizon.
  if (!std::isfinite(config.mpc_dt_s) || config.mpc_dt_s < config.stage1.solve_period_s || config.mpc_dt_s > 0.1) {
    return ConfigStatus::BadParams;
  }
  // A lower push (0: none) stands below the stand height, within the legs' reach.
  const double low = config.robot.low_push_height_m;
  double low_q[hal::kNumJoints];
  if (low != 0.0 && (!std::isfinite(low) || !(low > 0.0 && low < config.robot.stand_height_m) ||
                     !control::stand_pose_joints(low, low_q))) {
    return ConfigStatus::BadParams;
  }
  return ConfigStatus::Ok;
}

}  // namespace locopush::loop
