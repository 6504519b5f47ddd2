#include "firmware/loop/mpc_task.hpp"

#include <cmath>
#include <limits>

#include "firmware/control/prediction.hpp"
#include "firmware/model/angles.hpp"
#include "firmware/model/leg_kinematics.hpp"

namespace locopush::loop {

control::BoxPlanarState planar(const estimation::BoxEstimate& b) {
  return {b.yaw_rad, b.x_m, b.y_m, b.yaw_rate_radps, b.vx_mps, b.vy_mps};
}

MpcSnapshot make_snapshot(Mode mode, hal::TimeUs now_us, const estimation::RobotEstimate& robot,
                          const estimation::BoxEstimate& box, control::BoxFace face,
                          const control::HeadOnFace& head, const hal::MotorStates& joints, int plan_fallbacks) {
  MpcSnapshot s;
  s.mode = mode;
  s.time_us = now_us;
  s.trunk_valid = robot.position_valid;
  s.trunk = {robot.rpy_rad, robot.position_m, robot.omega_world_radps, robot.velocity_mps};
  s.box_valid = box.valid;
  s.box = control::seen_from(planar(box), face);
  s.head = head;
  s.plan_fallbacks = plan_fallbacks;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const hal::JointState* j = &joints.joint[hal::kJointsPerLeg * leg];
    const Eigen::Vector3d q(j[0].q, j[1].q, j[2].q);
    s.foot_world_m[leg] = robot.position_m + robot.R_world_body * model::foot_position_body(static_cast<model::Leg>(leg), q);
  }
  return s;
}

template <class S1, class S2>
void MpcTask<S1, S2>::hold_where_it_stops(const estimation::RobotEstimate& robot, double back_m) {
  const double yaw = robot.rpy_rad.z();
  if (back_m > 0.0) {
    hold_ = {robot.position_m.x() - back_m * std::cos(yaw), robot.position_m.y() - back_m * std::sin(yaw), yaw};
    return;
  }
  const Eigen::Vector2d v = robot.velocity_mps.head<2>();
  const Eigen::Vector2d stop = v * (v.norm() / (2.0 * kHoldDecel_mps2));
  hold_ = {robot.position_m.x() + stop.x(), robot.position_m.y() + stop.y(), yaw};
}

template <class S1, class S2>
void MpcTask<S1, S2>::configure(const FirmwareConfig& c, const control::Path& path) {
  config_ = c;
  face_ = control::BoxFace{};
  pushed_box_ = c.box;
  controller_ = c.controller;
  max_fallbacks_ = c.supervisor.max_plan_fallbacks;
  dt_s_ = c.mpc_dt_s;
  stage1_.configure(c.box, c.stage1);
  stage2_.configure(c.robot, c.box, c.stage2);
  planner_.configure(path, c.box, c.robot, c.stage1, c.planner, c.mpc_dt_s, c.stage1.solve_period_s);
  PushMonitorParams mp = c.push_monitor;
  if (mp.max_push_N == 0.0) {  // what the stance feet's friction can hold at all
    mp.max_push_N = c.stage2.mu_foot * c.robot.mass_kg * c.stage2.gravity_mps2;
  }
  monitor_.configure(mp);
  monitor_.reset();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    in2_.hip_offset_body_m[leg] = model::hip_position_body(static_cast<model::Leg>(leg));
  }
  trunk_height_m_ = height_target_m_ = c.robot.stand_height_m;
  have_plan_ = solving_ = false;
  released_.valid = false;
  released_.state_time_us = -1;
}

template <class S1, class S2>
bool MpcTask<S1, S2>::choose_face(const control::BoxPlanarState& raw) {
  const control::BoxFace next = control::choose_face(raw.yaw_rad, planner_.wanted_heading(raw), face_);
  if (next.k == face_.k) return false;
  face_ = next;
  pushed_box_ = control::seen_from(config_.box, face_);
  stage1_.configure(pushed_box_, config_.stage1);
  stage2_.configure(config_.robot, pushed_box_, config_.stage2);
  planner_.set_box(pushed_box_);
  ++counters_.face_changes;
  return true;
}

template <class S1, class S2>
PushObservation MpcTask<S1, S2>::observe(hal::TimeUs now_us, Mode mode, const estimation::RobotEstimate& robot,
                                         const estimation::BoxEstimate& raw, double tilt_rad) {
  PushObservation o;
  const control::BoxPlanarState seen_box = seen(planar(raw));
  if (robot.position_valid && raw.valid) {
    o.head = control::head_on_rear_face(robot.position_m, robot.R_world_body, config_.robot.head_reach_m, seen_box,
                                        pushed_box_.depth_m, pushed_box_.width_m, config_.head_face_tolerance_m);
  }
  o.aligned = std::fabs(model::wrap_pi(robot.rpy_rad.z() - seen_box.yaw_rad)) <= config_.approach_yaw_tolerance_rad;
  o.path_done = raw.valid && planner_.path_done(seen_box);
  PushMonitorInput in;
  in.now_us = now_us;
  in.pushing = mode == Mode::Push && raw.valid;
  const control::BoxPlanarState box = seen(planar(raw));
  const control::Path& path = planner_.path();
  in.s_box_m = path.project(box.x_m, box.y_m);
  in.heading_error_rad = model::wrap_pi(box.yaw_rad - planner_.wanted_heading(box));
  in.done = planner_.path_done(box);
  // In the end zone progress is toward the end point.
  const control::Waypoint& end = path.waypoint(path.size() - 1);
  in.s_box_m = std::min(in.s_box_m, path.length() - std::hypot(end.x_m - box.x_m, end.y_m - box.y_m));
  in.box_speed_mps = std::hypot(box.vx_mps, box.vy_mps);
  in.planned_push_N = released_.valid ? released_.f_c_N : 0.0;
  in.reference_speed_mps = planner_.reference_speed();
  in.box_jumped_at_us = raw.jumped_at_us;
  in.tilt_rad = tilt_rad;
  in.box_tilt_rad = raw.tilt_rad;
  o.verdict = monitor_.update(in);
  return o;
}

template <class S1, class S2>
void MpcTask<S1, S2>::run_stage1(const MpcSnapshot& s, const control::GaitScheduler& gait) {
  snapshot_ = s;
  stage1_ran_ = false;
  // What the legs will be doing while the plan applies.
  gait.horizon_contacts(dt_s_, in2_.contact, delay_s_);
  const control::BoxPlanarState box = control::predict_box(s.box, delay_s_);
  if (s.mode == Mode::Push && s.box_valid) {
    planner_.push_reference(box, reference_);
    stage1_ran_ = true;
    if (controller_ != ControllerKind::Hmpc) {
      planner_.baseline_plan(controller_ == ControllerKind::Heuristic, box, reference_, plan_);
      have_plan_ = true;
      pending_.ok = true;
      return;
    }
    stage1_.set_measured_offset(s.head.on_face ? s.head.across_m : std::numeric_limits<double>::quiet_NaN());
    control::PlanStatus st = stage1_.solve(box, reference_, plan1_);
    if (take_injected_failure()) st = control::PlanStatus::SolverFailed;
    if (st == control::PlanStatus::Ok) {
      control::BoxPlanner<N>::from_contact_plan(plan1_, plan_);
      have_plan_ = true;
      pending_.ok = true;
      ++counters_.stage1_solves;
    } else {
      ++counters_.stage1_failures;
      pending_.failed = true;
      // At most max_plan_fallbacks shifted plans in a row: at one failure more the supervisor
      // holds, and the hold plan replaces the last shifted one.
      if (have_plan_ && s.plan_fallbacks < max_fallbacks_) {
        planner_.shift_plan(plan_);
        ++counters_.plan_fallbacks;
      }
    }
  } else if (s.mode == Mode::Approach && s.box_valid) {
    const control::SrbdState trunk = control::predict_trunk(s.trunk, delay_s_);
    planner_.approach_plan({trunk.position_m.x(), trunk.position_m.y(), trunk.rpy_rad.z()}, box, plan_);
    have_plan_ = true;
  } else {
    planner_.hold_plan(hold_, plan_);
    have_plan_ = true;
  }
}

template <class S1, class S2>
void MpcTask<S1, S2>::run_stage2(std::uint32_t frame) {
  const std::uint32_t f = frame % kMpcPeriodTicks;
  stage2_ended_ = false;
  if (f == 0) {
    solving_ = false;
    const Mode m = snapshot_.mode;
    const bool runs = m == Mode::Balance || m == Mode::Push || m == Mode::Hold || m == Mode::Approach;
    // The reference height steps toward its target once per period (a lowered push).
    const double step = kTrunkLowerRate_mps * kMpcPeriodTicks * kTickUs * 1e-6;
    const double gap = height_target_m_ - trunk_height_m_;
    trunk_height_m_ = std::fabs(gap) <= step ? height_target_m_ : trunk_height_m_ + (gap > 0.0 ? step : -step);
    stage2_.set_stand_height(trunk_height_m_);
    if (runs && have_plan_ && snapshot_.trunk_valid) {
      in2_.x0 = control::predict_trunk(snapshot_.trunk, delay_s_);
      for (int leg = 0; leg < kNumLegs; ++leg) in2_.foot_world_m[leg] = snapshot_.foot_world_m[leg];
      in2_.plan = plan_;
      // No contact, no reaction: the plan's push only loads the robot once the head touches.
      if (!snapshot_.head.on_face) {
        for (int k = 0; k < N; ++k) in2_.plan.f_c_N[k] = 0.0;
      }
      stage2_status_ = stage2_.begin(in2_, out2_);
      solving_ = true;
    }
  }
  if (solving_ && stage2_status_ == control::LocoStatus::InProgress) {
    stage2_status_ = stage2_.resume(kStage2SliceIterations[f], out2_);
  }
  if (f + 1 == kMpcPeriodTicks) {
    if (solving_) end_stage2(stage2_status_);
    outcome_ = pending_;
    pending_ = PlanOutcome{};
    solving_ = false;
  }
}

template <class S1, class S2>
void MpcTask<S1, S2>::end_stage2(control::LocoStatus st) {
  stage2_ended_ = true;
  const Mode m = snapshot_.mode;
  if (st == control::LocoStatus::Ok && m == Mode::Push && controller_ != ControllerKind::Hmpc &&
      take_injected_failure()) {
    st = control::LocoStatus::SolverFailed;
  }
  if (st != control::LocoStatus::Ok) {
    ++counters_.stage2_failures;
    pending_.failed = true;  // the forces of the last release stay in force
    return;
  }
  ++counters_.stage2_solves;
  // Walking to the box, stage 2 is the only solver: its success ends a run of failures (in
  // Push, stage 1's plans do; a stage-2 success on a shifted plan must not).
  if (m == Mode::Approach) pending_.ok = true;
  released_.out = out2_;
  released_.f_c_N = in2_.plan.f_c_N[0];
  released_.d_m = in2_.plan.d_m[0];
  released_.state_time_us = snapshot_.time_us;
  released_.valid = true;
}

template class MpcTask<control::Stage1Qp, control::Stage2Qp>;

}  // namespace locopush::loop
