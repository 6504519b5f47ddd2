// libFuzzer targets: the simulator's obstacle CSV parser and config-file parser
// (test/sim/app/sim_files.hpp) on arbitrary text. Built twice, with FUZZ_CONFIG 0 (obstacles)
// and 1 (config). Whatever the input, no crash; an error is one "LABEL:LINE: message" with a
// line inside the text; accepted values are finite and within the documented ranges.
#include "test/sim/app/sim_files.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

using namespace locopush;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

// "in.txt:N: ..." with 1 <= N <= lines.
void require_located(const std::string& error, const std::string& text) {
  const std::string prefix = "in.txt:";
  require(error.compare(0, prefix.size(), prefix) == 0);
  const std::size_t colon = error.find(':', prefix.size());
  require(colon != std::string::npos && colon > prefix.size());
  const long line = std::strtol(error.c_str() + prefix.size(), nullptr, 10);
  long lines = 1;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  require(line >= 1 && line <= lines);
  require(error.size() > colon + 2);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string error;
#if FUZZ_CONFIG
  app::SimOptions o;
  if (!app::parse_config_text(text, "in.txt", "/base", o, error)) {
    require_located(error, text);
    return 0;
  }
  require(o.box_mass_kg >= 0.1 && o.box_mass_kg <= 200.0);
  require(o.box_depth_m >= 0.05 && o.box_width_m >= 0.15 && o.box_depth_m <= 5.0 && o.box_width_m <= 5.0);
  require(o.box_mu >= 0.0 && o.box_mu <= 2.0);
  require(o.duration_s >= 0.0 && o.duration_s <= 3600.0);
  require(o.mocap_latency_ms >= 0.0 && o.mocap_latency_ms <= 1000.0);
  require(o.mocap_noise_m >= 0.0 && o.mocap_noise_m <= 1.0);
  require(o.success_tol_m >= 0.001 && std::isfinite(o.corner_blend_m));
  require(o.controller == "fixed" || o.controller == "heuristic" || o.controller == "hmpc");
  require(o.scenario == "custom" ? !o.path_file.empty() : o.path_file.empty());
  require(!o.help);
#else
  std::vector<sim::Obstacle> obstacles;
  if (!app::parse_obstacles_csv(text, "in.txt", obstacles, error)) {
    require_located(error, text);
    return 0;
  }
  require(obstacles.size() <= 1000);
  for (const sim::Obstacle& ob : obstacles) {
    require(std::isfinite(ob.cx_m) && std::isfinite(ob.cy_m));
    require(ob.half_x_m > 0.0 && ob.half_y_m > 0.0 && std::isfinite(ob.half_x_m) && std::isfinite(ob.half_y_m));
  }
#endif
  return 0;
}
