#include "test/sim/app/sweep.hpp"

#include "test/sim/app/app_paths.hpp"
#include "test/sim/app/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace locopush::app::sweep {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// ---- a generator that gives the same numbers everywhere (std::*_distribution may not) ----

struct Rng {
  std::uint64_t state;
  std::uint64_t next() {  // splitmix64
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double u01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * u01(); }
};

// v rounded to a multiple of `step` (a power of ten), as the double nearest to that decimal
// (700 / 1000, not 700 * 0.001, which is 0.7000000000000001).
double round_to(double v, double step) {
  const double per = std::round(1.0 / step);
  const double r = std::round(v * per) / per;
  return r == 0.0 ? 0.0 : r;  // no "-0.000"
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

std::string run_name(int index, int runs) {
  const std::size_t width = std::max<std::size_t>(4, std::to_string(std::max(runs - 1, 0)).size());
  const std::string n = std::to_string(index);
  return std::string(n.size() < width ? width - n.size() : 0, '0') + n;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof(b), "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

bool write_file(const std::string& file, const std::string& text, std::string& error) {
  std::ofstream f(file, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) {
    error = file + ": cannot write the file";
    return false;
  }
  return true;
}

double seg_len(const control::Waypoint& a, const control::Waypoint& b) {
  return std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
}

// The formats in which each sampled value is carried (command line, plan, tables).
const char* kF1 = "%.1f";
const char* kF2 = "%.2f";
const char* kF3 = "%.3f";
const char* kF4 = "%.4f";

}  // namespace

// ---- sampling --------------------------------------------------------------------------------------

RunSample sample_run(const Settings& s, int index) {
  // One stream per run, from the sweep's seed and the run's index: adding runs or changing one
  // run's kind leaves the others as they were. Every value is drawn in every run, in this order.
  Rng rng{s.seed * 0xD1B54A32D192ED03ull ^ (static_cast<std::uint64_t>(index) + 1) * 0x9E3779B97F4A7C15ull};
  rng.next();
  RunSample r;
  r.index = index;
  const bool scenario = rng.u01() < s.scenario_share;
  const int which = std::min(3, static_cast<int>(rng.u01() * 4.0));
  const int segments = 3 + std::min(2, static_cast<int>(rng.u01() * 3.0));
  double len[5], speed[5], turn[5];
  for (int k = 0; k < 5; ++k) {
    len[k] = round_to(rng.uniform(0.6, 1.2), 0.001);
    speed[k] = round_to(rng.uniform(0.15, 0.3), 0.001);
    turn[k] = round_to(rng.uniform(-s.max_corner_deg, s.max_corner_deg), 0.1);
  }
  r.box_mass_kg = round_to(rng.uniform(2.0, 8.0), 0.01);
  r.box_depth_m = round_to(rng.uniform(0.3, 0.6), 0.001);
  r.box_width_m = round_to(rng.uniform(0.3, 0.6), 0.001);
  r.mu = round_to(rng.uniform(0.2, 0.7), 0.001);
  r.mocap_latency_ms = round_to(rng.uniform(5.0, 25.0), 0.1);
  r.mocap_noise_m = round_to(rng.uniform(0.0, 0.003), 0.0001);
  r.sensor_seed = 1 + rng.next() % 1000000000ull;
  const bool yank = rng.u01() < s.yank_share;
  const double yank_frac = rng.uniform(0.3, 0.7);
  const double yank_lateral = rng.uniform(-0.3, 0.3);
  const double yank_extra = rng.uniform(0.05, 0.25);
  const double yank_turn = round_to(rng.uniform(-90.0, 90.0), 0.1);

  double default_s = 0.0;
  if (scenario) {
    const Scenario sc = kBuiltinScenarios[which];
    const ScenarioDef d = make_scenario(sc, box_start_ahead_m(r.box_depth_m, 0.0));
    r.kind = to_string(sc);
    r.path = d.path;
    default_s = d.duration_s;
  } else {
    r.kind = "random";
    double x = 0.0, y = 0.0, heading = 0.0;
    r.path.push_back({0.0, 0.0, speed[0]});
    for (int k = 0; k < segments; ++k) {
      if (k > 0) {
        heading += turn[k - 1] * kDeg;
        r.corners_deg.push_back(turn[k - 1]);
      }
      x += len[k] * std::cos(heading);
      y += len[k] * std::sin(heading);
      r.path.push_back({round_to(x, 0.001), round_to(y, 0.001), k + 1 < segments ? speed[k + 1] : 0.0});
    }
    r.path_file = "runs/" + run_name(index, s.runs) + "/path.csv";
  }
  for (std::size_t i = 0; i + 1 < r.path.size(); ++i) {
    const double l = seg_len(r.path[i], r.path[i + 1]);
    r.path_length_m += l;
    r.push_time_s += l / std::max(r.path[i].speed_mps, 0.05);
    if (i > 0) {
      const double h0 = std::atan2(r.path[i].y_m - r.path[i - 1].y_m, r.path[i].x_m - r.path[i - 1].x_m);
      const double h1 = std::atan2(r.path[i + 1].y_m - r.path[i].y_m, r.path[i + 1].x_m - r.path[i].x_m);
      const double t = std::remainder(h1 - h0, 2.0 * kPi);
      r.max_corner_deg = std::max(r.max_corner_deg, std::fabs(t) / kDeg);
    }
  }
  r.path_length_m = round_to(r.path_length_m, 0.001);
  r.push_time_s = round_to(r.push_time_s, 0.01);
  r.max_corner_deg = round_to(r.max_corner_deg, 0.1);
  if (!scenario) default_s = std::min(3600.0, 1.5 * r.push_time_s + 6.0);  // locopush_sim's own

  r.duration_s = s.duration_s > 0.0 ? s.duration_s : 0.0;
  if (yank) {
    // Mid-push (the push starts about 2 s in), moved forward along the path far enough that the
    // turned box clears the head (its rear extent after a turn by theta grows by
    // a/2 (|cos| - 1) + b/2 |sin|), plus a sideways shift; the time to recover is added.
    r.yank = true;
    r.yank_deg = yank_turn;
    // Within the run's time when --duration cuts it short.
    const double window = s.duration_s > 0.0 ? std::min(r.push_time_s, std::max(0.0, s.duration_s - 2.0)) : r.push_time_s;
    const double t_ref = yank_frac * window;
    r.yank_at_s = round_to(2.0 + t_ref, 0.01);
    double left = t_ref, heading = 0.0;
    for (std::size_t i = 0; i + 1 < r.path.size(); ++i) {
      heading = std::atan2(r.path[i + 1].y_m - r.path[i].y_m, r.path[i + 1].x_m - r.path[i].x_m);
      left -= seg_len(r.path[i], r.path[i + 1]) / std::max(r.path[i].speed_mps, 0.05);
      if (left <= 0.0) break;
    }
    const double th = yank_turn * kDeg;
    const double back = 0.5 * r.box_depth_m * (std::fabs(std::cos(th)) - 1.0) + 0.5 * r.box_width_m * std::fabs(std::sin(th));
    const double forward = std::max(0.0, back) + yank_extra;
    r.yank_dx_m = round_to(std::cos(heading) * forward - std::sin(heading) * yank_lateral, 0.001);
    r.yank_dy_m = round_to(std::sin(heading) * forward + std::cos(heading) * yank_lateral, 0.001);
    if (r.duration_s <= 0.0) r.duration_s = round_to(default_s + 10.0, 0.1);
  }
  r.expected_s = r.duration_s > 0.0 ? r.duration_s : default_s;
  return r;
}

Plan make_plan(const Settings& s) {
  Plan p;
  p.settings = s;
  for (int i = 0; i < s.runs; ++i) {
    const RunSample r = sample_run(s, i);
    for (const std::string& c : s.controllers) {
      Job j;
      j.run = i;
      j.controller = c;
      j.out_dir = "runs/" + run_name(i, s.runs) + "/" + c;
      std::vector<std::string>& a = j.argv;
      a = {s.sim};
      if (r.kind == "random") {
        a.insert(a.end(), {"--path", r.path_file});
      } else {
        a.insert(a.end(), {"--scenario", r.kind});
      }
      const bool noest = c == "hmpc-noest";
      a.insert(a.end(), {"--controller", noest ? std::string("hmpc") : c, "--box-mass", fmt(kF2, r.box_mass_kg), "--box-size",
                         fmt(kF3, r.box_depth_m) + "x" + fmt(kF3, r.box_width_m), "--mu", fmt(kF3, r.mu),
                         "--mocap-latency-ms", fmt(kF1, r.mocap_latency_ms), "--mocap-noise-m",
                         fmt(kF4, r.mocap_noise_m), "--seed", std::to_string(r.sensor_seed), "--success-tol",
                         fmt("%g", s.success_tol_m)});
      if (r.duration_s > 0.0) a.insert(a.end(), {"--duration", fmt("%g", r.duration_s)});
      if (r.yank) {
        a.insert(a.end(), {"--yank-at", fmt(kF2, r.yank_at_s), "--yank-dx", fmt(kF3, r.yank_dx_m), "--yank-dy",
                           fmt(kF3, r.yank_dy_m), "--yank-deg", fmt(kF1, r.yank_deg)});
      }
      if (noest) a.insert(a.end(), {"--box-estimation", "off"});
      if (s.assumed_box_mass_kg >= 0.0) a.insert(a.end(), {"--assumed-box-mass", fmt("%g", s.assumed_box_mass_kg)});
      if (s.assumed_mu >= 0.0) a.insert(a.end(), {"--assumed-mu", fmt("%g", s.assumed_mu)});
      if (!s.plant.empty()) a.insert(a.end(), {"--plant", s.plant});
      a.insert(a.end(), {"--quiet", "--out", j.out_dir});
      p.jobs.push_back(j);
    }
    p.runs.push_back(r);
  }
  return p;
}

std::string shell_join(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) {
    if (!out.empty()) out += ' ';
    const bool safe = !a.empty() && a.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                         "0123456789_./:=,+-@%") == std::string::npos;
    if (safe) {
      out += a;
      continue;
    }
    out += '\'';
    for (char c : a) {
      if (c == '\'') {
        out += "'\\''";
      } else {
        out += c;
      }
    }
    out += '\'';
  }
  return out;
}

std::string sweep_command(const Settings& s) {
  std::string c = "locopush_sweep --runs " + std::to_string(s.runs) + " --seed " + std::to_string(s.seed) +
                  " --controllers ";
  for (std::size_t i = 0; i < s.controllers.size(); ++i) c += (i ? "," : "") + s.controllers[i];
  c += " --max-corner-deg " + fmt("%g", s.max_corner_deg) + " --scenario-share " + fmt("%g", s.scenario_share) +
       " --yank-share " + fmt("%g", s.yank_share) + " --success-tol " + fmt("%g", s.success_tol_m);
  if (s.duration_s > 0.0) c += " --duration " + fmt("%g", s.duration_s);
  if (s.assumed_box_mass_kg >= 0.0) c += " --assumed-box-mass " + fmt("%g", s.assumed_box_mass_kg);
  if (s.assumed_mu >= 0.0) c += " --assumed-mu " + fmt("%g", s.assumed_mu);
  if (!s.plant.empty()) c += " --plant " + s.plant;
  return c;
}

bool is_sweep_controller(const std::string& name) {
  return name == "fixed" || name == "heuristic" || name == "hmpc" || name == "hmpc-noest";
}

// ---- the plan on disk ----------------------------------------------------------------------------------

namespace {

std::string num_list(const std::vector<double>& v, const char* f) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt(f, v[i]);
  return out + "]";
}

std::string path_csv(const RunSample& r) {
  std::string t = "# locopush_sweep run " + std::to_string(r.index) + ": " + std::to_string(r.path.size() - 1) +
                  " segments, corners " + num_list(r.corners_deg, kF1) + " deg\nx_m,y_m,speed_mps\n";
  for (const control::Waypoint& w : r.path) t += fmt(kF3, w.x_m) + "," + fmt(kF3, w.y_m) + "," + fmt(kF3, w.speed_mps) + "\n";
  return t;
}

}  // namespace

bool write_plan(const Plan& plan, const std::string& dir, std::string& error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir + "/runs", ec);
  if (ec) {
    error = dir + "/runs: cannot create the folder";
    return false;
  }
  const Settings& s = plan.settings;
  std::string j = "{\n  \"format\": \"locopush_sweep plan 1\",\n  \"settings\": {\"runs\": " + std::to_string(s.runs) +
                  ", \"seed\": " + std::to_string(s.seed) + ", \"controllers\": [";
  for (std::size_t i = 0; i < s.controllers.size(); ++i) j += (i ? ", " : "") + json_string(s.controllers[i]);
  j += "], \"max_corner_deg\": " + fmt("%g", s.max_corner_deg) + ", \"scenario_share\": " + fmt("%g", s.scenario_share) +
       ", \"yank_share\": " + fmt("%g", s.yank_share) + ", \"duration_s\": " + fmt("%g", s.duration_s) +
       ", \"success_tol_m\": " + fmt("%g", s.success_tol_m) + ", \"plant\": " + json_string(s.plant) +
       ", \"assumed_box_mass_kg\": " + fmt("%g", s.assumed_box_mass_kg) + ", \"assumed_mu\": " + fmt("%g", s.assumed_mu) +
       ", \"sim\": " + json_string(s.sim) + "},\n  \"sweep_command\": " + json_string(sweep_command(s)) +
       ",\n  \"runs\": [\n";
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const RunSample& r = plan.runs[i];
    std::string path = "[";
    for (std::size_t k = 0; k < r.path.size(); ++k) {
      path += (k ? ", " : "") + std::string("[") + fmt(kF3, r.path[k].x_m) + ", " + fmt(kF3, r.path[k].y_m) + ", " +
              fmt(kF3, r.path[k].speed_mps) + "]";
    }
    j += "    {\"index\": " + std::to_string(r.index) + ", \"kind\": " + json_string(r.kind) +
         ", \"path_file\": " + json_string(r.path_file) + ", \"path_length_m\": " + fmt(kF3, r.path_length_m) +
         ", \"push_time_s\": " + fmt(kF2, r.push_time_s) + ", \"corners_deg\": " + num_list(r.corners_deg, kF1) +
         ", \"max_corner_deg\": " + fmt(kF1, r.max_corner_deg) + ", \"box_mass_kg\": " + fmt(kF2, r.box_mass_kg) +
         ", \"box_depth_m\": " + fmt(kF3, r.box_depth_m) + ", \"box_width_m\": " + fmt(kF3, r.box_width_m) +
         ", \"mu\": " + fmt(kF3, r.mu) + ", \"mocap_latency_ms\": " + fmt(kF1, r.mocap_latency_ms) +
         ", \"mocap_noise_m\": " + fmt(kF4, r.mocap_noise_m) + ", \"sensor_seed\": " + std::to_string(r.sensor_seed) +
         ", \"yank\": " + (r.yank ? "true" : "false") + ", \"yank_at_s\": " + fmt(kF2, r.yank_at_s) +
         ", \"yank_dx_m\": " + fmt(kF3, r.yank_dx_m) + ", \"yank_dy_m\": " + fmt(kF3, r.yank_dy_m) +
         ", \"yank_deg\": " + fmt(kF1, r.yank_deg) + ", \"duration_s\": " + fmt("%g", r.duration_s) +
         ", \"expected_s\": " + fmt(kF2, r.expected_s) + ", \"path\": " + path + "]}" +
         (i + 1 < plan.runs.size() ? "," : "") + "\n";
  }
  j += "  ],\n  \"jobs\": [\n";
  std::string commands;
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    const Job& b = plan.jobs[i];
    std::string argv = "[";
    for (std::size_t k = 0; k < b.argv.size(); ++k) argv += (k ? ", " : "") + json_string(b.argv[k]);
    j += "    {\"run\": " + std::to_string(b.run) + ", \"controller\": " + json_string(b.controller) +
         ", \"out_dir\": " + json_string(b.out_dir) + ", \"argv\": " + argv + "]}" +
         (i + 1 < plan.jobs.size() ? "," : "") + "\n";
    commands += shell_join(b.argv) + "\n";
  }
  j += "  ]\n}\n";
  for (const RunSample& r : plan.runs) {
    if (r.path_file.empty()) continue;
    fs::create_directories(fs::path(dir) / fs::path(r.path_file).parent_path(), ec);
    if (ec || !write_file(dir + "/" + r.path_file, path_csv(r), error)) {
      if (error.empty()) error = dir + "/" + r.path_file + ": cannot create its folder";
      return false;
    }
  }
  return write_file(dir + "/plan.json", j, error) && write_file(dir + "/commands.txt", commands, error);
}

bool read_plan(const std::string& dir, Plan& plan, std::string& error) {
  const std::string file = dir + "/plan.json";
  std::string text;
  Json j;
  if (!read_text_file(file, text, error)) return false;
  if (!parse_json(text, j, error)) {
    error = file + ": " + error;
    return false;
  }
  if (j["format"].string != "locopush_sweep plan 1") {
    error = file + ": not a locopush_sweep plan";
    return false;
  }
  plan = Plan{};
  const Json& s = j["settings"];
  Settings& st = plan.settings;
  st.runs = static_cast<int>(s["runs"].number);
  st.seed = static_cast<std::uint64_t>(s["seed"].number);
  st.controllers.clear();
  for (const Json& c : s["controllers"].array) st.controllers.push_back(c.string);
  st.max_corner_deg = s["max_corner_deg"].number;
  st.scenario_share = s["scenario_share"].number;
  st.yank_share = s["yank_share"].number;
  st.duration_s = s["duration_s"].number;
  st.success_tol_m = s["success_tol_m"].number;
  st.plant = s["plant"].string;
  // Plans written before the assumed box existed have neither key: the truth.
  st.assumed_box_mass_kg = s["assumed_box_mass_kg"].type == Json::Type::Number ? s["assumed_box_mass_kg"].number : -1.0;
  st.assumed_mu = s["assumed_mu"].type == Json::Type::Number ? s["assumed_mu"].number : -1.0;
  st.sim = s["sim"].string;
  for (const Json& r : j["runs"].array) {
    RunSample x;
    x.index = static_cast<int>(r["index"].number);
    x.kind = r["kind"].string;
    x.path_file = r["path_file"].string;
    x.path_length_m = r["path_length_m"].number;
    x.push_time_s = r["push_time_s"].number;
    for (const Json& c : r["corners_deg"].array) x.corners_deg.push_back(c.number);
    x.max_corner_deg = r["max_corner_deg"].number;
    x.box_mass_kg = r["box_mass_kg"].number;
    x.box_depth_m = r["box_depth_m"].number;
    x.box_width_m = r["box_width_m"].number;
    x.mu = r["mu"].number;
    x.mocap_latency_ms = r["mocap_latency_ms"].number;
    x.mocap_noise_m = r["mocap_noise_m"].number;
    x.sensor_seed = static_cast<std::uint64_t>(r["sensor_seed"].number);
    x.yank = r["yank"].b;
    x.yank_at_s = r["yank_at_s"].number;
    x.yank_dx_m = r["yank_dx_m"].number;
    x.yank_dy_m = r["yank_dy_m"].number;
    x.yank_deg = r["yank_deg"].number;
    x.duration_s = r["duration_s"].number;
    x.expected_s = r["expected_s"].number;
    for (const Json& w : r["path"].array) {
      if (w.array.size() == 3) x.path.push_back({w.array[0].number, w.array[1].number, w.array[2].number});
    }
    plan.runs.push_back(x);
  }
  for (const Json& b : j["jobs"].array) {
    Job x;
    x.run = static_cast<int>(b["run"].number);
    x.controller = b["controller"].string;
    x.out_dir = b["out_dir"].string;
    for (const Json& a : b["argv"].array) x.argv.push_back(a.string);
    if (x.run < 0 || x.run >= static_cast<int>(plan.runs.size()) || x.argv.empty() || x.out_dir.empty()) {
      error = file + ": a job without its run, command or folder";
      return false;
    }
    plan.jobs.push_back(x);
  }
  if (plan.jobs.empty()) {
    error = file + ": no jobs";
    return false;
  }
  return true;
}

// ---- outcomes -----------------------------------------------------------------------------------------

bool write_exit_json(const std::string& file, int exit_code, int signal, bool timed_out, double wall_s) {
  std::string e;
  return write_file(file,
                    "{\"exit_code\": " + std::to_string(exit_code) + ", \"signal\": " + std::to_string(signal) +
                        ", \"timed_out\": " + (timed_out ? "true" : "false") + ", \"wall_s\": " + fmt("%.3f", wall_s) +
                        "}\n",
                    e);
}

namespace {

std::string last_line(const std::string& file) {
  std::string text, e;
  if (!read_text_file(file, text, e)) return "";
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  if (last.size() > 160) last = last.substr(0, 157) + "...";
  return last;
}

bool num_of(const Json& v, double& out) {
  if (v.type != Json::Type::Number) return false;
  out = v.number;
  return true;
}

}  // namespace

Outcome job_outcome(const std::string& dir, const Plan& plan, const Job& job) {
  Outcome o;
  const std::string d = dir + "/" + job.out_dir;
  std::string text, e;
  Json x;
  if (read_text_file(d + "/exit.json", text, e) && parse_json(text, x, e)) {
    o.exit_known = true;
    o.exit_code = static_cast<int>(x["exit_code"].number);
    o.signal = static_cast<int>(x["signal"].number);
    o.timed_out = x["timed_out"].b;
    o.wall_s = x["wall_s"].number;
  }
  auto no_result = [&](const std::string& why) {
    o.category = "no_result";
    o.failure = why;
    const std::string tail = last_line(d + "/output.txt");
    if (!tail.empty()) o.failure += " (output: " + tail + ")";
    return o;
  };
  if (o.timed_out) return no_result("timed out after " + fmt("%.1f", o.wall_s) + " s");
  if (o.exit_known && o.signal != 0) return no_result("crashed (signal " + std::to_string(o.signal) + ")");
  if (o.exit_known && o.exit_code == 2) {
    const std::string tail = last_line(d + "/output.txt");
    if (tail.find("cannot push this box") != std::string::npos || tail.find("path refused") != std::string::npos) {
      o.refused = true;
      o.category = "refused";
      o.failure = "refused: " + tail;
      return o;
    }
  }
  if (o.exit_known && o.exit_code != 0) return no_result("exit code " + std::to_string(o.exit_code));
  if (!read_text_file(d + "/metrics.json", o.metrics_text, e)) {
    return no_result(o.exit_known ? "no metrics.json" : "no metrics.json (not run yet, crashed or killed)");
  }
  if (!parse_json(o.metrics_text, o.metrics, e)) return no_result("metrics.json unreadable: " + e);
  const RunSample& r = plan.runs[static_cast<std::size_t>(job.run)];
  const Json& m = o.metrics;
  // hmpc-noest runs as hmpc with the box estimate off.
  const bool noest = job.controller == "hmpc-noest";
  const bool same_controller = noest ? m["controller"].string == "hmpc" && m["box_estimation"].type == Json::Type::Bool &&
                                           !m["box_estimation"].b
                                     : m["controller"].string == job.controller;
  if (!same_controller || m["seed"].number != static_cast<double>(r.sensor_seed) ||
      std::fabs(m["box"]["mass_kg"].number - r.box_mass_kg) > 1e-6) {
    return no_result("metrics.json belongs to another plan");
  }
  o.have_metrics = true;

  // The success: arrived within the sweep's tolerance (locopush_sim ran with it), no
  // fall, no collision, contact regained after every break.
  const bool arrived = m["arrived"].b;
  const bool fell = m["fell"].b;
  const bool collision = m["collision"].b;
  const Json& regained = m["contact_regained"];
  const bool contact_ok = regained.type == Json::Type::Bool ? regained.b : m["contact_kept"].b;
  std::vector<std::string> why;
  double t = 0.0;
  if (fell) {
    why.push_back(num_of(m["fell_s"], t) ? "fell at " + fmt("%.2f", t) + " s" : "fell");
    if (o.category.empty()) o.category = "fell";
  }
  if (collision) {
    why.push_back(num_of(m["collision_s"], t) ? "collision at " + fmt("%.2f", t) + " s" : "collision");
    if (o.category.empty()) o.category = "collision";
  }
  if (!contact_ok) {
    if (m["push_start_s"].is_null()) {
      why.push_back("never pushed");
    } else {
      why.push_back("contact not regained (longest break " + fmt("%.2f", m["max_contact_gap_s"].number) + " s)");
    }
    if (o.category.empty()) o.category = "contact_lost";
  }
  if (!arrived) {
    why.push_back("did not arrive (" + fmt("%.0f", 100.0 * m["final_dist_m"].number) + " cm from the end)");
    if (o.category.empty()) o.category = "not_arrived";
  }
  o.success = why.empty();
  for (std::size_t i = 0; i < why.size(); ++i) o.failure += (i ? "; " : "") + why[i];
  return o;
}

// ---- collect ------------------------------------------------------------------------------------------

namespace {

enum class Kind { Number, String, Bool, Null };
struct Cell {
  std::string text;
  Kind kind = Kind::String;
};
Cell cnum(const std::string& t) { return {t, Kind::Number}; }
Cell cstr(const std::string& t) { return {t, Kind::String}; }
Cell cbool(bool b) { return {b ? "true" : "false", Kind::Bool}; }
Cell cnull() { return {"", Kind::Null}; }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string json_cell(const Cell& c) {
  switch (c.kind) {
    case Kind::Number: return c.text.empty() ? "null" : c.text;
    case Kind::Bool: return c.text;
    case Kind::Null: return "null";
    case Kind::String: return json_string(c.text);
  }
  return "null";
}

// metrics.json keys that repeat the run's settings (the sampled columns carry them) or are
// lists; the rest becomes columns, objects of scalars as KEY.SUBKEY.
const std::set<std::string> kSkipMetrics = {"scenario", "controller", "box", "duration_s", "mocap_latency_ms",
                                            "mocap_noise_m", "seed", "yank", "head", "path", "obstacles",
                                            "speed_steps"};
const char* kPreferredMetrics[] = {
    "arrived", "arrival_s", "final_dist_m", "rms_pos_err_m", "max_pos_err_m", "rms_cross_track_m",
    "max_cross_track_m", "rms_heading_err_deg", "max_heading_err_deg", "contact_regained", "contact_kept",
    "contact_breaks", "max_contact_gap_s", "off_face_ticks", "fell", "fell_s", "collision", "collision_s",
    "push_start_s", "push_end_s", "push_time_s", "simulated_s", "sim_success"};

Cell metric_cell(const Json& v) {
  switch (v.type) {
    case Json::Type::Number: return cnum(fmt("%.6g", v.number));
    case Json::Type::Bool: return cbool(v.b);
    case Json::Type::String: return cstr(v.string);
    default: return cnull();
  }
}

void flatten(const Json& m, std::map<std::string, Cell>& out) {
  for (const auto& [k, v] : m.object) {
    if (kSkipMetrics.count(k)) continue;
    const std::string key = k == "success" ? "sim_success" : k == "wall_s" ? "sim_wall_s" : k;
    if (v.type == Json::Type::Object) {
      for (const auto& [k2, v2] : v.object) {
        if (v2.type != Json::Type::Object && v2.type != Json::Type::Array) out[key + "." + k2] = metric_cell(v2);
      }
    } else if (v.type != Json::Type::Array) {
      out[key] = metric_cell(v);
    }
  }
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

// Wilson score interval, 95 %.
void wilson(int k, int n, double& lo, double& hi) {
  if (n == 0) {
    lo = 0.0;
    hi = 1.0;
    return;
  }
  const double z = 1.959963984540054, p = static_cast<double>(k) / n, nn = n;
  const double c = (p + z * z / (2 * nn)) / (1 + z * z / nn);
  const double h = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / (1 + z * z / nn);
  lo = std::max(0.0, c - h);
  hi = std::min(1.0, c + h);
}

struct Group {
  int n = 0, ok = 0;   ///< runs the firmware accepted, and their successes
  int refused = 0;     ///< runs refused at configuration (not in n)
  std::map<std::string, int> reasons;  // a failed job can have several
  std::vector<double> final_dist, rms_pos, cross_track, heading;
};

void add(Group& g, const Outcome& o) {
  if (o.refused) {
    ++g.refused;
    return;
  }
  ++g.n;
  if (o.success) ++g.ok;
  if (!o.have_metrics) {
    ++g.reasons["no_result"];
    return;
  }
  const Json& m = o.metrics;
  const Json& regained = m["contact_regained"];
  if (m["fell"].b) ++g.reasons["fell"];
  if (m["collision"].b) ++g.reasons["collision"];
  if (!(regained.type == Json::Type::Bool ? regained.b : m["contact_kept"].b)) ++g.reasons["contact_lost"];
  if (!m["arrived"].b) ++g.reasons["not_arrived"];
  g.final_dist.push_back(m["final_dist_m"].number);
  if (!m["push_start_s"].is_null()) {
    g.rms_pos.push_back(m["rms_pos_err_m"].number);
    g.cross_track.push_back(m["rms_cross_track_m"].number);
    g.heading.push_back(m["rms_heading_err_deg"].number);
  }
}

std::string rate_cell(const Group& g) {
  if (g.n == 0) return "-";
  return fmt("%.0f%%", 100.0 * g.ok / g.n) + " (" + std::to_string(g.ok) + "/" + std::to_string(g.n) + ")";
}

std::string pct3(const std::vector<double>& v, double scale, const char* f) {
  if (v.empty()) return "-";
  return fmt(f, scale * percentile(v, 0.5)) + " / " + fmt(f, scale * percentile(v, 0.9)) + " / " +
         fmt(f, scale * percentile(v, 1.0));
}

std::string group_json(const Group& g) {
  double lo = 0, hi = 0;
  wilson(g.ok, g.n, lo, hi);
  auto pj = [](const std::vector<double>& v) {
    if (v.empty()) return std::string("null");
    return "{\"p50\": " + fmt("%.6g", percentile(v, 0.5)) + ", \"p90\": " + fmt("%.6g", percentile(v, 0.9)) +
           ", \"max\": " + fmt("%.6g", percentile(v, 1.0)) + "}";
  };
  std::string reasons = "{";
  bool first = true;
  for (const char* r : {"not_arrived", "contact_lost", "fell", "collision", "no_result"}) {
    const auto it = g.reasons.find(r);
    reasons += std::string(first ? "" : ", ") + "\"" + r + "\": " + std::to_string(it == g.reasons.end() ? 0 : it->second);
    first = false;
  }
  return "{\"runs\": " + std::to_string(g.n) + ", \"refused\": " + std::to_string(g.refused) + ", \"successes\": " + std::to_string(g.ok) + ", \"rate\": " +
         (g.n ? fmt("%.4f", static_cast<double>(g.ok) / g.n) : std::string("null")) + ", \"rate_ci95\": [" +
         fmt("%.4f", lo) + ", " + fmt("%.4f", hi) + "], \"failures\": " + reasons + "}, \"final_dist_m\": " + pj(g.final_dist) + ", \"rms_pos_err_m\": " +
         pj(g.rms_pos) + ", \"rms_cross_track_m\": " + pj(g.cross_track) + ", \"rms_heading_err_deg\": " +
         pj(g.heading) + "}";
}

}  // namespace

control::PushCheck true_box_check(const RunSample& r) {
  control::BoxParams b;
  b.mass_kg = r.box_mass_kg;
  b.depth_m = r.box_depth_m;
  b.width_m = r.box_width_m;
  b.mu = r.mu;
  b.height_m = RunSpec{}.box_height_m;
  b.head_radius_m = sim::HeadParams{}.radius_m;
  return control::check_pushable(b, sim_push_limits()).status;
}

namespace {

// Every verdict of the check, in its enum's order: the rows of sweep.md's table.
constexpr control::PushCheck kPushChecks[] = {
    control::PushCheck::Ok,
    control::PushCheck::BadBox,
    control::PushCheck::TooNarrow,
    control::PushCheck::TooDeepToSteer,
    control::PushCheck::TooLarge,
    control::PushCheck::TooHeavyForPush,
    control::PushCheck::TooHeavyForFeet,
    control::PushCheck::TooLow,
    control::PushCheck::TooTall,
    control::PushCheck::TipsUnderPush,
};

// A binned dimension of the runs.
struct Dimension {
  std::string key, title;
  std::vector<std::string> labels;
  std::function<int(const RunSample&)> bin;  // -1: not in this table
};

int edge_bin(double v, const std::vector<double>& edges) {
  for (std::size_t i = 1; i + 1 < edges.size(); ++i) {
    if (v < edges[i]) return static_cast<int>(i - 1);
  }
  return static_cast<int>(edges.size()) - 2;
}

std::vector<std::string> edge_labels(const std::vector<double>& edges, const char* f) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
    out.push_back(fmt(f, edges[i]) + "-" + fmt(f, edges[i + 1]));
  }
  return out;
}

}  // namespace

bool collect(const std::string& dir, const CollectOptions& opt, Report& report, std::string& error) {
  Plan plan;
  if (!read_plan(dir, plan, error)) return false;
  const Settings& s = plan.settings;
  const std::string abs_dir = std::filesystem::absolute(dir).lexically_normal().string();
  std::vector<Outcome> outcomes;
  for (const Job& j : plan.jobs) outcomes.push_back(job_outcome(dir, plan, j));

  // Rows: the job, its outcome, the sampled values, then the metrics.
  std::vector<std::vector<std::pair<std::string, Cell>>> fixed;
  std::vector<std::map<std::string, Cell>> metrics(plan.jobs.size());
  std::set<std::string> metric_keys;
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    const Job& j = plan.jobs[i];
    const RunSample& r = plan.runs[static_cast<std::size_t>(j.run)];
    const Outcome& o = outcomes[i];
    std::string corners;
    for (std::size_t k = 0; k < r.corners_deg.size(); ++k) corners += (k ? ";" : "") + fmt(kF1, r.corners_deg[k]);
    std::vector<std::pair<std::string, Cell>> row = {
        {"job", cstr(run_name(j.run, s.runs) + "_" + j.controller)},
        {"run", cnum(std::to_string(j.run))},
        {"controller", cstr(j.controller)},
        {"success", cbool(o.success)},
        {"failure", cstr(o.failure)},
        {"failure_kind", cstr(o.category)},
        {"kind", cstr(r.kind)},
        {"path_file", cstr(r.path_file)},
        {"n_segments", cnum(std::to_string(r.path.size() - 1))},
        {"path_length_m", cnum(fmt(kF3, r.path_length_m))},
        {"nominal_push_s", cnum(fmt(kF2, r.push_time_s))},
        {"corners_deg", cstr(corners)},
        {"max_corner_deg", cnum(fmt(kF1, r.max_corner_deg))},
        {"box_mass_kg", cnum(fmt(kF2, r.box_mass_kg))},
        {"box_depth_m", cnum(fmt(kF3, r.box_depth_m))},
        {"box_width_m", cnum(fmt(kF3, r.box_width_m))},
        {"mu", cnum(fmt(kF3, r.mu))},
        {"true_box_check", cstr(control::to_string(true_box_check(r)))},
        {"mocap_latency_ms", cnum(fmt(kF1, r.mocap_latency_ms))},
        {"mocap_noise_m", cnum(fmt(kF4, r.mocap_noise_m))},
        {"sensor_seed", cnum(std::to_string(r.sensor_seed))},
        {"yank", cbool(r.yank)},
        {"yank_at_s", r.yank ? cnum(fmt(kF2, r.yank_at_s)) : cnull()},
        {"yank_dx_m", r.yank ? cnum(fmt(kF3, r.yank_dx_m)) : cnull()},
        {"yank_dy_m", r.yank ? cnum(fmt(kF3, r.yank_dy_m)) : cnull()},
        {"yank_deg", r.yank ? cnum(fmt(kF1, r.yank_deg)) : cnull()},
        {"duration_arg_s", r.duration_s > 0.0 ? cnum(fmt("%g", r.duration_s)) : cnull()},
        {"out_dir", cstr(j.out_dir)},
        {"exit_code", o.exit_known ? cnum(std::to_string(o.exit_code)) : cnull()},
        {"signal", o.exit_known ? cnum(std::to_string(o.signal)) : cnull()},
        {"timed_out", o.exit_known ? cbool(o.timed_out) : cnull()},
        {"job_wall_s", o.exit_known ? cnum(fmt("%.3f", o.wall_s)) : cnull()},
    };
    fixed.push_back(row);
    if (o.have_metrics) flatten(o.metrics, metrics[i]);
    for (const auto& kv : metrics[i]) metric_keys.insert(kv.first);
  }
  std::vector<std::string> metric_cols;
  for (const char* k : kPreferredMetrics) {
    if (metric_keys.count(k)) metric_cols.push_back(k);
  }
  for (const std::string& k : metric_keys) {
    if (std::find(metric_cols.begin(), metric_cols.end(), k) == metric_cols.end()) metric_cols.push_back(k);
  }

  // sweep.csv
  std::string csv;
  for (const auto& [name, cell] : fixed[0]) csv += name + ",";
  for (const std::string& k : metric_cols) csv += k + ",";
  csv += "command\n";
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    for (const auto& kv : fixed[i]) csv += csv_field(kv.second.text) + ",";
    for (const std::string& k : metric_cols) {
      const auto it = metrics[i].find(k);
      csv += (it == metrics[i].end() ? "" : csv_field(it->second.text)) + ",";
    }
    csv += csv_field(shell_join(plan.jobs[i].argv)) + "\n";
  }

  // Groups: per controller, and per bin of each dimension.
  std::map<std::string, Group> per_controller;
  std::vector<double> corner_edges;
  for (double e = 0.0; e < s.max_corner_deg - 1e-9; e += 15.0) corner_edges.push_back(e);
  corner_edges.push_back(std::max(s.max_corner_deg, 1.0));
  const std::vector<double> mass_edges = {2.0, 3.5, 5.0, 6.5, 8.0};
  const std::vector<double> mu_edges = {0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  const std::vector<double> width_edges = {0.3, 0.4, 0.5, 0.6};
  std::vector<Dimension> dims;
  dims.push_back({"max_corner_deg", "largest corner of a random path [deg]", edge_labels(corner_edges, "%g"),
                  [corner_edges](const RunSample& r) { return r.kind == "random" ? edge_bin(r.max_corner_deg, corner_edges) : -1; }});
  dims.push_back({"box_mass_kg", "box mass [kg]", edge_labels(mass_edges, "%g"),
                  [mass_edges](const RunSample& r) { return edge_bin(r.box_mass_kg, mass_edges); }});
  dims.push_back({"mu", "box-ground friction mu", edge_labels(mu_edges, "%g"),
                  [mu_edges](const RunSample& r) { return edge_bin(r.mu, mu_edges); }});
  dims.push_back({"box_width_m", "width of the pushed face [m]", edge_labels(width_edges, "%g"),
                  [width_edges](const RunSample& r) { return edge_bin(r.box_width_m, width_edges); }});
  {
    std::vector<std::string> kinds = {"random"};
    for (Scenario sc : kBuiltinScenarios) kinds.push_back(to_string(sc));
    dims.push_back({"kind", "path", kinds, [kinds](const RunSample& r) {
                      return static_cast<int>(std::find(kinds.begin(), kinds.end(), r.kind) - kinds.begin());
                    }});
  }
  {
    std::vector<std::string> checks;
    for (control::PushCheck c : kPushChecks) checks.push_back(control::to_string(c));
    dims.push_back({"true_box_check", "sampled box against the pushability check (ok: the A1 claims it)", checks,
                    [](const RunSample& r) {
                      const control::PushCheck c = true_box_check(r);
                      return static_cast<int>(std::find(std::begin(kPushChecks), std::end(kPushChecks), c) -
                                              std::begin(kPushChecks));
                    }});
  }
  bool any_yank = false;
  for (const RunSample& r : plan.runs) any_yank = any_yank || r.yank;
  if (any_yank) {
    dims.push_back({"yank", "box yanked mid-push", {"no", "yes"}, [](const RunSample& r) { return r.yank ? 1 : 0; }});
  }
  std::vector<std::map<std::string, std::vector<Group>>> binned(dims.size());
  for (std::size_t d = 0; d < dims.size(); ++d) {
    for (const std::string& c : s.controllers) binned[d][c].assign(dims[d].labels.size(), Group{});
  }
  report = Report{};
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    const Job& j = plan.jobs[i];
    const RunSample& r = plan.runs[static_cast<std::size_t>(j.run)];
    add(per_controller[j.controller], outcomes[i]);
    for (std::size_t d = 0; d < dims.size(); ++d) {
      const int b = dims[d].bin(r);
      if (b >= 0 && b < static_cast<int>(dims[d].labels.size())) add(binned[d][j.controller][static_cast<std::size_t>(b)], outcomes[i]);
    }
    ++report.jobs;
    if (outcomes[i].success) {
      ++report.successes;
    } else if (outcomes[i].refused) {
      ++report.refused;
    } else {
      ++report.failures;
      if (!outcomes[i].have_metrics) ++report.no_result;
    }
  }

  // The wall time, if locopush_sweep ran the jobs itself.
  std::string run_text, e;
  Json run_info;
  const bool have_run_info =
      read_text_file(dir + "/sweep_run.json", run_text, e) && parse_json(run_text, run_info, e);

  // sweep.md
  std::string md = "# locopush_sweep: " + std::to_string(plan.runs.size()) + " randomized runs x " +
                   std::to_string(s.controllers.size()) + " controllers\n\n";
  md += "Planned by `" + sweep_command(s) + "`";
  md += s.plant.empty() ? " (the default plant)" : " on plant `" + s.plant + "`";
  md += ". ";
  if (have_run_info) {
    md += "Run by locopush_sweep, " + fmt("%.0f", run_info["jobs"].number) + " at a time: " +
          fmt("%.1f", run_info["wall_s"].number) + " s wall for " + std::to_string(plan.jobs.size()) + " jobs.\n\n";
  } else {
    md += "Run by another scheduler (no sweep_run.json): no wall time.\n\n";
  }
  md += "**Success**: the box centre came within " + fmt("%g", 100.0 * s.success_tol_m) +
        " cm of the path's last waypoint (`arrived`), no fall, no collision, and contact regained after every "
        "break (`contact_regained`). Errors over the push window as in docs/simulator.md; percentiles p50 / p90 / "
        "max over the runs with metrics. A run without metrics (crash, timeout, bad exit) is a failed run. A run "
        "the firmware refused at configuration (a box it cannot push, a path it cannot follow, with the reason) is "
        "counted apart: `runs` and `success` are over the accepted runs, `refused` beside them.\n\n";
  md += "## Per controller\n\n| controller | refused | runs | success | 95% interval | did not arrive | contact not regained | "
        "fell | collision | no result | final dist p50/p90/max [cm] | RMS pos err p50/p90/max [cm] | "
        "RMS cross-track p50/p90/max [cm] | RMS heading p50/p90/max [deg] |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::string summary_json = "{";
  for (std::size_t ci = 0; ci < s.controllers.size(); ++ci) {
    const std::string& c = s.controllers[ci];
    Group& g = per_controller[c];
    double lo = 0, hi = 0;
    wilson(g.ok, g.n, lo, hi);
    md += "| " + c + " | " + std::to_string(g.refused) + " | " + std::to_string(g.n) + " | " + rate_cell(g) + " | " + fmt("%.0f", 100 * lo) + "-" +
          fmt("%.0f%%", 100 * hi) + " | " + std::to_string(g.reasons["not_arrived"]) + " | " +
          std::to_string(g.reasons["contact_lost"]) + " | " + std::to_string(g.reasons["fell"]) + " | " +
          std::to_string(g.reasons["collision"]) + " | " + std::to_string(g.reasons["no_result"]) + " | " +
          pct3(g.final_dist, 100, "%.1f") + " | " + pct3(g.rms_pos, 100, "%.1f") + " | " +
          pct3(g.cross_track, 100, "%.1f") + " | " + pct3(g.heading, 1, "%.1f") + " |\n";
    summary_json += std::string(ci ? ", " : "") + json_string(c) + ": " + group_json(g);
  }
  summary_json += "}";
  md += "\nA failed run may count under several reasons.\n";
  std::string bins_json = "{";
  for (std::size_t d = 0; d < dims.size(); ++d) {
    const Dimension& dim = dims[d];
    md += "\n## Success per " + dim.title + "\n\n| " + dim.key + " |";
    for (const std::string& c : s.controllers) md += " " + c + " |";
    md += "\n|---|";
    for (std::size_t k = 0; k < s.controllers.size(); ++k) md += "---|";
    md += "\n";
    for (std::size_t b = 0; b < dim.labels.size(); ++b) {
      if (binned[d][s.controllers[0]][b].n == 0) continue;
      md += "| " + dim.labels[b] + " |";
      for (const std::string& c : s.controllers) md += " " + rate_cell(binned[d][c][b]) + " |";
      md += "\n";
    }
    bins_json += std::string(d ? ", " : "") + json_string(dim.key) + ": {\"title\": " + json_string(dim.title) +
                 ", \"labels\": [";
    for (std::size_t b = 0; b < dim.labels.size(); ++b) bins_json += (b ? ", " : "") + json_string(dim.labels[b]);
    bins_json += "], \"controllers\": {";
    for (std::size_t ci = 0; ci < s.controllers.size(); ++ci) {
      bins_json += std::string(ci ? ", " : "") + json_string(s.controllers[ci]) + ": [";
      const std::vector<Group>& gs = binned[d][s.controllers[ci]];
      for (std::size_t b = 0; b < gs.size(); ++b) bins_json += (b ? ", " : "") + group_json(gs[b]);
      bins_json += "]";
    }
    bins_json += "}}";
  }
  bins_json += "}";
  if (dims[0].labels.size() > 0) {
    md += "\nThe corner table has the random paths only; the built-in scenarios are in the path table.\n";
  }

  // Where each controller fails: per dimension, its worst bin (with at least 3 runs).
  md += "\n## Where each controller fails\n\n";
  for (const std::string& c : s.controllers) {
    const Group& g = per_controller[c];
    md += "- **" + c + "**: " + std::to_string(g.n - g.ok) + " of " + std::to_string(g.n) + " failed";
    if (g.n - g.ok > 0) {
      std::string reasons;
      for (const char* r : {"not_arrived", "contact_lost", "fell", "collision", "no_result"}) {
        const auto it = g.reasons.find(r);
        if (it != g.reasons.end() && it->second > 0) reasons += (reasons.empty() ? "" : ", ") + std::string(r) + " " + std::to_string(it->second);
      }
      md += " (" + reasons + "); the bins with the lowest rate where the rate varies by 10 points or more:";
      bool first = true;
      for (std::size_t d = 0; d < dims.size(); ++d) {
        const std::vector<Group>& gs = binned[d][c];
        int worst = -1;
        double worst_rate = 2.0;
        for (std::size_t b = 0; b < gs.size(); ++b) {
          if (gs[b].n < 3) continue;
          const double rate = static_cast<double>(gs[b].ok) / gs[b].n;
          if (rate < worst_rate) {
            worst_rate = rate;
            worst = static_cast<int>(b);
          }
        }
        if (worst < 0) continue;
        double best_rate = -1.0;
        for (const Group& gb : gs) {
          if (gb.n >= 3) best_rate = std::max(best_rate, static_cast<double>(gb.ok) / gb.n);
        }
        if (best_rate - worst_rate < 0.1) continue;  // no bin stands out in this table
        md += std::string(first ? " " : ", ") + dims[d].key + " " + dims[d].labels[static_cast<std::size_t>(worst)] +
              " (" + rate_cell(gs[static_cast<std::size_t>(worst)]) + ")";
        first = false;
      }
      if (first) md += " none";
    }
    md += "\n";
  }

  // The failed runs, each with the command that reproduces it.
  md += "\n## Failed runs\n\nEach command reproduces its run exactly (from the sweep's folder; the path file "
        "is there); add `--animate` for push.gif, `--plot` for the figures.\n\n";
  int listed = 0;
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    if (outcomes[i].success) continue;
    ++listed;
    const Job& j = plan.jobs[i];
    const RunSample& r = plan.runs[static_cast<std::size_t>(j.run)];
    std::string what = r.kind == "random" ? "random, " + std::to_string(r.path.size() - 1) + " segments, max corner " +
                                                fmt("%.1f", r.max_corner_deg) + " deg"
                                          : r.kind;
    what += "; " + fmt("%.2f", r.box_mass_kg) + " kg, " + fmt("%.3f", r.box_depth_m) + " x " + fmt("%.3f", r.box_width_m) +
            " m, mu " + fmt("%.3f", r.mu);
    if (r.yank) what += "; yanked at " + fmt("%.2f", r.yank_at_s) + " s by " + fmt("%.1f", r.yank_deg) + " deg";
    md += "- `" + run_name(j.run, s.runs) + "_" + j.controller + "` (" + what + "): " + outcomes[i].failure + "\n\n" +
          "  ```\n  cd " + shell_join({abs_dir}) + " && " + shell_join(j.argv) + "\n  ```\n";
  }
  if (listed == 0) md += "None.\n";

  // sweep.json
  std::string json = "{\n  \"format\": \"locopush_sweep 1\",\n  \"sweep_command\": " + json_string(sweep_command(s)) +
                     ",\n  \"dir\": " + json_string(abs_dir) + ",\n  \"success_tol_m\": " +
                     fmt("%g", s.success_tol_m) + ",\n  \"wall\": " +
                     (have_run_info ? run_text.substr(0, run_text.find_last_not_of(" \n") + 1) : std::string("null")) +
                     ",\n  \"controllers\": " + summary_json + ",\n  \"bins\": " + bins_json + ",\n  \"jobs\": [\n";
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    json += "    {";
    for (const auto& [name, cell] : fixed[i]) json += json_string(name) + ": " + json_cell(cell) + ", ";
    json += "\"command\": " + json_string(shell_join(plan.jobs[i].argv)) + ", \"metrics\": " +
            (outcomes[i].have_metrics
                 ? outcomes[i].metrics_text.substr(0, outcomes[i].metrics_text.find_last_not_of(" \n") + 1)
                 : std::string("null")) +
            "}" + (i + 1 < fixed.size() ? "," : "") + "\n";
  }
  json += "  ]\n}\n";

  if (!write_file(dir + "/sweep.csv", csv, error) || !write_file(dir + "/sweep.json", json, error) ||
      !write_file(dir + "/sweep.md", md, error)) {
    return false;
  }
  report.markdown = md;

  if (opt.plot) {
    const std::string script = find_script("plot_sweep.py", opt.argv0);
    if (script.empty() || run_python(script, {dir}) != 0) {
      error = "plot_sweep.py failed (python3-matplotlib)";
      return false;
    }
  }
  if (opt.animate_failures) {
    const std::string script = find_script("animate_run.py", opt.argv0);
    if (script.empty()) {
      error = "animate_run.py not found";
      return false;
    }
    int made = 0;
    for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
      if (outcomes[i].success || !outcomes[i].have_metrics) continue;
      if (opt.animate_max > 0 && made >= opt.animate_max) break;
      const std::string d = dir + "/" + plan.jobs[i].out_dir;
      if (!std::filesystem::exists(d + "/log.csv")) continue;
      if (run_python(script, {d}) != 0) {
        error = "animate_run.py failed on " + d + " (python3-matplotlib, python3-pil)";
        return false;
      }
      ++made;
    }
  }
  return true;
}

}  // namespace locopush::app::sweep
