#include "firmware/estimation/leg_force_observer.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/model/leg_kinematics.hpp"

namespace locopush::estimation {
namespace {

/// Step of the forward differences of the kinetic energy [rad]: it moves a mass-matrix entry by
/// about 1e-7 of itself, well above rounding; the difference's own error is of that order.
constexpr double kEnergyStep_rad = 1e-6;

}  // namespace

bool LegForceObserver::configure(const LegForceObserverParams& p) {
  const bool finite = std::isfinite(p.gain_per_s) && std::isfinite(p.joint_friction_Nm) &&
                      std::isfinite(p.friction_rate_radps);
  // K dt < 1 at the 1 ms tick keeps the discrete lag monotone.
  if (!(finite && p.gain_per_s > 0.0 && p.gain_per_s < 1000.0 && p.joint_friction_Nm >= 0.0 &&
        p.friction_rate_radps > 0.0)) {
    return false;
  }
  params_ = p;
  reset();
  return true;
}

void LegForceObserver::reset() {
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    p0_[leg].setZero();
    integral_[leg].setZero();
    residual_[leg].setZero();
    force_[leg].setZero();
    motion_[leg] = model::LegMotion{};
  }
  started_ = false;
}

bool LegForceObserver::update(const hal::MotorStates& joints, const Eigen::Vector3d& g_eff_body_mps2, double dt_s) {
  // K dt < 1 keeps the discrete lag stable (a late tick beyond 1/K restarts it).
  bool finite = std::isfinite(dt_s) && dt_s > 0.0 && params_.gain_per_s * dt_s < 1.0 && model::all_finite(g_eff_body_mps2);
  for (int k = 0; k < hal::kNumJoints && finite; ++k) {
    const hal::JointState& j = joints.joint[k];
    finite = std::isfinite(j.q) && std::isfinite(j.dq) && std::isfinite(j.tau);
  }
  if (!finite) {
    reset();
    return false;
  }
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    const hal::JointState* j = &joints.joint[hal::kJointsPerLeg * leg];
    const model::Leg l = static_cast<model::Leg>(leg);
    const Eigen::Vector3d q(j[0].q, j[1].q, j[2].q);
    const Eigen::Vector3d dq(j[0].dq, j[1].dq, j[2].dq);
    const model::LegLinks links = model::leg_links(l, q);
    motion_[leg] = model::leg_motion(l, links, dq);
    const Eigen::Vector3d& p = motion_[leg].momentum;
    if (!started_) {
      p0_[leg] = p;
      continue;
    }
    // dT/dq: the hip angle turns the whole leg about the hip's axis and changes no inertia.
    Eigen::Vector3d energy_slope = Eigen::Vector3d::Zero();
    for (int k = 1; k < hal::kJointsPerLeg; ++k) {
      Eigen::Vector3d moved = q;
      moved(k) += kEnergyStep_rad;
      energy_slope(k) =
          (model::leg_motion(l, model::leg_links(l, moved), dq).kinetic_energy_J - motion_[leg].kinetic_energy_J) /
          kEnergyStep_rad;
    }
    Eigen::Vector3d drive = Eigen::Vector3d(j[0].tau, j[1].tau, j[2].tau) +
                            model::leg_gravity_torque(links, g_eff_body_mps2) + energy_slope;
    for (int k = 0; k < hal::kJointsPerLeg; ++k) {
      drive(k) -= params_.joint_friction_Nm * std::clamp(dq(k) / params_.friction_rate_radps, -1.0, 1.0);
    }
    integral_[leg] += (drive + residual_[leg]) * dt_s;
    residual_[leg] = params_.gain_per_s * (p - p0_[leg] - integral_[leg]);
    const Eigen::Matrix3d J = model::foot_jacobian(l, q);
    if (!model::foot_force_from_joint_torque(J, residual_[leg], 1e-6, force_[leg])) force_[leg].setZero();
  }
  started_ = true;
  return true;
}

}  // namespace locopush::estimation
