// Debugging probe for the closed-loop push (not a test): a straight push at SPEED with
// CONTROLLER (0 fixed, 1 heuristic, 2 hmpc), printing one compact line per PRINT_S.
//   sim_probe SPEED CONTROLLER SECONDS [PRINT_S] [FROM_S] [GAP_M] [CURVE_R_M]
// Stage weights can be overridden from the environment (QP QZ QRP QW QV RF QY S1D S1Y S1P).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "test/sim/closed_loop.hpp"

using namespace locopush;

namespace {
void env(const char* name, double& v) {
  if (const char* s = std::getenv(name)) v = std::atof(s);
}
}  // namespace

int main(int argc, char** argv) {
  sim::ClosedLoopConfig cfg;
  const double speed = argc > 1 ? std::atof(argv[1]) : 0.3;
  const int ctl = argc > 2 ? std::atoi(argv[2]) : 2;
  const double t_end = argc > 3 ? std::atof(argv[3]) : 15.0;
  const double dt_print = argc > 4 ? std::atof(argv[4]) : 0.25;
  const double t_from = argc > 5 ? std::atof(argv[5]) : 0.0;
  const double radius = argc > 7 ? std::atof(argv[7]) : 0.0;
  cfg.firmware.controller = static_cast<loop::ControllerKind>(ctl);
  if (argc > 6) cfg.plant.initial.box_gap_m = std::atof(argv[6]);
  auto& s2 = cfg.firmware.stage2;
  auto& s1 = cfg.firmware.stage1;
  env("QRP", s2.q_roll_pitch); env("QP", s2.q_pxy); env("QW", s2.q_omega); env("QV", s2.q_vxy);
  env("RF", s2.r_force); env("QZ", s2.q_pz); env("QY", s2.q_yaw);
  env("S1D", s1.r_offset); env("S1Y", s1.q_yaw); env("S1P", s1.q_pos); env("S1L", s1.guidance_lookahead_m); env("S1F", s1.r_force); env("S1V", s1.q_vel); env("S1DD", s1.r_offset_change); env("S1G", s1.max_heading_correction_rad); env("S1R", s1.d_rate_max_mps);
  if (const char* mu = std::getenv("MU")) cfg.plant.box.mu = cfg.firmware.box.mu = std::atof(mu);
  if (const char* m = std::getenv("MASS")) cfg.plant.box.mass_kg = cfg.firmware.box.mass_kg = std::atof(m);
  cfg.firmware.supervisor.overrun_limit = 64;
  cfg.firmware.supervisor.overrun_window_ticks = 2;
  control::Waypoint w[40];
  int n = 0;
  if (std::getenv("STEPS")) {
    // speed steps every 2 s of travel at the nominal speeds
    const double v[4] = {0.1, 0.3, 0.2, 0.4};
    double x = 0.48;
    for (int i = 0; i < 4; ++i) { w[n++] = {x, 0.0, v[i]}; x += 2.0 * v[i]; }
    w[n++] = {x, 0.0, 0.0};
  } else if (std::getenv("SHARP")) {
    const double fast = speed, slow = 0.1;
    const control::Waypoint z[] = {{0.48, 0, fast}, {1.7, 0, slow}, {2.0, 0, slow}, {2.0, 0.3, fast},
                                   {2.0, 1.5, slow}, {2.0, 1.8, slow}, {2.3, 1.8, fast}, {3.5, 1.8, 0}};
    for (const auto& p : z) w[n++] = p;
  } else if (radius > 0) {
    // quarter circle turning left, starting at the box centre heading +x
    for (int i = 0; i <= 30; ++i) {
      const double a = M_PI / 2 * i / 30;
      w[n++] = {0.48 + radius * std::sin(a), radius * (1 - std::cos(a)), i < 30 ? speed : 0.0};
    }
  } else {
    w[n++] = {0.48, 0.0, speed};
    w[n++] = {6.48, 0.0, 0.0};
  }
  if (cfg.path.set(w, n) != control::PathStatus::Ok) { std::printf("bad path\n"); return 1; }
  sim::ClosedLoop loop(cfg);
  if (loop.config_error()) { std::printf("config: %s\n", loop.config_error()); return 1; }
  std::printf("   t mode      trunk(x y z)        tyaw  box(x y yaw)          lat_ref lat_act  hd_d   fN   plan(fc d)  ref(x y yaw)       s1 s2\n");
  double sum_along = 0, sum_lat = 0, sum_yaw = 0, max_err = 0;
  long n_push = 0;
  auto accumulate = [&]() {
    const auto& fw = loop.firmware();
    if (fw.mode() != loop::Mode::Push) return;
    const auto& t = loop.plant().truth();
    const control::PathPoint pp = cfg.path.at(fw.reference_arc_length());
    const double ex = t.box.x_m - pp.x_m, ey = t.box.y_m - pp.y_m;
    const double c = std::cos(pp.heading_rad), sn = std::sin(pp.heading_rad);
    const double along = c * ex + sn * ey, lat = -sn * ex + c * ey;
    double eyaw = t.box.yaw_rad - pp.heading_rad;
    eyaw = std::atan2(std::sin(eyaw), std::cos(eyaw));
    sum_along += along * along; sum_lat += lat * lat; sum_yaw += eyaw * eyaw;
    max_err = std::max(max_err, std::hypot(ex, ey));
    ++n_push;
  };
  for (double tp = dt_print; tp <= t_end + 1e-9; tp += dt_print) {
    while (loop.now_us() < static_cast<hal::TimeUs>(tp * 1e6 + 0.5)) { loop.tick(); accumulate(); }
    if (tp < t_from) continue;
    const auto& t = loop.plant().truth();
    const auto& fw = loop.firmware();
    const Eigen::Matrix3d R = t.trunk.orientation.toRotationMatrix();
    const double tyaw = std::atan2(R(1, 0), R(0, 0));
    const auto& rr = fw.stage2_output().reference[0];
    const double c = std::cos(t.box.yaw_rad), sn = std::sin(t.box.yaw_rad);
    const double rx = rr(3) - t.box.x_m, ry = rr(4) - t.box.y_m;
    const double ax = t.trunk.position_w.x() - t.box.x_m, ay = t.trunk.position_w.y() - t.box.y_m;
    const auto& lr = fw.reference_arc_length();
    const control::PathPoint pp = cfg.path.at(lr);
    std::printf("%5.2f %-9s (%6.3f %6.3f %5.3f) %6.3f (%6.3f %6.3f %6.3f) %6.3f %6.3f %6.3f %5.1f (%5.1f %6.3f) (%6.3f %6.3f %6.3f) %d/%d %d/%d %s\n",
                tp, loop::to_string(fw.mode()), t.trunk.position_w.x(), t.trunk.position_w.y(),
                t.trunk.position_w.z(), tyaw, t.box.x_m, t.box.y_m, t.box.yaw_rad,
                -sn * rx + c * ry, -sn * ax + c * ay, t.head.d_m, t.head.normal_force_N,
                fw.contact_plan().f_c_N[0], fw.contact_plan().d_m[0], pp.x_m, pp.y_m, pp.heading_rad,
                (int)fw.contact_plan().qp.status, fw.contact_plan().qp.iterations,
                (int)fw.stage2_output().qp.status, fw.stage2_output().qp.iterations,
                fw.supervisor().has_fault() ? loop::to_string(fw.supervisor().last_fault()) : "-");
    if (std::getenv("RP"))
      std::printf("      rp true (%.3f %.3f) est (%.3f %.3f)\n", std::atan2(R(2, 1), R(2, 2)),
                  std::asin(-R(2, 0)), fw.robot_estimate().rpy_rad.x(), fw.robot_estimate().rpy_rad.y());
    if (std::getenv("FF")) {
      const auto& o2 = fw.stage2_output();
      std::printf("      pred pitch k1 %.3f kN %.3f |", o2.predicted[1](1), o2.predicted[10](1));
      Eigen::Vector3d tau_cmd = Eigen::Vector3d::Zero(), tau_act = Eigen::Vector3d::Zero();
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d r = t.feet[i].position_w - t.trunk.position_w;
        tau_cmd += r.cross(o2.grf_world_N[0][i]);
        tau_act += r.cross(t.feet[i].force_w);
        std::printf(" f%d cmd(%.0f %.0f %.0f) act(%.0f %.0f %.0f)", i, o2.grf_world_N[0][i].x(),
                    o2.grf_world_N[0][i].y(), o2.grf_world_N[0][i].z(), t.feet[i].force_w.x(),
                    t.feet[i].force_w.y(), t.feet[i].force_w.z());
      }
      std::printf(" | tau_y cmd %.2f act %.2f\n", tau_cmd.y(), tau_act.y());
    }
  }
  if (n_push > 0)
    std::printf("push %.2f s: rms along %.3f lat %.3f m, rms yaw %.2f deg, max %.3f m; box at (%.3f %.3f)\n",
                n_push * 1e-3, std::sqrt(sum_along / n_push), std::sqrt(sum_lat / n_push),
                std::sqrt(sum_yaw / n_push) * 57.2958, max_err, loop.plant().truth().box.x_m,
                loop.plant().truth().box.y_m);
}
