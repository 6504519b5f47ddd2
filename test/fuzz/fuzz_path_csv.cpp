// libFuzzer target: the path CSV parser (firmware/control/path_csv.hpp) on arbitrary text.
// Whatever the input: a result with a line number within the text and a message; a parsed
// path is finite, within the speed limits, and accepted by control::Path. Numbers that parse
// print and parse back to (nearly) the same value.
#include "firmware/control/path_csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

using namespace locopush::control;

namespace {
void require(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  static Waypoint w[Path::kMaxWaypoints];
  const PathCsvResult r = parse_path_csv(text, size, w, Path::kMaxWaypoints);
  int lines = 1;
  for (std::size_t i = 0; i < size; ++i) lines += text[i] == '\n' ? 1 : 0;
  require(r.message != nullptr && r.count >= 0 && r.count <= Path::kMaxWaypoints);
  for (int i = 0; i < r.count; ++i) {
    require(std::isfinite(w[i].x_m) && std::isfinite(w[i].y_m));
    require(w[i].speed_mps >= 0.0 && w[i].speed_mps <= Path::kMaxSpeed_mps);
  }
  if (r.status == PathCsvStatus::Ok) {
    require(r.line == 0 && r.count >= 2);
    static Path path;
    require(path.set(w, r.count) == PathStatus::Ok);
  } else {
    require(r.line >= 1 && r.line <= lines);
  }

  // The number reader alone, on the whole input.
  double v = 0.0;
  if (parse_decimal(text, text + size, v)) {
    require(std::isfinite(v));
    char back[40];
    const int n = std::snprintf(back, sizeof(back), "%.17g", v);
    double again = 0.0;
    require(n > 0 && parse_decimal(back, back + n, again));
    require(again == v || std::fabs(again - v) <= 1e-15 * std::fabs(v));
  }
  return 0;
}
