// Learning the pushed box: the firmware's glue around estimation::BoxParamsEstimator. It turns
// what the loop has (box mocap samples, the motors' torques, the gait, the trunk estimate, the
// head on the face) into the estimator's inputs, and decides when the data describe the model
// it fits (a translating box pushed near its face's centre). docs/model-notes.md, "Estimating
// the box it is pushing", has the method and the figures.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "firmware/control/contact_geometry.hpp"
#include "firmware/control/contact_optimizer.hpp"
#include "firmware/control/gait.hpp"
#include "firmware/estimation/box_params_estimator.hpp"
#include "firmware/estimation/estimator.hpp"
#include "firmware/estimation/leg_force_observer.hpp"
#include "hal/types.hpp"

namespace locopush::loop {

/// The estimator's parameters for data from the trunk's force balance: a mass update needs a
/// window whose mean push lies 3 N from the pushes' running average (the estimator's own
/// default is 0.5 N). That clears the balance's own error: on legs with mass (the multibody
/// plant) a window's mean errs by about 0.7 N (one standard deviation), and a lower threshold
/// reads that error as "the velocity does not follow the push", i.e. as a heavy box
/// (docs/model-notes.md).
inline estimation::BoxParamsEstimatorParams balance_estimator_params() {
  estimation::BoxParamsEstimatorParams p;
  p.min_excitation_N = 3.0;
  return p;
}

/// The robot the force balance assumes. The SRBD plant's legs are massless and frictionless
/// and its robot weighs the SRBD's 12 kg: `massless_legs()`, the default, is that robot, and
/// its feet's forces come from the stance motors' torques by statics. The A1's legs are
/// 1.9 kg each (`a1()`): every foot's force from its leg's momentum (an observer), and the
/// robot's momentum its whole mass with the trunk plus the legs' motion relative to it.
struct BalanceModel {
  /// The whole robot's mass with the legs' momentum [kg]; massless legs take the SRBD's
  /// (RobotParams::mass_kg, legs lumped in).
  double robot_mass_kg = 0.0;
  /// 0: massless legs, the feet's forces from the stance motors' torques by statics. Above 0:
  /// the A1's legs (model/a1_params.hpp), every foot's force from its leg's momentum
  /// (estimation::LegForceObserver, this bandwidth [1/s]) and the legs' momentum relative to
  /// the trunk in the balance.
  double observer_gain_per_s = 0.0;
  /// The observer's joints' dry friction [N m], against the measured rate; it saturates from
  /// friction_rate_radps up.
  double joint_friction_Nm = 0.0;
  double friction_rate_radps = 0.1;

  static BalanceModel massless_legs() { return {}; }
  static BalanceModel a1() { return {model::a1::kTotalMass_kg, 200.0, model::a1::kJointFriction_Nm, 0.1}; }
};

struct BoxLearningParams {
  /// Its prior is set from the told box.
  estimation::BoxParamsEstimatorParams estimator = balance_estimator_params();
  /// Prior standard deviations relative to the told mass and mu.
  double prior_rel_sigma = 0.5;
  /// Data count only from pushes within this fraction of d_max of the face's centre and while
  /// the box turns no faster than this (the estimator's model has no rotation).
  double max_offset = 0.6;
  double max_yaw_rate_radps = 0.5;
  BalanceModel balance = BalanceModel::massless_legs();
};

class BoxLearning {
 public:
  /// The told box is the prior; `mocap_pos_sigma_m` sets the velocity noise the estimator
  /// expects. False when the estimator refuses the parameters, or the balance's are not
  /// finite and positive (a mass or friction below 0, a friction rate of 0).
  bool configure(const BoxLearningParams& p, const control::BoxParams& told, double mocap_pos_sigma_m);

  /// Every accepted box mocap sample (`jumped`: the box filter restarted on it).
  void on_box_sample(const hal::MocapPose& pose, bool jumped);
  /// Every tick, after the estimates: the force on the box from the trunk's balance, fed to the
  /// estimator as data while `pushing` and the push fits its model.
  void on_tick(hal::TimeUs now_us, bool pushing, const hal::MotorStates& joints,
               const control::GaitScheduler& gait, const estimation::RobotEstimate& robot,
               const estimation::BoxEstimate& box, const control::HeadOnFace& head, double d_max_m,
               double robot_mass_kg);

  estimation::BoxParamsEstimate estimate() const { return estimator_.estimate(); }
  const estimation::BoxParamsCounters& counters() const { return estimator_.counters(); }
  /// The feet's ground forces from the legs' momentum (only with observer_gain_per_s > 0).
  const estimation::LegForceObserver& leg_forces() const { return observer_; }
  /// The force on the box this tick [N, world] (the log's push_fx/fy).
  const Eigen::Vector2d& push_force_N() const { return force_N_; }

 private:
  BoxLearningParams params_{};
  estimation::BoxParamsEstimator estimator_{};
  estimation::BoxVelocityDifference velocity_{};
  /// The force from the legs' momentum (BalanceModel::observer_gain_per_s > 0).
  Eigen::Vector2d observed_push_force(hal::TimeUs now_us, const hal::MotorStates& joints,
                                      const estimation::RobotEstimate& robot, bool& valid);

  Eigen::Vector2d force_N_ = Eigen::Vector2d::Zero();
  estimation::LegForceObserver observer_{};
  Eigen::Vector2d legs_momentum_ = Eigen::Vector2d::Zero();  ///< world, horizontal, last tick's
  bool legs_momentum_valid_ = false;
  hal::TimeUs last_tick_us_ = -1;
};

/// The horizontal force the robot applies to the box now [N, world], from the trunk's force
/// balance: m a = sum of the ground forces + the box's force on the head (horizontal: gravity
/// has none), so the head pushes the box with sum(f) - m a. The ground forces are measured:
/// each stance foot's from its motors' reported torques, f = -J^-T tau (the legs' own inertia
/// neglected, as the SRBD does); a is the IMU's (gravity removed), m the SRBD mass. The sum includes the head's tangential friction on the
/// face. Zero when a stance leg's Jacobian is singular or a reading is not finite (the
/// estimator then rejects the tick).
Eigen::Vector2d push_force_on_box(const hal::MotorStates& joints, const control::GaitScheduler& gait,
                                  const estimation::RobotEstimate& robot, double robot_mass_kg, bool& valid);

}  // namespace locopush::loop
