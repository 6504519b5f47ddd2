#include "firmware/control/path.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/model/angles.hpp"

namespace locopush::control {

namespace {

constexpr double kMinSegment_m = 1e-3;

}  // namespace

const char* to_string(PathStatus s) {
  switch (s) {
    case PathStatus::Ok: return "ok";
    case PathStatus::TooFewPoints: return "too-few-points";
    case PathStatus::TooManyPoints: return "too-many-points";
    case PathStatus::NonFinite: return "non-finite";
    case PathStatus::RepeatedPoint: return "repeated-point";
    case PathStatus::BadSpeed: return "bad-speed";
  }
  return "unknown";
}

PathStatus Path::set(const Waypoint* points, int count, double corner_blend_m) {
  if (count < 2) return PathStatus::TooFewPoints;
  if (count > kMaxWaypoints) return PathStatus::TooManyPoints;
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
  }
  count_ = count;
  blend_m_ = corner_blend_m;
  s_[0] = 0.0;
  for (int i = 0; i < count; ++i) {
    points_[i] = points[i];
    if (i > 0) s_[i] = s_[i - 1] + std::hypot(points[i].x_m - points[i - 1].x_m, points[i].y_m - points[i - 1].y_m);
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

double Path::segment_heading(int seg) const {
  return std::atan2(points_[seg + 1].y_m - points_[seg].y_m, points_[seg + 1].x_m - points_[seg].x_m);
}

PathPoint Path::at(double s_m) const {
  PathPoint p;
  if (count_ < 2) return p;
  if (!std::isfinite(s_m)) s_m = 0.0;
  s_m = std::clamp(s_m, 0.0, length());
  const int seg = segment_of(s_m);
  const double seg_len = s_[seg + 1] - s_[seg];
  const double t = (s_m - s_[seg]) / seg_len;
  p.s_m = s_m;
  p.x_m = points_[seg].x_m + t * (points_[seg + 1].x_m - points_[seg].x_m);
  p.y_m = points_[seg].y_m + t * (points_[seg + 1].y_m - points_[seg].y_m);
  p.speed_mps = points_[seg].speed_mps;

  // Heading: the segment's, blended linearly into the neighbour's near the corners.
  double heading = segment_heading(seg);
  const double blend = std::min(blend_m_, 0.5 * seg_len);
  if (blend > 0.0) {
    const double to_end = s_[seg + 1] - s_m;
    const double from_start = s_m - s_[seg];
    if (seg + 2 < count_ && to_end < blend) {
      const double turn = model::wrap_pi(segment_heading(seg + 1) - heading);
      heading += 0.5 * turn * (1.0 - to_end / blend);
    } else if (seg > 0 && from_start < blend) {
      const double turn = model::wrap_pi(heading - segment_heading(seg - 1));
      heading -= 0.5 * turn * (1.0 - from_start / blend);
    }
  }
  p.heading_rad = model::wrap_pi(heading);
  return p;
}

double Path::project(double x_m, double y_m) const {
  if (count_ < 2 || !std::isfinite(x_m) || !std::isfinite(y_m)) return 0.0;
  double best_s = 0.0;
  double best_d2 = -1.0;
  for (int seg = 0; seg + 1 < count_; ++seg) {
    const double ax = points_[seg].x_m, ay = points_[seg].y_m;
    const double dx = points_[seg + 1].x_m - ax, dy = points_[seg + 1].y_m - ay;
    const double len2 = dx * dx + dy * dy;
    const double t = std::clamp(((x_m - ax) * dx + (y_m - ay) * dy) / len2, 0.0, 1.0);
    const double ex = ax + t * dx - x_m, ey = ay + t * dy - y_m;
    const double d2 = ex * ex + ey * ey;
    if (best_d2 < 0.0 || d2 < best_d2) {
      best_d2 = d2;
      best_s = s_[seg] + t * (s_[seg + 1] - s_[seg]);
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
