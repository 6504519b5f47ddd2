// One tick's log row, from the pieces that made the tick: the executive hands over what each
// task left and this fills the row (units as LogRow says; float precision is what the log keeps).
#pragma once

#include "firmware/control/contact_geometry.hpp"
#include "firmware/control/gait.hpp"
#include "firmware/control/path.hpp"
#include "firmware/estimation/box_params_estimator.hpp"
#include "firmware/estimation/estimator.hpp"
#include "firmware/loop/log_ring.hpp"
#include "firmware/loop/mpc_task.hpp"
#include "firmware/loop/supervisor.hpp"
#include "hal/types.hpp"

namespace locopush::loop {

/// Stage outcomes of this tick (255 = the stage did not run or end this tick).
struct StageLog {
  std::uint8_t status = 255;
  std::uint8_t iterations = 0;
  float task_us = 0.0f;
};

template <int N>
LogRow make_log_row(hal::TimeUs now_us, const Supervisor& sup, const control::GaitScheduler& gait,
                    const control::HeadOnFace& head, const estimation::RobotEstimate& robot,
                    const estimation::BoxEstimate& box, const control::PathPoint& ref, double ref_speed_mps,
                    const ReleasedPlan<N>& plan, const StageLog& stage1, const StageLog& stage2,
                    const hal::MotorCommands& commands, control::BoxFace face,
                    const estimation::BoxParamsEstimate& box_params, const Eigen::Vector2d& push_force_N) {
  LogRow r;
  r.t_us = now_us;
  r.mode = static_cast<std::uint8_t>(sup.mode());
  r.has_fault = sup.has_fault() ? 1 : 0;
  r.fault = static_cast<std::uint8_t>(sup.last_fault());
  for (int leg = 0; leg < kNumLegs; ++leg) r.contacts |= gait.in_stance(leg) ? (1u << leg) : 0u;
  r.head_on_face = head.on_face ? 1 : 0;
  r.face = static_cast<std::uint8_t>(face.k);
  r.stage1_status = stage1.status;
  r.stage1_iterations = stage1.iterations;
  r.stage1_us = stage1.task_us;
  r.stage2_status = stage2.status;
  r.stage2_iterations = stage2.iterations;
  r.stage2_us = stage2.task_us;
  r.est_box_mass = static_cast<float>(box_params.mass_kg);
  r.est_box_mu = static_cast<float>(box_params.mu);
  r.est_box_confidence = static_cast<float>(box_params.confidence);
  r.push_force[0] = static_cast<float>(push_force_N.x());
  r.push_force[1] = static_cast<float>(push_force_N.y());
  r.plan_age_ms = plan.valid ? static_cast<float>((now_us - plan.state_time_us) * 1e-3) : -1.0f;
  using S = typename control::Stage2Qp::State;
  for (int i = 0; i < 3; ++i) {
    r.robot_p[i] = static_cast<float>(robot.position_m(i));
    r.robot_rpy[i] = static_cast<float>(robot.rpy_rad(i));
    r.robot_v[i] = static_cast<float>(robot.velocity_mps(i));
    r.robot_ref_p[i] = static_cast<float>(plan.out.reference[0](S::px + i));
  }
  r.box_x = static_cast<float>(box.x_m);
  r.box_y = static_cast<float>(box.y_m);
  r.box_yaw = static_cast<float>(box.yaw_rad);
  r.box_vx = static_cast<float>(box.vx_mps);
  r.box_vy = static_cast<float>(box.vy_mps);
  r.box_yaw_rate = static_cast<float>(box.yaw_rate_radps);
  r.box_tilt = static_cast<float>(box.tilt_rad);
  r.ref_x = static_cast<float>(ref.x_m);
  r.ref_y = static_cast<float>(ref.y_m);
  r.ref_yaw = static_cast<float>(ref.heading_rad);
  r.ref_speed = static_cast<float>(ref_speed_mps);
  r.f_c = static_cast<float>(plan.f_c_N);
  r.d = static_cast<float>(plan.d_m);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int i = 0; i < 3; ++i) r.grf[3 * leg + i] = plan.valid ? static_cast<float>(plan.out.grf_world_N[0][leg](i)) : 0.0f;
  }
  for (int j = 0; j < hal::kNumJoints; ++j) r.tau[j] = static_cast<float>(commands.joint[j].tau_ff);
  return r;
}

}  // namespace locopush::loop
