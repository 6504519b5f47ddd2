// mujoco_diag: one scenario on the MuJoCo plant with its settings changed, for finding out why
// the two plants disagree (docs/plant.md, "Why the plants differ"). Prints one line of metrics.
//   mujoco_diag SCENARIO CONTROLLER MU [--upright] [--ellipsoid] [--pads N] [--head-tc S] [--foot-tc S]
//               [--box-tc S] [--pyramidal] [--impratio R] [--noslip N] [--step-us U]
//               [--box-height M] [--head-mu MU] [--srbd] [--model FILE] [--log FILE.csv]
//               [--no-yaw-friction] [--no-box-estimation] [--box-mass KG]
//               [--assumed-box-mass KG] [--assumed-mu MU]
// --no-yaw-friction: stage 1 without the ground's friction torque on the turning box (the
// model before issue #11's fix); --no-box-estimation: stage 1 with the box as told.
// --srbd runs the SRBD plant instead (same scenario, for the side-by-side line).
#include "test/sim/app/scenario.hpp"
#include "test/sim/mujoco/mujoco_plant.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace locopush;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: mujoco_diag SCENARIO CONTROLLER MU [options] (see the source)\n");
    return 2;
  }
  app::RunSpec spec;
  if (!app::scenario_from_string(argv[1], spec.scenario) || !app::controller_from_string(argv[2], spec.controller)) {
    std::fprintf(stderr, "mujoco_diag: unknown scenario or controller\n");
    return 2;
  }
  spec.box_mu = std::atof(argv[3]);
  sim::MujocoSettings s;
  bool srbd = false, yaw_friction = true;
  std::string out;
  double box_height = -1.0, head_mu = -1.0;
  for (int i = 4; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::atof(argv[++i]) : 0.0; };
    if (a == "--upright") s.box_upright = true;
    else if (a == "--ellipsoid") s.box_ellipsoid = true;
    else if (a == "--pads") s.box_pads_per_side = static_cast<int>(next());
    else if (a == "--edge-gap") s.box_edge_gap_m = next();
    else if (a == "--head-tc") s.head_timeconst_s = next();
    else if (a == "--foot-tc") s.foot_timeconst_s = next();
    else if (a == "--box-tc") s.box_timeconst_s = next();
    else if (a == "--pyramidal") s.elliptic_cone = false;
    else if (a == "--impratio") s.impratio = next();
    else if (a == "--noslip") s.noslip_iterations = static_cast<int>(next());
    else if (a == "--step-us") s.step_us = static_cast<hal::TimeUs>(next());
    else if (a == "--box-height") box_height = next();
    else if (a == "--head-mu") head_mu = next();
    else if (a == "--srbd") srbd = true;
    else if (a == "--no-yaw-friction") yaw_friction = false;
    else if (a == "--no-box-estimation") spec.box_estimation = false;
    else if (a == "--box-mass") spec.box_mass_kg = next();
    else if (a == "--box-depth") spec.box_depth_m = next();
    else if (a == "--duration") spec.duration_s = next();
    else if (a == "--assumed-box-mass") spec.assumed_box_mass_kg = next();
    else if (a == "--assumed-mu") spec.assumed_box_mu = next();
    else if (a == "--model" && i + 1 < argc) s.model_file = argv[++i];
    else if (a == "--log" && i + 1 < argc) out = argv[++i];
    else {
      std::fprintf(stderr, "mujoco_diag: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  spec.plant = srbd ? "srbd" : "mujoco";
  spec.adjust = [&](sim::ClosedLoopConfig& c) {
    if (box_height > 0.0) c.plant.box.height_m = box_height;
    if (head_mu >= 0.0) c.plant.head.mu = head_mu;
    if (!srbd) c.make_plant = sim::mujoco_plant_factory(s);
    c.firmware.stage1.yaw_friction = yaw_friction;
  };
  const app::RunResult r = app::run(spec);
  if (!r.ok) {
    std::fprintf(stderr, "mujoco_diag: %s\n", r.error.c_str());
    return 2;
  }
  if (!out.empty() && !app::write_log_csv(out, r)) std::fprintf(stderr, "mujoco_diag: cannot write %s\n", out.c_str());
  const app::Metrics& m = r.metrics;
  std::printf("%s %s mu %.2f %s: success %d rms %.1f cm max %.1f cm heading %.2f deg final %.1f cm contact %d "
              "breaks %d fell %d collision %d settle %.2f rtf %.1f\n",
              argv[1], argv[2], spec.box_mu, srbd ? "srbd" : "mujoco", m.success, 100 * m.rms_pos_err_m,
              100 * m.max_pos_err_m, m.rms_heading_err_deg, 100 * m.final_dist_m, m.contact_kept, m.contact_breaks,
              m.fell, m.collision, m.max_settle_s, m.realtime_factor);
  return 0;
}
