// The two MPC stages as the schedule runs them (firmware/loop/schedule.hpp): stage 1 whole in
// the MPC period's first frame, stage 2 in slices of interior-point iterations over the
// period's frames, its plan released at the end of the period. Both plan from the state
// measured at the period's first frame predicted over the delay until the legs use the plan
// (kPlanDelayTicks). Which box plan stage 2 follows comes from the mode and the controller:
// stage 1's, a baseline's, the hold's or the approach's (control::BoxPlanner).
#pragma once

#include <Eigen/Core>

#include "firmware/control/box_planner.hpp"
#include "firmware/control/contact_geometry.hpp"
#include "firmware/control/contact_optimizer.hpp"
#include "firmware/control/gait.hpp"
#include "firmware/control/leg_control.hpp"
#include "firmware/control/loco_mpc.hpp"
#include "firmware/estimation/box_params_estimator.hpp"
#include "firmware/estimation/estimator.hpp"
#include "firmware/loop/config.hpp"
#include "firmware/loop/schedule.hpp"
#include "firmware/loop/supervisor.hpp"
#include "hal/types.hpp"

namespace locopush::loop {

/// What the MPC period plans from, taken in its first frame from this tick's estimates.
struct MpcSnapshot {
  Mode mode = Mode::Boot;
  hal::TimeUs time_us = 0;
  bool trunk_valid = false;
  control::SrbdState trunk{};
  bool box_valid = false;
  control::BoxPlanarState box{};
  control::HeadOnFace head{};
  Eigen::Vector3d foot_world_m[kNumLegs];  ///< where the feet are now
  int plan_fallbacks = 0;                  ///< shifted plans in a row so far (the supervisor's count)
};

/// The box estimate as the planners' planar state.
control::BoxPlanarState planar(const estimation::BoxEstimate& b);

/// This tick's snapshot: estimates, head geometry and the feet's world positions (forward
/// kinematics of the measured joint angles).
MpcSnapshot make_snapshot(Mode mode, hal::TimeUs now_us, const estimation::RobotEstimate& robot,
                          const estimation::BoxEstimate& box, control::BoxFace face,
                          const control::HeadOnFace& head, const hal::MotorStates& joints, int plan_fallbacks);

template <int N>
struct ReleasedPlan;

/// What the leg controller follows this tick: the trunk estimate, the gait's phases and the
/// released plan's first forces and reference rates (zero forces before the first plan).
template <int N>
control::LegControlInput leg_control_input(const estimation::RobotEstimate& robot, const hal::MotorStates& joints,
                                           const control::GaitScheduler& gait, const ReleasedPlan<N>& plan);

/// The plan the legs follow: stage 2's forces and references, released once per period.
template <int N>
struct ReleasedPlan {
  control::LocoMpcOutput<N> out{};
  double f_c_N = 0.0, d_m = 0.0;      ///< the push the plan applies first (for the log)
  hal::TimeUs state_time_us = -1;     ///< when the state it was planned from was measured
  bool valid = false;
};

/// What the push looks like this tick, from the estimates: the head against the pushed face,
/// the trunk's alignment with it, the path's end, and the push monitor's verdict.
struct PushObservation {
  control::HeadOnFace head{};
  bool aligned = false;    ///< trunk heading within approach_yaw_tolerance_rad of the push direction
  bool path_done = false;
  PushVerdict verdict{};
};

/// How the period that was last released went, for the supervisor (read once).
struct PlanOutcome {
  bool ok = false;      ///< a fresh plan (stage 1's or a baseline's in Push, stage 2's in Approach)
  bool failed = false;  ///< a solve failed this period
};

template <int N>
control::LegControlInput leg_control_input(const estimation::RobotEstimate& robot, const hal::MotorStates& joints,
                                           const control::GaitScheduler& gait, const ReleasedPlan<N>& plan) {
  control::LegControlInput in;
  in.R_world_body = robot.R_world_body;
  in.position_m = robot.position_m;
  in.velocity_mps = robot.velocity_mps;
  in.omega_world_radps = robot.omega_world_radps;
  in.yaw_rad = robot.rpy_rad.z();
  in.joints = joints;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    in.phase[leg] = gait.leg(leg);
    in.grf_world_N[leg] = plan.valid ? plan.out.grf_world_N[0][leg] : Eigen::Vector3d::Zero();
  }
  if (plan.valid) {
    using S = control::Stage2Qp::State;
    const auto& r = plan.out.reference[1];
    in.v_des_world_mps = Eigen::Vector3d(r(S::vx), r(S::vy), 0.0);
    in.yaw_rate_des_radps = r(S::wz);
  }
  return in;
}

template <class S1, class S2>
class MpcTask {
 public:
  static constexpr int N = S1::N;
  static_assert(S1::N == S2::N, "both stages plan over the same horizon");

  explicit MpcTask(FirmwareCounters& counters) : counters_(counters) {}

  void configure(const FirmwareConfig& config, const control::Path& path);
  void set_controller(ControllerKind c) { controller_ = c; }

  // Mode-entry actions (Supervisor's entry_actions).
  void hold_at(const control::TrunkPose& pose) { hold_ = pose; }
  /// Holds where the trunk can stop: its stopping distance ahead at kHoldDecel_mps2, not where
  /// it is (a hold entered at 0.6 m/s otherwise pulls the trunk back past itself).
  /// `back_m` > 0: that far behind the trunk along its heading instead (the head lets go of a
  /// box that leans on it; pushing speeds stop within 4.5 cm, against the box).
  void hold_where_it_stops(const estimation::RobotEstimate& robot, double back_m = 0.0);
  static constexpr double kHoldDecel_mps2 = 1.0;
  void restart_reference(const control::BoxPlanarState& box) { planner_.start_push(box); }
  void reset_stage1() { stage1_.reset(); }
  /// From now on the trunk's reference height moves to RobotParams::low_push_height_m at
  /// kTrunkLowerRate_mps (the supervisor's lower push after a box tipped).
  void lower_push() { height_target_m_ = config_.robot.low_push_height_m; }
  static constexpr double kTrunkLowerRate_mps = 0.1;
  /// The trunk height stage 2's reference holds this period.
  double trunk_height_m() const { return trunk_height_m_; }
  /// Stage 1 plans with the estimated mass and friction once the estimator has used any data
  /// (before that, with the box as told). Only the hierarchical MPC's stage 1 uses them.
  void use_box_estimate(const estimation::BoxParamsEstimate& e) {
    if (e.updates > 0) stage1_.set_mass_and_friction(e.mass_kg, e.mu);
  }
  /// Chooses the face to push for the box `raw` (its own heading, as mocap gives it): the one
  /// whose push direction is closest to the path's heading there. A change reconfigures the
  /// stages for the box seen from the new face; true when the face changed.
  bool choose_face(const control::BoxPlanarState& raw);
  control::BoxFace face() const { return face_; }
  /// The box as the controllers see it: from the pushed face.
  control::BoxPlanarState seen(const control::BoxPlanarState& raw) const { return control::seen_from(raw, face_); }
  const control::BoxParams& pushed_box() const { return pushed_box_; }
  /// This tick's observation of the push (the estimate task's), `raw` the box as mocap sees it.
  PushObservation observe(hal::TimeUs now_us, Mode mode, const estimation::RobotEstimate& robot,
                          const estimation::BoxEstimate& raw, double tilt_rad);

  /// Stage 1's row (the period's first frame): plans the box from `s` for the mode.
  void run_stage1(const MpcSnapshot& s, const control::GaitScheduler& gait);
  /// Stage 2's row, every frame: the first frame builds the problem from the box plan and
  /// begins the solve, every frame runs its slice; the period's last frame releases the plan.
  void run_stage2(std::uint32_t frame);

  const ReleasedPlan<N>& released() const { return released_; }
  PlanOutcome take_outcome() {
    const PlanOutcome o = outcome_;
    outcome_ = PlanOutcome{};
    return o;
  }
  const control::BoxPlanner<N>& planner() const { return planner_; }
  bool path_done(const control::BoxPlanarState& box) const { return planner_.path_done(box); }

  // Logs and tests.
  const control::ContactPlan<N>& contact_plan() const { return plan1_; }
  const control::LocoMpcOutput<N>& stage2_output() const { return released_.out; }
  const control::BoxPlanForRobot<N>& box_plan() const { return plan_; }
  /// The last stage-2 solve's result, released or not.
  const mpc::QpResult& stage2_result() const { return out2_.qp; }
  bool stage1_ran() const { return stage1_ran_; }
  bool stage2_ended() const { return stage2_ended_; }
  const control::ContactOptimizer<S1>& stage1_optimizer() const { return stage1_; }
  const control::LocoMpc<S2>& stage2_mpc() const { return stage2_; }
  /// Fault injection (tests): the next `count` plans are treated as failed.
  void inject_failures(int count) { injected_failures_ = count; }
  /// WCET: every solve runs all of its capped iterations.
  void force_cap_path(bool on) {
    stage1_.set_qp_cap_path(on);
    stage2_.set_qp_cap_path(on);
  }

 private:
  bool take_injected_failure() { return injected_failures_ > 0 ? (--injected_failures_, true) : false; }
  void end_stage2(control::LocoStatus st);

  FirmwareCounters& counters_;
  FirmwareConfig config_{};
  PushMonitor monitor_{};
  control::BoxFace face_{};
  control::BoxParams pushed_box_{};
  ControllerKind controller_ = ControllerKind::Hmpc;
  int max_fallbacks_ = 3;
  double delay_s_ = kPlanDelayTicks * kTickUs * 1e-6;
  double dt_s_ = S1::kDt;
  double trunk_height_m_ = 0.0;   ///< stage 2's reference height now
  double height_target_m_ = 0.0;  ///< where it moves to
  control::ContactOptimizer<S1> stage1_{};
  control::LocoMpc<S2> stage2_{};
  control::BoxPlanner<N> planner_{};
  control::TrunkPose hold_{};
  control::BoxReference<N> reference_{};
  control::ContactPlan<N> plan1_{};
  control::BoxPlanForRobot<N> plan_{};
  bool have_plan_ = false;
  MpcSnapshot snapshot_{};
  typename control::LocoMpc<S2>::Input in2_{};
  control::LocoMpcOutput<N> out2_{};
  bool solving_ = false;
  control::LocoStatus stage2_status_ = control::LocoStatus::Ok;
  ReleasedPlan<N> released_{};
  PlanOutcome outcome_{}, pending_{};
  bool stage1_ran_ = false, stage2_ended_ = false;
  int injected_failures_ = 0;
};

extern template class MpcTask<control::Stage1Qp, control::Stage2Qp>;

}  // namespace locopush::loop
