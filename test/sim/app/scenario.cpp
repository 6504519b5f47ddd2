#include "test/sim/app/scenario.hpp"

#include "alloc_counter.hpp"
#include "test/sim/app/sim_files.hpp"
#ifdef LOCOPUSH_HAVE_MUJOCO
#include "test/sim/mujoco/mujoco_plant.hpp"
#endif

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

namespace locopush::app {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

double wrap_angle(double a) { return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi)); }

// The plant's head geometry (sim::HeadParams defaults): the head sphere's centre ahead of the
// trunk and its radius.
double head_reach_m() {
  const sim::HeadParams h;
  return h.offset_body_m.x() + h.radius_m;
}

}  // namespace

const char* to_string(Scenario s) {
  switch (s) {
    case Scenario::Straight: return "straight";
    case Scenario::SpeedSteps: return "speed_steps";
    case Scenario::QuarterCircle: return "quarter_circle";
    case Scenario::Obstacles: return "obstacles";
    case Scenario::Custom: return "custom";
  }
  return "unknown";
}

bool scenario_from_string(const std::string& name, Scenario& out) {
  for (Scenario s : {Scenario::Straight, Scenario::SpeedSteps, Scenario::QuarterCircle,
                     Scenario::Obstacles, Scenario::Custom}) {
    if (name == to_string(s)) {
      out = s;
      return true;
    }
  }
  return false;
}

const char* controller_name(loop::ControllerKind c) {
  switch (c) {
    case loop::ControllerKind::FixedContact: return "fixed";
    case loop::ControllerKind::Heuristic: return "heuristic";
    case loop::ControllerKind::Hmpc: return "hmpc";
  }
  return "unknown";
}

bool controller_from_string(const std::string& name, loop::ControllerKind& out) {
  for (loop::ControllerKind c : {loop::ControllerKind::FixedContact, loop::ControllerKind::Heuristic,
                                 loop::ControllerKind::Hmpc}) {
    if (name == controller_name(c)) {
      out = c;
      return true;
    }
  }
  return false;
}

double box_start_ahead_m(double box_depth_m, double box_gap_m) {
  return head_reach_m() + box_gap_m + 0.5 * box_depth_m;
}

ScenarioDef make_scenario(Scenario s, double x0) {
  ScenarioDef d;
  switch (s) {
    case Scenario::Straight:
      // S1: 3 m straight ahead at 0.3 m/s (10 s of pushing).
      d.path = {{x0, 0.0, 0.3}, {x0 + 3.0, 0.0, 0.0}};
      d.duration_s = 18.0;
      break;
    case Scenario::SpeedSteps: {
      // S2: the set point steps every 2 s of reference time: 0.1, 0.3, 0.2, 0.4 m/s; each
      // segment is 2 s long at its own speed.
      const double v[4] = {0.1, 0.3, 0.2, 0.4};
      double x = x0;
      for (double vi : v) {
        d.path.push_back({x, 0.0, vi});
        x += 2.0 * vi;
      }
      d.path.push_back({x, 0.0, 0.0});
      d.duration_s = 16.0;
      break;
    }
    case Scenario::QuarterCircle: {
      // S3: a quarter circle of radius 1.5 m to the left from the start, then 0.3 m straight;
      // at 0.3 m/s. The arc is a polyline of 24 chords (each 0.098 m, 3.75 deg of turn).
      constexpr double kRadius = 1.5, kRunOut = 0.3, kSpeed = 0.3;
      constexpr int kChords = 24;
      for (int i = 0; i <= kChords; ++i) {
        const double a = 0.5 * kPi * i / kChords;
        d.path.push_back({x0 + kRadius * std::sin(a), kRadius * (1.0 - std::cos(a)), kSpeed});
      }
      d.path.push_back({x0 + kRadius, kRadius + kRunOut, 0.0});
      d.corner_blend_m = 0.05;  // half a chord: the heading turns smoothly along the arc
      d.duration_s = 20.0;
      break;
    }
    case Scenario::Obstacles: {
      // S4: a jog to the left between four obstacles: 1.5 m straight, a 60 deg left turn,
      // 1.2 m, a 60 deg right turn, 1.5 m, the corners rounded to arcs of radius 0.7 m (a
      // pushed 0.4 m box cannot follow a much tighter turn: the head's offset on the face is
      // limited to 0.14 m). 0.5 m/s on the straights, 0.1 m/s on the arcs and within 0.3 m of
      // them. Every obstacle is at least 0.36 m from the corner polyline: clear of a box that
      // follows the path (half width 0.2 m, 0.28 m to a corner), in the way of one that does not.
      const double c60 = 0.5, s60 = std::sqrt(3.0) / 2.0;
      const double p[4][2] = {{x0, 0.0},
                              {x0 + 1.5, 0.0},
                              {x0 + 1.5 + 1.2 * c60, 1.2 * s60},
                              {x0 + 3.0 + 1.2 * c60, 1.2 * s60}};
      constexpr double kFast = 0.5, kTurn = 0.1, kZone = 0.3, kRadius = 0.7;
      constexpr int kArcChords = 12;
      // The middle straight between the two arcs is only run fast if there is room to speed
      // up and slow down again on it.
      const double tangent60 = kRadius * std::tan(kPi / 6.0);
      const bool middle_fast = 1.2 - 2.0 * tangent60 > 2.0 * kZone;
      d.path.push_back({p[0][0], p[0][1], kFast});
      for (int c = 1; c <= 2; ++c) {
        const double inx = p[c][0] - p[c - 1][0], iny = p[c][1] - p[c - 1][1];
        const double outx = p[c + 1][0] - p[c][0], outy = p[c + 1][1] - p[c][1];
        const double lin = std::hypot(inx, iny), lout = std::hypot(outx, outy);
        const double h_in = std::atan2(iny, inx);
        double turn = std::atan2(outy, outx) - h_in;
        turn = std::atan2(std::sin(turn), std::cos(turn));
        const double tangent = kRadius * std::tan(0.5 * std::abs(turn));  // corner to arc ends
        const double ax = p[c][0] - inx / lin * tangent, ay = p[c][1] - iny / lin * tangent;
        // Slow down kZone before the arc, unless the straight before it is all slow already.
        if (c == 1 || middle_fast) d.path.push_back({ax - inx / lin * kZone, ay - iny / lin * kZone, kTurn});
        const double side = turn > 0.0 ? 1.0 : -1.0;  // left turn: centre on the left
        const double cx = ax - side * std::sin(h_in) * kRadius, cy = ay + side * std::cos(h_in) * kRadius;
        for (int i = 0; i <= kArcChords; ++i) {
          const double h = h_in + turn * i / kArcChords;
          d.path.push_back({cx + side * std::sin(h) * kRadius, cy - side * std::cos(h) * kRadius, kTurn});
        }
        const double bx = p[c][0] + outx / lout * tangent, by = p[c][1] + outy / lout * tangent;
        if (c == 2 || middle_fast) d.path.push_back({bx + outx / lout * kZone, by + outy / lout * kZone, kFast});
      }
      d.path.push_back({p[3][0], p[3][1], 0.0});
      const double y2 = p[2][1];
      d.obstacles = {
          {x0 + 2.0, -0.55, 0.3, 0.2},      // ahead of the first corner: a box that runs straight on
          {x0 + 0.9, 0.75, 0.4, 0.25},      // inside the first turn
          {x0 + 2.2, y2 + 0.61, 0.3, 0.2},  // ahead of the second corner
          {x0 + 3.0, 0.3, 0.4, 0.25},       // inside the second turn
      };
      d.corner_blend_m = 0.05;  // the arcs' chords are 0.06 m
      d.duration_s = 40.0;
      break;
    }
    case Scenario::Custom:
      break;
  }
  return d;
}

// ---- metrics -------------------------------------------------------------------------------------

double distance_to_polyline(const std::vector<control::Waypoint>& path, double x, double y) {
  if (path.empty()) return 0.0;
  double best = std::hypot(x - path[0].x_m, y - path[0].y_m);
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double ax = path[i].x_m, ay = path[i].y_m;
    const double dx = path[i + 1].x_m - ax, dy = path[i + 1].y_m - ay;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0.0 ? ((x - ax) * dx + (y - ay) * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, std::hypot(ax + t * dx - x, ay + t * dy - y));
  }
  return best;
}

void nearest_on_polyline(const std::vector<control::Waypoint>& path, double x, double y, double& nx, double& ny) {
  nx = x;
  ny = y;
  if (path.empty()) return;
  nx = path[0].x_m;
  ny = path[0].y_m;
  double best = std::hypot(x - nx, y - ny);
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double ax = path[i].x_m, ay = path[i].y_m;
    const double dx = path[i + 1].x_m - ax, dy = path[i + 1].y_m - ay;
    const double len2 = dx * dx + dy * dy;
    const double t = len2 > 0.0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
    const double d = std::hypot(ax + t * dx - x, ay + t * dy - y);
    if (d < best) {
      best = d;
      nx = ax + t * dx;
      ny = ay + t * dy;
    }
  }
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

SolveStats solve_stats(const std::vector<TickSample>& samples, bool stage1) {
  SolveStats st;
  std::vector<double> us;
  for (const TickSample& s : samples) {
    const std::uint8_t status = stage1 ? s.row.stage1_status : s.row.stage2_status;
    if (status == 255) continue;
    const double t = stage1 ? s.row.stage1_us : s.row.stage2_us;
    us.push_back(t);
    st.max_us = std::max(st.max_us, t);
    st.max_iterations = std::max<int>(st.max_iterations, stage1 ? s.row.stage1_iterations : s.row.stage2_iterations);
  }
  st.count = static_cast<int>(us.size());
  st.median_us = median(std::move(us));
  return st;
}

double t_of(const TickSample& s) { return static_cast<double>(s.row.t_us) * 1e-6; }

}  // namespace

Metrics compute_metrics(const std::vector<TickSample>& samples, const MetricsInput& in) {
  Metrics m;
  m.stage1 = solve_stats(samples, true);
  m.stage2 = solve_stats(samples, false);
  {
    std::vector<double> ages;
    for (const TickSample& s : samples) {
      if (s.row.mode == static_cast<std::uint8_t>(loop::Mode::Push) && s.row.plan_age_ms >= 0.0f) {
        ages.push_back(s.row.plan_age_ms);
        m.plan_age_max_ms = std::max(m.plan_age_max_ms, static_cast<double>(s.row.plan_age_ms));
      }
      if (s.row.mode == static_cast<std::uint8_t>(loop::Mode::Push) && std::isfinite(s.row.box_tilt)) {
        m.max_box_tilt_deg = std::max(m.max_box_tilt_deg, static_cast<double>(s.row.box_tilt) * kRadToDeg);
      }
    }
    if (!ages.empty()) m.plan_age_median_ms = median(std::move(ages));
  }
  if (samples.empty() || in.path.empty()) return m;
  const double tick_s = samples.size() > 1 ? t_of(samples[1]) - t_of(samples[0]) : 1e-3;
  m.simulated_s = t_of(samples.back()) - t_of(samples.front()) + tick_s;
  const control::Waypoint& end = in.path.back();
  const std::size_t n = samples.size();

  // Events over the whole run.
  std::size_t push_start = n, arrival = n;
  for (std::size_t i = 0; i < n; ++i) {
    const TickSample& s = samples[i];
    if (s.row.mode == static_cast<std::uint8_t>(loop::Mode::Push)) {
      m.push_time_s += tick_s;
      if (push_start == n) push_start = i;
    }
    if (arrival == n && std::hypot(s.truth.box_x_m - end.x_m, s.truth.box_y_m - end.y_m) <= in.success_tol_m) {
      arrival = i;
    }
    if (s.truth.collision && m.collision_s < 0.0) m.collision_s = t_of(s);
    if (s.truth.fell && m.fell_s < 0.0) m.fell_s = t_of(s);
  }
  m.collision = m.collision_s >= 0.0;
  m.fell = m.fell_s >= 0.0;
  m.arrived = arrival < n;
  if (m.arrived) m.arrival_s = t_of(samples[arrival]);
  m.final_dist_m = std::hypot(samples.back().truth.box_x_m - end.x_m, samples.back().truth.box_y_m - end.y_m);
  if (push_start == n) return m;  // never pushed: no errors to measure, contact not kept

  // The push window: from the first Push tick to arrival (or the end of the run).
  const std::size_t w_end = m.arrived && arrival > push_start ? arrival : n - 1;
  m.push_start_s = t_of(samples[push_start]);
  m.push_end_s = t_of(samples[w_end]);
  double sum_pos2 = 0.0, sum_xt2 = 0.0, sum_yaw2 = 0.0, sum_pos_raw2 = 0.0, sum_xt_raw2 = 0.0;
  bool touched = false;
  double gap_s = 0.0;
  for (std::size_t i = push_start; i <= w_end; ++i) {
    const TickSample& s = samples[i];
    const TruthSample& t = s.truth;
    const double pos = std::hypot(t.box_x_m - s.row.ref_x, t.box_y_m - s.row.ref_y);
    const double xt_raw = distance_to_polyline(in.path, t.box_x_m, t.box_y_m);
    double xt = xt_raw;
    if (in.reference != nullptr) {
      const control::PathPoint on = in.reference->at(in.reference->project(t.box_x_m, t.box_y_m));
      xt = std::hypot(t.box_x_m - on.x_m, t.box_y_m - on.y_m);
    }
    double rx = 0.0, ry = 0.0;
    nearest_on_polyline(in.path, s.row.ref_x, s.row.ref_y, rx, ry);
    const double pos_raw = std::hypot(t.box_x_m - rx, t.box_y_m - ry);
    const double yaw = std::fabs(wrap_angle(t.box_yaw_rad - s.row.ref_yaw)) * kRadToDeg;
    sum_pos2 += pos * pos;
    sum_xt2 += xt * xt;
    sum_pos_raw2 += pos_raw * pos_raw;
    sum_xt_raw2 += xt_raw * xt_raw;
    m.max_pos_err_raw_m = std::max(m.max_pos_err_raw_m, pos_raw);
    m.max_cross_track_raw_m = std::max(m.max_cross_track_raw_m, xt_raw);
    sum_yaw2 += yaw * yaw;
    m.max_pos_err_m = std::max(m.max_pos_err_m, pos);
    m.max_cross_track_m = std::max(m.max_cross_track_m, xt);
    m.max_heading_err_deg = std::max(m.max_heading_err_deg, yaw);

    if (t.head_active) {
      touched = true;
      if (t.head_face != static_cast<std::uint8_t>(sim::BoxFace::Rear) ||
          std::fabs(t.head_d_m) > 0.5 * in.box_width_m) {
        ++m.off_face_ticks;
      }
      if (gap_s > in.max_contact_gap_s) ++m.contact_breaks;
      gap_s = 0.0;
    } else if (touched) {
      gap_s += tick_s;
      m.max_contact_gap_s = std::max(m.max_contact_gap_s, gap_s);
    }
  }
  if (gap_s > in.max_contact_gap_s) ++m.contact_breaks;
  const double count = static_cast<double>(w_end - push_start + 1);
  m.rms_pos_err_m = std::sqrt(sum_pos2 / count);
  m.rms_cross_track_m = std::sqrt(sum_xt2 / count);
  m.rms_pos_err_raw_m = std::sqrt(sum_pos_raw2 / count);
  m.rms_cross_track_raw_m = std::sqrt(sum_xt_raw2 / count);
  m.rms_heading_err_deg = std::sqrt(sum_yaw2 / count);
  m.contact_kept = touched && m.off_face_ticks == 0 && m.contact_breaks == 0;
  m.contact_regained = touched && gap_s <= in.max_contact_gap_s;

  // Speed steps: every change of the reference's set point while pushing (the first one from
  // rest at the push's start), except a change to 0 (the end of the path).
  const int half_window = std::max(0, static_cast<int>(std::lround(0.5 * in.speed_window_s / tick_s)));
  std::vector<double> speed(n, 0.0);
  {
    std::vector<double> raw(n + 1, 0.0);  // prefix sums of the box's true speed
    for (std::size_t i = 0; i < n; ++i) {
      raw[i + 1] = raw[i] + std::hypot(samples[i].truth.box_vx_mps, samples[i].truth.box_vy_mps);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t a = i >= static_cast<std::size_t>(half_window) ? i - half_window : 0;
      const std::size_t b = std::min(n - 1, i + half_window);
      speed[i] = (raw[b + 1] - raw[a]) / static_cast<double>(b - a + 1);
    }
  }
  double set_point = 0.0;
  std::vector<std::size_t> step_at;
  for (std::size_t i = push_start; i <= w_end; ++i) {
    const double v = samples[i].row.ref_speed;
    if (std::fabs(v - set_point) > 1e-6 && v > 1e-6) {
      m.speed_steps.push_back({t_of(samples[i]), set_point, v, -1.0});
      step_at.push_back(i);
    }
    set_point = v;
  }
  for (std::size_t k = 0; k < step_at.size(); ++k) {
    const std::size_t until = k + 1 < step_at.size() ? step_at[k + 1] : w_end + 1;
    for (std::size_t i = step_at[k]; i < until; ++i) {
      if (std::fabs(speed[i] - m.speed_steps[k].to_mps) <= in.speed_tol_mps) {
        // Counted in ticks: a difference of two times would let a fused multiply-add (aarch64)
        // make a step settled at its own tick come out a rounding error below zero, "never".
        m.speed_steps[k].settle_s = static_cast<double>(i - step_at[k]) * tick_s;
        break;
      }
    }
  }
  m.steps_all_settled = !m.speed_steps.empty();
  for (const SpeedStep& st : m.speed_steps) {
    if (st.settle_s < 0.0) m.steps_all_settled = false;
    m.max_settle_s = std::max(m.max_settle_s, st.settle_s);
  }
  if (!m.steps_all_settled) m.max_settle_s = -1.0;

  // A break in contact (the box yanked away, a recovery) is no failure once contact is regained.
  m.success = m.arrived && !m.fell && !m.collision && m.contact_regained;
  return m;
}

// ---- the box and the path -------------------------------------------------------------------------

control::PushLimitParams sim_push_limits() {
  const loop::FirmwareConfig f;
  control::PushLimitParams p = control::push_limit_params(f.robot, f.stage2, f.stage1, f.planner.reference_accel_mps2);
  p.head_mu = sim::HeadParams{}.mu;  // the plant's head: the A1's low-friction head
  return p;
}

control::BoxParams sim_box(const RunSpec& spec) {
  control::BoxParams b;
  b.mass_kg = spec.told_box_mass_kg();
  b.depth_m = spec.box_depth_m;
  b.width_m = spec.box_width_m;
  b.mu = spec.told_box_mu();
  b.height_m = spec.box_height_m;
  b.head_radius_m = sim::HeadParams{}.radius_m;
  return b;
}

namespace {

// The option a refusal is about.
const char* box_option(control::PushCheck c) {
  switch (c) {
    case control::PushCheck::TooHeavyForPush:
    case control::PushCheck::TooHeavyForFeet: return "--box-mass";
    case control::PushCheck::TooLow:
    case control::PushCheck::TooTall: return "--box-height";
    case control::PushCheck::TipsUnderPush: return "--mu";
    default: return "--box-size";
  }
}

std::string figure(double v, const char* unit) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.3g%s%s", v, unit[0] != '\0' ? " " : "", unit);
  return b;
}

// "FILE:LINE: " for a Custom path's waypoint, "scenario NAME, waypoint I: " otherwise.
std::string waypoint_where(const RunSpec& spec, const std::string& name, int index) {
  if (index >= 0 && static_cast<std::size_t>(index) < spec.path_lines.size() && !spec.path_label.empty()) {
    return spec.path_label + ":" + std::to_string(spec.path_lines[static_cast<std::size_t>(index)]) + ": ";
  }
  if (index >= 0) return name + ", waypoint " + std::to_string(index + 1) + ": ";
  return name + ": ";
}

}  // namespace

bool check_box(const RunSpec& spec, std::string& error) {
  const control::PushCheckResult c = control::check_pushable(sim_box(spec), sim_push_limits());
  if (c.ok()) return true;
  error = std::string(box_option(c.status)) + ": the A1 cannot push this box: " + c.reason;
  if (c.status != control::PushCheck::BadBox) {
    error += " (" + figure(c.value, c.unit) + ", limit " + figure(c.limit, c.unit) + ")";
  }
  return false;
}

// ---- the run ----------------------------------------------------------------------------------------

RunResult run(const RunSpec& spec) {
  RunResult r;
  auto fail = [&r](const std::string& why) {
    r.ok = false;
    r.error = why;
    return r;
  };
  if (!(spec.box_mass_kg > 0.0 && std::isfinite(spec.box_mass_kg))) return fail("box mass must be > 0");
  if (!(spec.box_depth_m > 0.0 && spec.box_width_m > 0.0 && std::isfinite(spec.box_depth_m) &&
        std::isfinite(spec.box_width_m))) {
    return fail("box size must be > 0");
  }
  if (!(spec.box_mu >= 0.0 && std::isfinite(spec.box_mu))) return fail("mu must be >= 0");
  if (!(spec.told_box_mass_kg() > 0.0 && std::isfinite(spec.told_box_mass_kg()) && std::isfinite(spec.told_box_mu()))) {
    return fail("assumed box mass must be > 0 and assumed mu >= 0");
  }
  if (!(spec.duration_s >= 0.0 && spec.duration_s <= 3600.0)) return fail("duration must be in [0, 3600] s");
  if (!(spec.mocap_latency_ms >= 0.0 && spec.mocap_latency_ms <= 1000.0)) {
    return fail("mocap latency must be in [0, 1000] ms");
  }
  if (!(spec.mocap_noise_m >= 0.0 && spec.mocap_noise_m <= 1.0)) return fail("mocap noise must be in [0, 1] m");
  if (!(spec.imu_gyro_noise_radps >= 0.0 && spec.imu_accel_noise_mps2 >= 0.0)) {
    return fail("IMU noise must be >= 0");
  }
  if (!(spec.box_gap_m >= 0.0 && spec.box_gap_m <= 2.0)) return fail("box gap must be in [0, 2] m");
  if (!(spec.mpc_dt_s >= 0.003 && spec.mpc_dt_s <= 0.1)) return fail("MPC step must be in [3, 100] ms");
  if (spec.yank_at_s >= 0.0 && !(spec.yank_at_s <= 3600.0 && std::fabs(spec.yank_dx_m) <= 5.0 &&
                                 std::fabs(spec.yank_dy_m) <= 5.0 && std::fabs(spec.yank_deg) <= 180.0)) {
    return fail("yank must be within 3600 s, 5 m and 180 deg");
  }

  // Path and obstacles.
  const double ahead = box_start_ahead_m(spec.box_depth_m, spec.box_gap_m);
  double blend = 0.1;
  double duration = spec.duration_s;
  if (spec.scenario == Scenario::Custom) {
    r.path = spec.path;
    r.scenario_name = spec.path_label.empty() ? "custom" : spec.path_label;
    if (spec.obstacles_set) r.obstacles = spec.obstacles;
    if (duration <= 0.0) {
      // Long enough to push the whole path at its speeds, plus start-up and slack.
      double t = 0.0;
      for (std::size_t i = 0; i + 1 < r.path.size(); ++i) {
        const double len = std::hypot(r.path[i + 1].x_m - r.path[i].x_m, r.path[i + 1].y_m - r.path[i].y_m);
        t += len / std::max(r.path[i].speed_mps, 0.05);
      }
      duration = std::min(3600.0, 1.5 * t + 6.0);
    }
  } else {
    const ScenarioDef d = make_scenario(spec.scenario, ahead);
    r.path = d.path;
    r.obstacles = spec.obstacles_set ? spec.obstacles : d.obstacles;
    r.scenario_name = to_string(spec.scenario);
    blend = d.corner_blend_m;
    if (duration <= 0.0) duration = d.duration_s;
  }
  if (spec.corner_blend_m >= 0.0) blend = spec.corner_blend_m;
  r.duration_s = duration;

  std::string box_error;
  if (!check_box(spec, box_error)) return fail(box_error);

  sim::ClosedLoopConfig cfg;
  if (spec.condition_path) {
    // The firmware's path conditioning, as the robot program runs it (docs/simulator.md).
    auto conditioner = std::make_unique<control::PathConditioner>();
    control::PathConditioningOptions options;
    options.corner_blend_m = blend;
    r.conditioning = conditioner->condition(r.path.data(), static_cast<int>(r.path.size()), sim_box(spec),
                                            sim_push_limits(), options, cfg.path);
    if (!r.conditioning.ok()) {
      const control::ConditioningReport& c = r.conditioning;
      std::string why = waypoint_where(spec, r.scenario_name, c.waypoint) + "path refused for this box: " + c.reason;
      if (c.value != 0.0 || c.limit != 0.0) why += " (" + figure(c.value, "") + ", limit " + figure(c.limit, "") + ")";
      return fail(why);
    }
    r.conditioned = true;
    double t = 0.0;  // time to push the conditioned path at its speeds
    for (int i = 0; i < cfg.path.size(); ++i) {
      r.reference_nodes.push_back(cfg.path.waypoint(i));
      r.reference_turns.push_back(i + 1 < cfg.path.size() ? cfg.path.segment_turn(i) : 0.0);
      if (i + 1 < cfg.path.size()) {
        t += (cfg.path.waypoint_s(i + 1) - cfg.path.waypoint_s(i)) / std::max(cfg.path.waypoint(i).speed_mps, 0.05);
      }
    }
    if (spec.scenario == Scenario::Custom && spec.duration_s <= 0.0) {
      duration = std::min(3600.0, 1.5 * t + 6.0);
      r.duration_s = duration;
    }
  } else {
    const control::PathStatus ps = cfg.path.set(r.path.data(), static_cast<int>(r.path.size()), blend);
    if (ps != control::PathStatus::Ok) return fail(std::string("bad path: ") + control::to_string(ps));
  }
  const double yaw0 = std::atan2(r.path[1].y_m - r.path[0].y_m, r.path[1].x_m - r.path[0].x_m);
  cfg.plant.initial.x_m = r.path[0].x_m - ahead * std::cos(yaw0);
  cfg.plant.initial.y_m = r.path[0].y_m - ahead * std::sin(yaw0);
  cfg.plant.initial.yaw_rad = yaw0;
  cfg.plant.initial.box_gap_m = spec.box_gap_m;

  cfg.plant.box.mass_kg = spec.box_mass_kg;
  cfg.plant.box.depth_a_m = spec.box_depth_m;
  cfg.plant.box.width_b_m = spec.box_width_m;
  cfg.plant.box.mu = spec.box_mu;
  cfg.plant.box.height_m = spec.box_height_m;
  cfg.firmware.box.height_m = spec.box_height_m;
  cfg.firmware.box.mass_kg = spec.told_box_mass_kg();
  cfg.firmware.box.depth_m = spec.box_depth_m;
  cfg.firmware.box.width_m = spec.box_width_m;
  cfg.firmware.box.mu = spec.told_box_mu();
  cfg.firmware.box.head_radius_m = cfg.plant.head.radius_m;
  if (!(cfg.firmware.box.d_max_m() > 0.0)) return fail("box too narrow for the head to push it");
  cfg.firmware.controller = spec.controller;
  cfg.firmware.box_estimation = spec.box_estimation;
  cfg.firmware.mpc_dt_s = spec.mpc_dt_s;

  cfg.plant.obstacles = r.obstacles;
  cfg.plant.mocap.latency_us = static_cast<hal::TimeUs>(std::lround(spec.mocap_latency_ms * 1000.0));
  cfg.plant.mocap.position_noise_std_m = spec.mocap_noise_m;
  cfg.plant.imu.gyro_noise_std_radps = spec.imu_gyro_noise_radps;
  cfg.plant.imu.accel_noise_std_mps2 = spec.imu_accel_noise_mps2;
  cfg.plant.noise_seed = spec.seed;
  if (!spec.overrun_hold) {
    // As the closed-loop tests do: 64 overruns within one tick can never happen.
    cfg.firmware.supervisor.overrun_limit = 64;
    cfg.firmware.supervisor.overrun_window_ticks = 1;
  }
  if (spec.plant == "mujoco") {
#ifdef LOCOPUSH_HAVE_MUJOCO
    sim::MujocoSettings mujoco;
    mujoco.model_file = spec.model_file;
    cfg.make_plant = sim::mujoco_plant_factory(mujoco);
    // The firmware's force balance is told the robot this plant simulates: a1.xml's A1, legs
    // of 1.9 kg with the URDF's joint friction (a --model file of other masses is not told).
    cfg.firmware.box_learning.balance = loop::BalanceModel::a1();
    // And its centre of mass: a1.xml's trunk carries its 6 kg 4.1 mm to the left.
    cfg.firmware.robot.com_offset_body_m = control::RobotParams::a1_com_offset();
#else
    return fail("this build has no MuJoCo plant (libmujoco-dev was not found when it was configured)");
#endif
  } else if (spec.plant != "srbd") {
    return fail("unknown plant '" + spec.plant + "'");
  }
  r.plant = spec.plant;
  if (spec.adjust) spec.adjust(cfg);

  std::unique_ptr<sim::ClosedLoop> loop;
  try {
    loop = std::make_unique<sim::ClosedLoop>(cfg);
  } catch (const std::exception& e) {
    return fail(std::string("simulation setup: ") + e.what());
  }
  if (loop->config_error() != nullptr) return fail(std::string("simulation setup: ") + loop->config_error());

  const hal::TimeUs end_us = static_cast<hal::TimeUs>(std::llround(duration * 1e6));
  const std::size_t ticks = static_cast<std::size_t>(end_us / static_cast<hal::TimeUs>(loop::kTickUs)) + 2;
  r.samples.reserve(ticks + 64);
  loop::LogRow row;
  const sim::PlantTruth& truth = loop->plant().truth();
  auto& firmware = loop->firmware();
  const std::size_t capacity = r.samples.capacity();
  const hal::TimeUs yank_us =
      spec.yank_at_s >= 0.0 ? static_cast<hal::TimeUs>(std::llround(spec.yank_at_s * 1e6)) : hal::TimeUs{-1};
  r.head_offset_x_m = cfg.plant.head.offset_body_m.x();
  r.head_radius_m = cfg.plant.head.radius_m;

  // ---- the tick loop: no heap from here to the end of the window ----
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t allocations = 0;
  {
    testing::HeapWindow window;
    while (loop->now_us() < end_us) {
      if (yank_us >= 0 && r.yank_done_s < 0.0 && loop->now_us() >= yank_us) {
        sim::BoxState b = truth.box;
        b.x_m += spec.yank_dx_m;
        b.y_m += spec.yank_dy_m;
        b.yaw_rad = wrap_angle(b.yaw_rad + spec.yank_deg / kRadToDeg);
        loop->plant().place_box(b);
        r.yank_done_s = static_cast<double>(loop->now_us()) * 1e-6;
      }
      loop->tick();
      while (firmware.log().pop(row)) {
        if (r.samples.size() == capacity) continue;  // never grows inside the window
        TickSample s;
        s.row = row;
        TruthSample& t = s.truth;
        t.box_x_m = truth.box.x_m;
        t.box_y_m = truth.box.y_m;
        t.box_yaw_rad = truth.box.yaw_rad;
        t.box_vx_mps = truth.box.vx_mps;
        t.box_vy_mps = truth.box.vy_mps;
        t.trunk_x_m = truth.trunk.position_w.x();
        t.trunk_y_m = truth.trunk.position_w.y();
        t.trunk_z_m = truth.trunk.position_w.z();
        const Eigen::Matrix3d R = truth.trunk.orientation.toRotationMatrix();
        t.trunk_yaw_rad = std::atan2(R(1, 0), R(0, 0));
        t.trunk_tilt_rad = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
        t.head_active = truth.head.active;
        t.head_face = static_cast<std::uint8_t>(truth.head.face);
        t.head_d_m = truth.head.d_m;
        t.head_force_N = truth.head.normal_force_N;
        t.collision = truth.collision;
        t.fell = truth.fell;
        r.samples.push_back(s);
      }
      ++r.mode_ticks[static_cast<int>(firmware.mode())];
    }
    allocations = window.counts().allocations();
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // ---- end of the window ----

  MetricsInput in;
  in.path = r.path;
  in.reference = r.conditioned ? &cfg.path : nullptr;
  in.box_width_m = spec.box_width_m;
  in.success_tol_m = spec.success_tol_m;
  r.metrics = compute_metrics(r.samples, in);
  r.metrics.wall_s = wall_s;
  r.metrics.realtime_factor = wall_s > 0.0 ? static_cast<double>(loop->now_us()) * 1e-6 / wall_s : 0.0;
  r.metrics.heap_allocs_after_init = testing::heap_counter_is_live() ? static_cast<long>(allocations) : -1;
  r.counters = firmware.counters();
  r.recoveries = firmware.supervisor().recoveries();
  r.stalls = firmware.supervisor().fault_count(loop::Fault::Stall);
  r.contact_losses = firmware.supervisor().fault_count(loop::Fault::ContactLost);
  r.unsafe_pushes = firmware.supervisor().fault_count(loop::Fault::PushUnsafe);
  r.box_tips = firmware.supervisor().fault_count(loop::Fault::BoxTips);
  r.push_lowered = firmware.supervisor().push_lowered();
  r.final_trunk_height_m = firmware.stage2_mpc().stand_height_m();
  r.log_dropped = firmware.log().dropped();
  r.invalid_command_ticks = loop->invalid_command_ticks();
  r.box_estimate = firmware.box_learning().estimate();
  r.box_estimate_counters = firmware.box_learning().counters();
  r.ok = true;
  return r;
}

bool spec_from_settings(const SimOptions& o, RunSpec& spec, std::string& error) {
  spec = RunSpec{};
  if (!scenario_from_string(o.scenario, spec.scenario)) {
    error = "unknown scenario '" + o.scenario + "'";
    return false;
  }
  if (!controller_from_string(o.controller, spec.controller)) {
    error = "unknown controller '" + o.controller + "'";
    return false;
  }
  spec.plant = o.plant;
  spec.model_file = o.model_file;
  spec.box_mass_kg = o.box_mass_kg;
  spec.box_depth_m = o.box_depth_m;
  spec.box_width_m = o.box_width_m;
  spec.box_mu = o.box_mu;
  spec.box_height_m = o.box_height_m;
  spec.assumed_box_mass_kg = o.assumed_box_mass_kg;
  spec.assumed_box_mu = o.assumed_box_mu;
  spec.box_estimation = o.box_estimation;
  spec.condition_path = !o.raw_path;
  spec.duration_s = o.duration_s;
  spec.mocap_latency_ms = o.mocap_latency_ms;
  spec.mocap_noise_m = o.mocap_noise_m;
  spec.imu_gyro_noise_radps = o.imu_gyro_noise_radps;
  spec.imu_accel_noise_mps2 = o.imu_accel_noise_mps2;
  spec.seed = o.seed;
  spec.box_gap_m = o.box_gap_m;
  spec.corner_blend_m = o.corner_blend_m;
  spec.success_tol_m = o.success_tol_m;
  spec.mpc_dt_s = o.mpc_dt_ms * 1e-3;
  spec.overrun_hold = o.overrun_hold;
  spec.yank_at_s = o.yank_at_s;
  spec.yank_dx_m = o.yank_dx_m;
  spec.yank_dy_m = o.yank_dy_m;
  spec.yank_deg = o.yank_deg;
  std::string text;
  if (spec.scenario == Scenario::Custom) {
    if (o.path_file.empty()) {
      error = "a custom scenario needs --path FILE";
      return false;
    }
    if (!read_text_file(o.path_file, text, error)) return false;
    if (spec.condition_path) {
      if (!parse_path_text(text, o.path_file, spec.path, spec.path_lines, error)) return false;
    } else if (!parse_path_text(text, o.path_file, spec.path, error)) {
      return false;
    }
    spec.path_label = o.path_file;
  }
  if (!o.obstacles_file.empty()) {
    if (!read_text_file(o.obstacles_file, text, error)) return false;
    if (!parse_obstacles_csv(text, o.obstacles_file, spec.obstacles, error)) return false;
    spec.obstacles_set = true;
  }
  return check_box(spec, error);
}

// ---- files ----------------------------------------------------------------------------------------------

namespace {

// Numbers for JSON: finite with enough digits, else null.
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof(b), "\\u%04x", c);
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

const char* yes(bool b) { return b ? "true" : "false"; }

std::string solve_json(const SolveStats& s) {
  if (s.count == 0) return "{\"median\": null, \"max\": null, \"count\": 0, \"max_iterations\": 0}";
  return "{\"median\": " + num(s.median_us) + ", \"max\": " + num(s.max_us) +
         ", \"count\": " + std::to_string(s.count) + ", \"max_iterations\": " + std::to_string(s.max_iterations) + "}";
}

// A time that may be "never" (-1).
std::string when(double t) { return t < 0.0 ? "null" : num(t); }

// One row of log.csv, built in a buffer with std::to_chars and written at once. It gives the
// text fprintf's "%.Ng" and "%.3f" give (the standard defines to_chars with a precision as
// printf's conversion; NaN and infinities included), at a fraction of its cost: fprintf took
// 1.88 G instructions for S3's 20,000 rows, 44 % of what the run itself took (docs/loop.md).
class CsvRow {
 public:
  /// v as "%.<digits>g", then a comma.
  void general(double v, int digits) {
    put(std::to_chars(end_, limit(), v, std::chars_format::general, digits));
  }
  /// v as "%.<digits>f", then a comma (for the time column: seconds, a few digits).
  void fixed(double v, int digits) { put(std::to_chars(end_, limit(), v, std::chars_format::fixed, digits)); }
  void integer(long long v) { put(std::to_chars(end_, limit(), v)); }
  void text(const char* t) {
    const std::size_t n = std::strlen(t);
    if (n < static_cast<std::size_t>(limit() - end_)) {
      std::memcpy(end_, t, n);
      put({end_ + n, std::errc{}});
    } else {
      put({end_, std::errc::value_too_large});
    }
  }
  /// Replaces the last comma with the line's end and writes the row; false when the row did not
  /// fit its buffer (a truncated row is not written) or the write failed.
  bool write(std::FILE* f) {
    if (end_ > buf_) end_[-1] = '\n';
    const std::size_t n = static_cast<std::size_t>(end_ - buf_);
    const bool fits = !overflow_;
    end_ = buf_;
    overflow_ = false;
    return fits && std::fwrite(buf_, 1, n, f) == n;
  }

 private:
  char* limit() { return buf_ + sizeof(buf_) - 1; }  // one byte kept for the comma
  void put(std::to_chars_result r) {
    if (r.ec != std::errc{}) {
      overflow_ = true;
      return;
    }
    end_ = r.ptr;
    *end_++ = ',';
  }
  char buf_[2048];
  char* end_ = buf_;
  bool overflow_ = false;
};

}  // namespace

bool write_log_csv(const std::string& file, const RunResult& r) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f,
               "t_s,mode,fault,contacts,head_on_face,face,"
               "robot_x,robot_y,robot_z,robot_roll,robot_pitch,robot_yaw,robot_vx,robot_vy,robot_vz,"
               "robot_ref_x,robot_ref_y,robot_ref_z,"
               "box_x,box_y,box_yaw,box_vx,box_vy,box_yaw_rate,"
               "ref_x,ref_y,ref_yaw,ref_speed,f_c,d,");
  static const char* legs[4] = {"fr", "fl", "rr", "rl"};
  for (const char* l : legs) std::fprintf(f, "grf_%s_x,grf_%s_y,grf_%s_z,", l, l, l);
  std::fprintf(f,
               "stage1_status,stage1_iter,stage1_us,stage2_status,stage2_iter,stage2_us,plan_age_ms,"
               "est_box_mass,est_box_mu,est_box_conf,push_fx,push_fy,box_tilt,"
               "true_box_x,true_box_y,true_box_yaw,true_box_vx,true_box_vy,"
               "true_trunk_x,true_trunk_y,true_trunk_z,true_trunk_yaw,true_tilt,"
               "head_active,head_face,head_d,head_force,collision,fell\n");
  CsvRow row;
  bool written = true;
  for (const TickSample& s : r.samples) {
    const loop::LogRow& w = s.row;
    const TruthSample& t = s.truth;
    row.fixed(static_cast<double>(w.t_us) * 1e-6, 3);
    row.text(loop::to_string(static_cast<loop::Mode>(w.mode)));
    row.text(w.has_fault ? loop::to_string(static_cast<loop::Fault>(w.fault)) : "");
    row.integer(w.contacts);
    row.integer(w.head_on_face);
    row.integer(w.face);
    for (float v : w.robot_p) row.general(v, 5);
    for (float v : w.robot_rpy) row.general(v, 5);
    for (float v : w.robot_v) row.general(v, 5);
    for (float v : w.robot_ref_p) row.general(v, 5);
    const float box[6] = {w.box_x, w.box_y, w.box_yaw, w.box_vx, w.box_vy, w.box_yaw_rate};
    for (float v : box) row.general(v, 5);
    const float ref[6] = {w.ref_x, w.ref_y, w.ref_yaw, w.ref_speed, w.f_c, w.d};
    for (float v : ref) row.general(v, 5);
    for (float v : w.grf) row.general(v, 4);
    auto status = [&row](std::uint8_t st) {
      if (st == 255) {
        row.text("");
      } else {
        row.integer(st);
      }
    };
    status(w.stage1_status);
    row.integer(w.stage1_iterations);
    row.general(w.stage1_us, 4);
    status(w.stage2_status);
    row.integer(w.stage2_iterations);
    row.general(w.stage2_us, 4);
    row.general(w.plan_age_ms, 4);
    row.general(w.est_box_mass, 4);
    row.general(w.est_box_mu, 4);
    row.general(w.est_box_confidence, 3);
    row.general(w.push_force[0], 4);
    row.general(w.push_force[1], 4);
    row.general(w.box_tilt, 4);
    for (double v : {t.box_x_m, t.box_y_m, t.box_yaw_rad, t.box_vx_mps, t.box_vy_mps, t.trunk_x_m, t.trunk_y_m,
                     t.trunk_z_m, t.trunk_yaw_rad}) {
      row.general(v, 5);
    }
    row.general(t.trunk_tilt_rad, 4);
    row.integer(t.head_active ? 1 : 0);
    row.integer(t.head_face);
    row.general(t.head_d_m, 5);
    row.general(t.head_force_N, 4);
    row.integer(t.collision ? 1 : 0);
    row.integer(t.fell ? 1 : 0);
    written = row.write(f) && written;
  }
  return std::fclose(f) == 0 && written;
}

bool write_metrics_json(const std::string& file, const RunSpec& spec, const RunResult& r) {
  const Metrics& m = r.metrics;
  std::string j = "{\n";
  auto key = [&j](const char* k, const std::string& v) { j += std::string("  \"") + k + "\": " + v + ",\n"; };
  key("scenario", json_string(r.scenario_name));
  key("controller", json_string(controller_name(spec.controller)));
  key("plant", json_string(spec.plant));
  if (spec.plant == "mujoco") key("model", json_string(spec.model_file.empty() ? "(built-in A1)" : spec.model_file));
  key("box", "{\"mass_kg\": " + num(spec.box_mass_kg) + ", \"depth_m\": " + num(spec.box_depth_m) +
                 ", \"width_m\": " + num(spec.box_width_m) + ", \"mu\": " + num(spec.box_mu) +
                 ", \"height_m\": " + num(spec.box_height_m) + "}");
  key("assumed_box", "{\"mass_kg\": " + num(spec.told_box_mass_kg()) + ", \"mu\": " + num(spec.told_box_mu()) + "}");
  {
    // The online estimate at the end of the run, and its error to the true box.
    const estimation::BoxParamsEstimate& e = r.box_estimate;
    const estimation::BoxParamsCounters& c = r.box_estimate_counters;
    key("box_estimation", yes(spec.box_estimation));
    key("box_estimate", "{\"mass_kg\": " + num(e.mass_kg) + ", \"mu\": " + num(e.mu) +
                            ", \"mass_sigma_kg\": " + num(e.mass_sigma_kg) + ", \"mu_sigma\": " + num(e.mu_sigma) +
                            ", \"confidence\": " + num(e.confidence) + ", \"converged\": " + yes(e.converged) +
                            ", \"updates\": " + std::to_string(c.updates) +
                            ", \"no_excitation\": " + std::to_string(c.no_excitation) +
                            ", \"mass_err_pct\": " + num(100.0 * (e.mass_kg - spec.box_mass_kg) / spec.box_mass_kg) +
                            ", \"mu_err_pct\": " +
                            (spec.box_mu > 0.0 ? num(100.0 * (e.mu - spec.box_mu) / spec.box_mu) : std::string("null")) + "}");
  }
  {
    // The path conditioning: the box's turning radii and what was done to the path.
    const control::ConditioningReport& c = r.conditioning;
    key("path_conditioned", yes(r.conditioned));
    key("min_turn_radius_m", r.conditioned ? num(c.min_turn_radius_m) : "null");
    key("turn_radius_m", r.conditioned ? num(c.preferred_radius_m) : "null");
    key("hard_min_turn_radius_m", r.conditioned ? num(c.hard_min_radius_m) : "null");
    key("smallest_arc_radius_m", r.conditioned && c.rounded_corners > 0 ? num(c.smallest_radius_m) : "null");
    key("rounded_corners", std::to_string(r.conditioned ? c.rounded_corners : 0));
    key("tight_corners", std::to_string(r.conditioned ? c.tight_corners : 0));
    key("removed_waypoints", std::to_string(r.conditioned ? c.removed_waypoints : 0));
    key("max_corner_deg", r.conditioned ? num(c.max_turn_deg) : "null");
    key("slowed_arcs", std::to_string(r.conditioned ? c.slowed_arcs : 0));
    key("arc_speed_limit_mps", r.conditioned && c.slowed_arcs > 0 ? num(c.lowest_arc_speed_mps) : "null");
    std::string ref = "[";
    for (std::size_t i = 0; i < r.reference_nodes.size(); ++i) {
      const control::Waypoint& w = r.reference_nodes[i];
      ref += std::string(i ? ", " : "") + "[" + num(w.x_m) + ", " + num(w.y_m) + ", " + num(w.speed_mps) + ", " +
             num(r.reference_turns[i]) + "]";
    }
    key("reference_path", ref + "]");
  }
  key("duration_s", num(r.duration_s));
  key("mocap_latency_ms", num(spec.mocap_latency_ms));
  key("mocap_noise_m", num(spec.mocap_noise_m));
  key("mpc_dt_s", num(spec.mpc_dt_s));
  key("seed", std::to_string(spec.seed));
  key("yank", spec.yank_at_s < 0.0 ? std::string("null")
                                   : "{\"at_s\": " + num(spec.yank_at_s) + ", \"dx_m\": " + num(spec.yank_dx_m) +
                                         ", \"dy_m\": " + num(spec.yank_dy_m) + ", \"deg\": " + num(spec.yank_deg) +
                                         ", \"done_s\": " + when(r.yank_done_s) + "}");
  key("head", "{\"offset_x_m\": " + num(r.head_offset_x_m) + ", \"radius_m\": " + num(r.head_radius_m) + "}");
  key("success", yes(m.success));
  key("arrived", yes(m.arrived));
  key("arrival_s", when(m.arrival_s));
  key("push_start_s", when(m.push_start_s));
  key("push_end_s", when(m.push_end_s));
  key("push_time_s", num(m.push_time_s));
  key("rms_pos_err_m", num(m.rms_pos_err_m));
  key("max_pos_err_m", num(m.max_pos_err_m));
  key("rms_cross_track_m", num(m.rms_cross_track_m));
  key("max_cross_track_m", num(m.max_cross_track_m));
  key("rms_pos_err_raw_m", num(m.rms_pos_err_raw_m));
  key("max_pos_err_raw_m", num(m.max_pos_err_raw_m));
  key("rms_cross_track_raw_m", num(m.rms_cross_track_raw_m));
  key("max_cross_track_raw_m", num(m.max_cross_track_raw_m));
  key("rms_heading_err_deg", num(m.rms_heading_err_deg));
  key("max_heading_err_deg", num(m.max_heading_err_deg));
  key("final_dist_m", num(m.final_dist_m));
  key("contact_kept", yes(m.contact_kept));
  key("contact_regained", yes(m.contact_regained));
  key("off_face_ticks", std::to_string(m.off_face_ticks));
  key("max_contact_gap_s", num(m.max_contact_gap_s));
  key("contact_breaks", std::to_string(m.contact_breaks));
  key("collision", yes(m.collision));
  key("collision_s", when(m.collision_s));
  key("fell", yes(m.fell));
  key("fell_s", when(m.fell_s));
  std::string steps = "[";
  for (std::size_t i = 0; i < m.speed_steps.size(); ++i) {
    const SpeedStep& s = m.speed_steps[i];
    steps += std::string(i ? ", " : "") + "{\"t_s\": " + num(s.t_s) + ", \"from_mps\": " + num(s.from_mps) +
             ", \"to_mps\": " + num(s.to_mps) + ", \"settle_s\": " + when(s.settle_s) + "}";
  }
  key("speed_steps", steps + "]");
  key("max_settle_s", when(m.max_settle_s));
  key("steps_all_settled", yes(m.steps_all_settled));
  key("simulated_s", num(m.simulated_s));
  key("wall_s", num(m.wall_s));
  key("realtime_factor", num(m.realtime_factor));
  key("heap_allocs_after_init", m.heap_allocs_after_init < 0 ? "null" : std::to_string(m.heap_allocs_after_init));
  key("stage1_solve_us", solve_json(m.stage1));
  key("stage2_solve_us", solve_json(m.stage2));
  key("max_box_tilt_deg", num(m.max_box_tilt_deg));
  key("plan_age_ms", m.plan_age_median_ms < 0.0 ? std::string("{\"median\": null, \"max\": null}")
                                                : "{\"median\": " + num(m.plan_age_median_ms) +
                                                      ", \"max\": " + num(m.plan_age_max_ms) + "}");
  const loop::FirmwareCounters& c = r.counters;
  key("recoveries", std::to_string(r.recoveries));
  key("stalls", std::to_string(r.stalls));
  key("face_changes", std::to_string(c.face_changes));
  key("contact_losses", std::to_string(r.contact_losses));
  key("unsafe_pushes", std::to_string(r.unsafe_pushes));
  key("box_tips", std::to_string(r.box_tips));
  key("push_lowered", r.push_lowered ? "true" : "false");
  key("trunk_height_end_m", num(r.final_trunk_height_m));
  key("counters", "{\"stage1_solves\": " + std::to_string(c.stage1_solves) +
                      ", \"stage2_solves\": " + std::to_string(c.stage2_solves) +
                      ", \"stage1_failures\": " + std::to_string(c.stage1_failures) +
                      ", \"stage2_failures\": " + std::to_string(c.stage2_failures) +
                      ", \"plan_fallbacks\": " + std::to_string(c.plan_fallbacks) +
                      ", \"imu_rejected\": " + std::to_string(c.imu_rejected) +
                      ", \"mocap_rejected\": " + std::to_string(c.mocap_rejected) +
                      ", \"nonfinite_outputs\": " + std::to_string(c.nonfinite_outputs) +
                      ", \"log_dropped\": " + std::to_string(r.log_dropped) +
                      ", \"invalid_command_ticks\": " + std::to_string(r.invalid_command_ticks) + "}");
  std::string modes = "{";
  for (int i = 0; i < loop::kModeCount; ++i) {
    modes += std::string(i ? ", " : "") + json_string(loop::to_string(static_cast<loop::Mode>(i))) + ": " +
             num(r.mode_ticks[i] * 1e-3);
  }
  key("mode_time_s", modes + "}");
  std::string obstacles = "[";
  for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
    const sim::Obstacle& o = r.obstacles[i];
    obstacles += std::string(i ? ", " : "") + "[" + num(o.cx_m) + ", " + num(o.cy_m) + ", " + num(o.half_x_m) +
                 ", " + num(o.half_y_m) + "]";
  }
  key("obstacles", obstacles + "]");
  std::string path = "[";
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    const control::Waypoint& w = r.path[i];
    path += std::string(i ? ", " : "") + "[" + num(w.x_m) + ", " + num(w.y_m) + ", " + num(w.speed_mps) + "]";
  }
  j += "  \"path\": " + path + "]\n}\n";
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(j.data(), 1, j.size(), f) == j.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace locopush::app
