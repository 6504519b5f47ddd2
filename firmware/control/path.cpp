#include "firmware/control/path.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "firmware/model/a1_params.hpp"
#include "firmware/model/angles.hpp"

namespace locopush::control {

namespace {

using model::kPi;

constexpr double kMinSegment_m = 1e-3;
constexpr double kStraightTurn_rad = 1e-9;  // a smaller turn is a straight segment

// Arc length of a segment with chord length `chord` and signed turn `turn`.
double segment_length(double chord, double turn) {
  const double half = 0.5 * std::fabs(turn);
  if (half < kStraightTurn_rad) return chord;
  return chord * half / std::sin(half);
}

}  // namespace

const char* to_string(PathStatus s) {
  switch (s) {
    case PathStatus::Ok: return "ok";
    case PathStatus::TooFewPoints: return "too-few-points";
    case PathStatus::TooManyPoints: return "too-many-points";
    case PathStatus::NonFinite: return "non-finite";
    case PathStatus::RepeatedPoint: return "repeated-point";
    case PathStatus::BadSpeed: return "bad-speed";
    case PathStatus::BadTurn: return "bad-turn";
  }
  return "unknown";
}

PathStatus Path::set(const Waypoint* points, int count, double corner_blend_m) {
  return set(points, nullptr, count, corner_blend_m);
}

PathStatus Path::set(const Waypoint* points, const double* segment_turn_rad, int count, double corner_blend_m) {
  if (count < 2) return PathStatus::TooFewPoints;
  if (count > kMaxWaypoints) return PathStatus::TooManyPoints;
  if (points == nullptr) return PathStatus::TooFewPoints;
  if (!std::isfinite(corner_blend_m) || corner_blend_m < 0.0) return PathStatus::NonFinite;
  for (int i = 0; i < count; ++i) {
    const Waypoint& w = points[i];
    if (!std::isfinite(w.x_m) || !std::isfinite(w.y_m) || !std::isfinite(w.speed_mps)) {
      return PathStatus::NonFinite;
    }
    if (w.speed_mps < 0.0 || w.speed_mps > kMaxSpeed_mps) return PathStatus::BadSpeed;
    if (i > 0 && std::hypot(w.x_m - points[i - 1].x_m, w.y_m - points[i - 1].y_m) < kMinSegment_m) {
      return PathStatus::RepeatedPoint;
    }
    if (segment_turn_rad != nullptr && i + 1 < count) {
      const double t = segment_turn_rad[i];
      if (!std::isfinite(t) || !(std::fabs(t) < kPi)) return PathStatus::BadTurn;
    }
  }
  count_ = count;
  blend_m_ = corner_blend_m;
  memo_valid_ = false;
  s_[0] = 0.0;
  for (int i = 0; i < count; ++i) {
    points_[i] = points[i];
    turn_[i] = 0.0;
    if (segment_turn_rad != nullptr && i + 1 < count && std::fabs(segment_turn_rad[i]) >= kStraightTurn_rad) {
      turn_[i] = segment_turn_rad[i];
    }
    if (i > 0) {
      const double chord = std::hypot(points[i].x_m - points[i - 1].x_m, points[i].y_m - points[i - 1].y_m);
      s_[i] = s_[i - 1] + segment_length(chord, turn_[i - 1]);
    }
  }
  for (int seg = 0; seg + 1 < count; ++seg) {
    h0_[seg] = cx_[seg] = cy_[seg] = reach_[seg] = 0.0;
    if (turn_[seg] == 0.0) continue;
    const double len = s_[seg + 1] - s_[seg];
    const double k = turn_[seg] / len;
    h0_[seg] = chord_heading(seg) - 0.5 * turn_[seg];
    cx_[seg] = points_[seg].x_m - std::sin(h0_[seg]) / k;
    cy_[seg] = points_[seg].y_m + std::cos(h0_[seg]) / k;
    const double chord = std::hypot(points_[seg + 1].x_m - points_[seg].x_m, points_[seg + 1].y_m - points_[seg].y_m);
    reach_[seg] = 0.5 * chord + (1.0 - std::cos(0.5 * turn_[seg])) / std::fabs(k);
  }
  return PathStatus::Ok;
}

PathStatus Path::set_target(double x0_m, double y0_m, double x1_m, double y1_m, double speed_mps) {
  const Waypoint w[2] = {{x0_m, y0_m, speed_mps}, {x1_m, y1_m, 0.0}};
  return set(w, 2, 0.0);
}

int Path::segment_of(double s_m) const {
  // Segment i runs from waypoint i to i + 1; the last segment also owns s = length().
  int lo = 0, hi = count_ - 2;
  while (lo < hi) {  // binary search: at most log2(kMaxWaypoints) rounds
    const int mid = (lo + hi + 1) / 2;
    if (s_[mid] <= s_m) lo = mid; else hi = mid - 1;
  }
  return lo;
}

double Path::chord_heading(int seg) const {
  return std::atan2(points_[seg + 1].y_m - points_[seg].y_m, points_[seg + 1].x_m - points_[seg].x_m);
}

double Path::segment_start_heading(int seg) const { return model::wrap_pi(chord_heading(seg) - 0.5 * turn_[seg]); }

double Path::segment_end_heading(int seg) const { return model::wrap_pi(chord_heading(seg) + 0.5 * turn_[seg]); }

void Path::on_segment(int seg, double u_m, double& x_m, double& y_m, double& heading_rad) const {
  const Waypoint& a = points_[seg];
  const Waypoint& b = points_[seg + 1];
  const double len = s_[seg + 1] - s_[seg];
  const double turn = turn_[seg];
  if (turn == 0.0) {
    const double t = u_m / len;
    x_m = a.x_m + t * (b.x_m - a.x_m);
    y_m = a.y_m + t * (b.y_m - a.y_m);
    heading_rad = chord_heading(seg);
    return;
  }
  // On the circle of curvature k = turn / len about (cx, cy), leaving a at heading h0: the
  // point at heading h is c + (sin h, -cos h) / k.
  const double k = turn / len;
  const double h = h0_[seg] + k * u_m;
  x_m = cx_[seg] + std::sin(h) / k;
  y_m = cy_[seg] - std::cos(h) / k;
  heading_rad = h;
}

PathPoint Path::at(double s_m) const {
  PathPoint p;
  if (count_ < 2) return p;
  if (!std::isfinite(s_m)) s_m = 0.0;
  s_m = std::clamp(s_m, 0.0, length());
  const int seg = segment_of(s_m);
  const double seg_len = s_[seg + 1] - s_[seg];
  p.s_m = s_m;
  p.speed_mps = points_[seg].speed_mps;
  p.curvature_1pm = turn_[seg] / seg_len;
  double heading = 0.0;
  on_segment(seg, s_m - s_[seg], p.x_m, p.y_m, heading);

  // Heading: the tangent, blended linearly into the neighbour's where two segments meet at an
  // angle (tangent points of arcs meet at none, and the blend leaves them alone).
  const double blend = std::min(blend_m_, 0.5 * seg_len);
  if (blend > 0.0) {
    const double to_end = s_[seg + 1] - s_m;
    const double from_start = s_m - s_[seg];
    if (seg + 2 < count_ && to_end < blend) {
      const double turn = model::wrap_pi(segment_start_heading(seg + 1) - segment_end_heading(seg));
      heading += 0.5 * turn * (1.0 - to_end / blend);
    } else if (seg > 0 && from_start < blend) {
      const double turn = model::wrap_pi(segment_start_heading(seg) - segment_end_heading(seg - 1));
      heading -= 0.5 * turn * (1.0 - from_start / blend);
    }
  }
  p.heading_rad = model::wrap_pi(heading);
  return p;
}

double Path::project(double x_m, double y_m) const {
  std::uint64_t x_bits;
  std::uint64_t y_bits;
  std::memcpy(&x_bits, &x_m, sizeof x_bits);
  std::memcpy(&y_bits, &y_m, sizeof y_bits);
  if (memo_valid_ && x_bits == memo_x_bits_ && y_bits == memo_y_bits_) return memo_s_m_;
  const double s_m = nearest_s(x_m, y_m);
  memo_x_bits_ = x_bits;
  memo_y_bits_ = y_bits;
  memo_s_m_ = s_m;
  memo_valid_ = true;
  return s_m;
}

double Path::nearest_s(double x_m, double y_m) const {
  if (count_ < 2 || !std::isfinite(x_m) || !std::isfinite(y_m)) return 0.0;
  double best_s = 0.0;
  double best_d2 = -1.0;
  auto consider = [&](double d2, double s) {
    if (best_d2 < 0.0 || d2 < best_d2) {
      best_d2 = d2;
      best_s = s;
    }
  };
  for (int seg = 0; seg + 1 < count_; ++seg) {
    const double ax = points_[seg].x_m, ay = points_[seg].y_m;
    const double dx = points_[seg + 1].x_m - ax, dy = points_[seg + 1].y_m - ay;
    const double len = s_[seg + 1] - s_[seg];
    if (turn_[seg] == 0.0) {
      const double len2 = dx * dx + dy * dy;
      const double t = std::clamp(((x_m - ax) * dx + (y_m - ay) * dy) / len2, 0.0, 1.0);
      const double ex = ax + t * dx - x_m, ey = ay + t * dy - y_m;
      consider(ex * ex + ey * ey, s_[seg] + t * len);
      continue;
    }
    // An arc: skipped when its bounding disc is farther than the best point so far; else the
    // nearer end, or the point where the radius through (x, y) meets it.
    const double mx = ax + 0.5 * dx - x_m, my = ay + 0.5 * dy - y_m;
    const double gap_to_disc = std::sqrt(mx * mx + my * my) - reach_[seg];
    if (best_d2 >= 0.0 && gap_to_disc > 0.0 && gap_to_disc * gap_to_disc >= best_d2) continue;
    const double ea = (ax - x_m) * (ax - x_m) + (ay - y_m) * (ay - y_m);
    const double bx = points_[seg + 1].x_m - x_m, by = points_[seg + 1].y_m - y_m;
    consider(ea, s_[seg]);
    consider(bx * bx + by * by, s_[seg + 1]);
    const double turn = turn_[seg];
    const double k = turn / len;
    const double h0 = h0_[seg];
    const double vx = x_m - cx_[seg], vy = y_m - cy_[seg];
    const double r = std::hypot(vx, vy);
    if (r <= 0.0) continue;  // at the centre: every point is as near, an end will do
    // The arc's point at heading h is c + (sin h, -cos h) / k.
    const double h = k > 0.0 ? std::atan2(vx, -vy) : std::atan2(-vx, vy);
    const double from_mid = model::wrap_pi(h - (h0 + 0.5 * turn));
    const double u = (from_mid + 0.5 * turn) / k;
    if (u > 0.0 && u < len) {
      const double gap = r - 1.0 / std::fabs(k);
      consider(gap * gap, s_[seg] + u);
    }
  }
  return best_s;
}

double advance_reference(const Path& path, double s_ref_m, double s_box_m, double dt_s,
                         double max_lead_m) {
  const double speed = path.at(s_ref_m).speed_mps;
  double s = s_ref_m + speed * dt_s;
  s = std::min(s, s_box_m + max_lead_m);
  s = std::max(s, s_ref_m);  // never moves backwards
  return std::min(s, path.length());
}

}  // namespace locopush::control
