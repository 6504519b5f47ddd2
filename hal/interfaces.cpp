#include "hal/interfaces.hpp"

#include <cmath>

namespace locopush::hal {

namespace {

bool finite(double v) { return std::isfinite(v); }
bool within(double v, double lo, double hi) { return v >= lo && v <= hi; }

}  // namespace

bool command_is_valid(const JointCommand& c, const JointLimits& limits, int joint) {
  if (joint < 0 || joint >= kNumJoints) return false;
  if (!(finite(c.q) && finite(c.dq) && finite(c.kp) && finite(c.kd) && finite(c.tau_ff))) {
    return false;
  }
  return within(c.q, limits.q_min[joint], limits.q_max[joint]) &&
         within(c.dq, -limits.dq_max, limits.dq_max) && within(c.kp, 0.0, limits.kp_max) &&
         within(c.kd, 0.0, limits.kd_max) && within(c.tau_ff, -limits.tau_max, limits.tau_max);
}

bool commands_are_valid(const MotorCommands& c, const JointLimits& limits) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (!command_is_valid(c.joint[j], limits, j)) return false;
  }
  return true;
}

JointLimits a1_joint_limits() {
  // Unitree a1_description joint ranges: hip +-46 deg, thigh -60..240 deg, calf -154.5..-52.5
  // deg, converted as firmware/model converts them. The same doubles matter: a command the
  // firmware clamps to a range end (a damping command of a folded leg) must pass this check.
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
  constexpr double kMin[kJointsPerLeg] = {-46.0 * kRadPerDeg, -60.0 * kRadPerDeg, -154.5 * kRadPerDeg};
  constexpr double kMax[kJointsPerLeg] = {46.0 * kRadPerDeg, 240.0 * kRadPerDeg, -52.5 * kRadPerDeg};
  JointLimits l{};
  for (int j = 0; j < kNumJoints; ++j) {
    l.q_min[j] = kMin[j % kJointsPerLeg];
    l.q_max[j] = kMax[j % kJointsPerLeg];
  }
  l.dq_max = 21.0;
  l.kp_max = 500.0;
  l.kd_max = 5.0;
  l.tau_max = 33.5;
  return l;
}

}  // namespace locopush::hal
