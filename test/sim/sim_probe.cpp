// Scratch: a straight push, printing the state.
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include "test/sim/closed_loop.hpp"
using namespace locopush;
int main(int argc, char** argv) {
  sim::ClosedLoopConfig cfg;
  const double speed = argc > 1 ? atof(argv[1]) : 0.3;
  const int ctl = argc > 2 ? atoi(argv[2]) : 2;
  const double t_end = argc > 3 ? atof(argv[3]) : 15.0;
  const double dt_print = argc > 4 ? atof(argv[4]) : 0.25;
  const double t_from = argc > 5 ? atof(argv[5]) : 0.0;
  cfg.firmware.controller = static_cast<loop::ControllerKind>(ctl);
  if (argc > 6) cfg.plant.initial.box_gap_m = atof(argv[6]);
  if (getenv("QRP")) cfg.firmware.stage2.q_roll_pitch = atof(getenv("QRP"));
  if (getenv("QP")) cfg.firmware.stage2.q_pxy = atof(getenv("QP"));
  if (getenv("QW")) cfg.firmware.stage2.q_omega = atof(getenv("QW"));
  if (getenv("QV")) cfg.firmware.stage2.q_vxy = atof(getenv("QV"));
  if (getenv("RF")) cfg.firmware.stage2.r_force = atof(getenv("RF"));
  if (getenv("QZ")) cfg.firmware.stage2.q_pz = atof(getenv("QZ"));
  if (getenv("S1D")) cfg.firmware.stage1.r_offset = atof(getenv("S1D"));
  if (getenv("S1Y")) cfg.firmware.stage1.q_yaw = atof(getenv("S1Y"));
  cfg.firmware.supervisor.overrun_limit = 64;
  cfg.firmware.supervisor.overrun_window_ticks = 2;
  const control::Waypoint w[2] = {{0.48, 0.0, speed}, {6.48, 0.0, 0.0}};
  cfg.path.set(w, 2);
  sim::ClosedLoop loop(cfg);
  if (loop.config_error()) { std::printf("config: %s\n", loop.config_error()); return 1; }
  for (double tp = dt_print; tp <= t_end + 1e-9; tp += dt_print) {
    loop.run_until(static_cast<hal::TimeUs>(tp * 1e6 + 0.5));
    if (tp < t_from) continue;
    const auto& t = loop.plant().truth();
    const auto& fw = loop.firmware();
    const Eigen::Matrix3d Rt = t.trunk.orientation.toRotationMatrix(); const Eigen::Vector3d rpy(std::atan2(Rt(1,0),Rt(0,0)), std::asin(-Rt(2,0)), std::atan2(Rt(2,1),Rt(2,2)));
    char feet[5] = "....";
    for (int i = 0; i < 4; ++i) feet[i] = "wSs"[(int)t.feet[i].mode];
    double fz = 0, fx = 0; for (int i = 0; i < 4; ++i) { fz += t.feet[i].force_w.z(); fx += t.feet[i].force_w.x(); }
    double cfz = 0, cfx = 0; for (int i = 0; i < 4; ++i) { cfz += fw.stage2_output().grf_world_N[0][i].z(); cfx += fw.stage2_output().grf_world_N[0][i].x(); }
    std::printf("cmdF=(%.0f %.0f) tau=(%.1f %.1f %.1f | %.1f %.1f %.1f) q=(%.2f %.2f %.2f) ", cfx, cfz, fw.commands().joint[0].tau_ff, fw.commands().joint[1].tau_ff, fw.commands().joint[2].tau_ff, t.tau_Nm[0], t.tau_Nm[1], t.tau_Nm[2], t.q_rad[0], t.q_rad[1], t.q_rad[2]);
    const auto& o2 = fw.stage2_output(); std::printf("pred_roll=(%.3f %.3f %.3f) est_rpy=(%.3f %.3f) w_est=(%.3f %.3f %.3f) w_true_b=(%.3f %.3f %.3f) ", o2.predicted[0](0), o2.predicted[3](0), o2.predicted[10](0), fw.robot_estimate().rpy_rad.x(), fw.robot_estimate().rpy_rad.y(), fw.robot_estimate().omega_world_radps.x(), fw.robot_estimate().omega_world_radps.y(), fw.robot_estimate().omega_world_radps.z(), t.trunk.omega_b.x(), t.trunk.omega_b.y(), t.trunk.omega_b.z());
    for (int i=0;i<4;i++) std::printf("f%d=(%.0f %.0f %.0f|%.0f %.0f %.0f) ", i, o2.grf_world_N[0][i].x(), o2.grf_world_N[0][i].y(), o2.grf_world_N[0][i].z(), t.feet[i].force_w.x(), t.feet[i].force_w.y(), t.feet[i].force_w.z());
    { const auto& rr = fw.stage2_output().reference[0]; const double c = std::cos(t.box.yaw_rad), sn = std::sin(t.box.yaw_rad); const double rx = rr(3) - t.box.x_m, ry = rr(4) - t.box.y_m; const double ax = t.trunk.position_w.x() - t.box.x_m, ay = t.trunk.position_w.y() - t.box.y_m; std::printf("REF_boxframe=(%.3f %.3f) ACT_boxframe=(%.3f %.3f) yawref=%.3f ", c*rx+sn*ry, -sn*rx+c*ry, c*ax+sn*ay, -sn*ax+c*ay, rr(2)); }
    { Eigen::Vector3d tau = Eigen::Vector3d::Zero(); for (int i=0;i<4;i++) { Eigen::Vector3d r = t.feet[i].position_w - t.trunk.position_w; tau += r.cross(t.feet[i].force_w); if (t.feet[i].mode != sim::FootMode::Swing) std::printf("r%d=(%.3f %.3f %.3f) ", i, r.x(), r.y(), r.z()); } std::printf("tau_plant=(%.2f %.2f %.2f) ", tau.x(), tau.y(), tau.z()); }
    std::printf("t=%.3f %s p=(%.3f %.3f %.3f) rp=(%.3f %.3f) yaw=%.3f v=(%.2f %.2f) est_v=(%.2f %.2f) feet=%s Fx=%.0f Fz=%.0f box=(%.3f %.3f %.3f) vb=%.2f head=%d d=%.3f fc=%.1f plan(fc=%.1f d=%.3f) s1=%d/%d s2=%d/%d %s\n",
      tp, loop::to_string(fw.mode()), t.trunk.position_w.x(), t.trunk.position_w.y(), t.trunk.position_w.z(),
      rpy(2), rpy(1), rpy(0), t.trunk.velocity_w.x(), t.trunk.velocity_w.y(), fw.robot_estimate().velocity_mps.x(), fw.robot_estimate().velocity_mps.y(), feet, fx, fz,
      t.box.x_m, t.box.y_m, t.box.yaw_rad, t.box.vx_mps, t.head.active, t.head.d_m,
      t.head.normal_force_N, fw.contact_plan().f_c_N[0], fw.contact_plan().d_m[0], (int)fw.contact_plan().qp.status, fw.contact_plan().qp.iterations,
      (int)fw.stage2_output().qp.status, fw.stage2_output().qp.iterations,
      fw.supervisor().has_fault() ? loop::to_string(fw.supervisor().last_fault()) : "-");
  }
}
