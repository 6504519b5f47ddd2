#include "firmware/control/gait.hpp"

#include <cmath>

namespace locopush::control {

namespace {

double wrap_unit(double x) {
  // x is finite and within a few cycles of [0, 1): a bounded fix-up, no fmod loop.
  double w = x - std::floor(x);
  if (w >= 1.0) w = 0.0;  // floor rounding on values just below an integer
  return w;
}

}  // namespace

const char* to_string(GaitType type) {
  switch (type) {
    case GaitType::Stand: return "stand";
    case GaitType::Trot: return "trot";
  }
  return "unknown";
}

GaitStatus GaitScheduler::configure(const GaitParams& p) {
  bool ok = std::isfinite(p.period_s) && std::isfinite(p.duty) && p.period_s > 0.0 &&
            p.duty > 0.0 && p.duty < 1.0;
  for (int i = 0; i < kNumLegs; ++i) ok = ok && std::isfinite(p.offset[i]);
  if (!ok) return GaitStatus::BadParams;
  params_ = p;
  for (int i = 0; i < kNumLegs; ++i) params_.offset[i] = wrap_unit(p.offset[i]);
  return GaitStatus::Ok;
}

void GaitScheduler::request(GaitType type) {
  if (type == requested_) return;
  if (type == GaitType::Trot) {
    phase_ = 0.0;
    for (double& t : landing_in_s_) t = 0.0;
  } else {
    // Feet in the air finish their swing, then stay down.
    for (int i = 0; i < kNumLegs; ++i) {
      const LegPhase p = leg_at(i, 0.0);
      landing_in_s_[i] = p.stance ? 0.0 : p.remaining_s;
    }
  }
  requested_ = type;
}

GaitStatus GaitScheduler::advance(double dt_s) {
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return GaitStatus::BadTimeStep;
  phase_ = wrap_unit(phase_ + dt_s / params_.period_s);
  for (double& t : landing_in_s_) t = (t > dt_s) ? t - dt_s : 0.0;
  return GaitStatus::Ok;
}

bool GaitScheduler::settling() const {
  if (requested_ != GaitType::Stand) return false;
  for (double t : landing_in_s_) {
    if (t > 0.0) return true;
  }
  return false;
}

double GaitScheduler::leg_cycle_phase(int leg, double ahead_s) const {
  return wrap_unit(phase_ + params_.offset[leg] + ahead_s / params_.period_s);
}

LegPhase GaitScheduler::leg_at(int leg, double ahead_s) const {
  LegPhase out;
  if (leg < 0 || leg >= kNumLegs) return out;
  const double stance_s = params_.duty * params_.period_s;
  const double swing_s = params_.period_s - stance_s;
  out.stance_time_s = stance_s;
  out.swing_time_s = swing_s;

  if (requested_ == GaitType::Stand) {
    const double landing = landing_in_s_[leg] - ahead_s;
    if (landing > 0.0) {
      // Still finishing the swing that was under way when the stand was requested.
      out.stance = false;
      out.remaining_s = landing;
      out.progress = 1.0 - landing / swing_s;
      if (out.progress < 0.0) out.progress = 0.0;
    } else {
      out.stance = true;
      out.progress = 0.0;
      out.remaining_s = 0.0;
    }
    return out;
  }

  const double phi = leg_cycle_phase(leg, ahead_s);
  if (phi < params_.duty) {
    out.stance = true;
    out.progress = phi / params_.duty;
    out.remaining_s = (params_.duty - phi) * params_.period_s;
  } else {
    out.stance = false;
    out.progress = (phi - params_.duty) / (1.0 - params_.duty);
    out.remaining_s = (1.0 - phi) * params_.period_s;
  }
  return out;
}

LegPhase GaitScheduler::leg(int leg) const { return leg_at(leg, 0.0); }

}  // namespace locopush::control
