// The path the box should follow: waypoints joined by straight segments or circular arcs, with
// a speed on each segment, and the time-parametrised reference that stage 1 tracks along it.
//
// Arc length s runs from 0 at the first waypoint to length() at the last. The heading of the
// reference is the path tangent; where two segments meet at an angle (a corner) it turns
// linearly over `corner_blend_m` of arc length either side, so the heading reference has no
// jumps. Segment i (waypoint i to i + 1) is an arc when its turn (set() with turns) is not
// zero: the arc leaves waypoint i at the chord's heading minus half the turn and arrives at
// waypoint i + 1 at the chord's heading plus half of it; positive turns to the left. The
// path conditioning (path_conditioning.hpp) builds such paths, tangent-continuous, from a
// user's polyline.
//
// Fixed capacity (kMaxWaypoints); set() validates everything and leaves the path unchanged on
// bad input.
#pragma once

#include <cstdint>

namespace locopush::control {

struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
  double speed_mps = 0.0;  ///< speed on the segment from this waypoint to the next
};

enum class PathStatus : std::uint8_t {
  Ok,
  TooFewPoints,     ///< fewer than two waypoints
  TooManyPoints,    ///< more than kMaxWaypoints
  NonFinite,
  RepeatedPoint,    ///< two consecutive waypoints closer than 1 mm
  BadSpeed,         ///< negative or above kMaxSpeed_mps
  BadTurn,          ///< an arc's turn not finite or not within (-pi, pi)
};

const char* to_string(PathStatus s);

struct PathPoint {
  double x_m = 0.0, y_m = 0.0;
  double heading_rad = 0.0;   ///< blended tangent direction
  double speed_mps = 0.0;     ///< segment speed at this arc length
  double s_m = 0.0;
  double curvature_1pm = 0.0; ///< of the segment at s: turn / length for an arc, 0 on a line
};

class Path {
 public:
  static constexpr int kMaxWaypoints = 256;
  static constexpr double kMaxSpeed_mps = 2.0;

  PathStatus set(const Waypoint* points, int count, double corner_blend_m = 0.1);
  /// As set(), with segment i an arc of signed turn `segment_turn_rad[i]` [rad] (0: straight;
  /// count - 1 entries, the last waypoint has no segment). nullptr: all straight.
  PathStatus set(const Waypoint* points, const double* segment_turn_rad, int count, double corner_blend_m);
  /// A straight segment from (x0, y0) to a target, at one speed: the point-to-target mode.
  PathStatus set_target(double x0_m, double y0_m, double x1_m, double y1_m, double speed_mps);

  int size() const { return count_; }
  double length() const { return count_ > 0 ? s_[count_ - 1] : 0.0; }
  const Waypoint& waypoint(int i) const { return points_[i]; }
  /// Signed turn of segment i (0 for a straight one), i in [0, size() - 2].
  double segment_turn(int i) const { return turn_[i]; }
  /// Arc length at waypoint i.
  double waypoint_s(int i) const { return s_[i]; }
  /// Tangent heading at the start / end of segment i.
  double segment_start_heading(int seg) const;
  double segment_end_heading(int seg) const;

  /// The point at arc length s (clamped to [0, length]).
  PathPoint at(double s_m) const;
  /// Arc length of the point of the path nearest to (x, y). The last query's answer is kept:
  /// a tick asks it for the same box position up to five times (the planner's end tests, its
  /// heading, the stage-1 snapshot), and only the first one searches the segments. Not for
  /// concurrent use (the path belongs to the executive's thread).
  double project(double x_m, double y_m) const;

 private:
  int segment_of(double s_m) const;
  double nearest_s(double x_m, double y_m) const;  ///< project()'s search over every segment
  double chord_heading(int seg) const;
  /// Point of segment seg at distance u from its start, and the tangent heading there.
  void on_segment(int seg, double u_m, double& x_m, double& y_m, double& heading_rad) const;

  Waypoint points_[kMaxWaypoints]{};
  double s_[kMaxWaypoints]{};  ///< arc length at each waypoint
  double turn_[kMaxWaypoints]{};  ///< signed turn of each segment; 0: straight
  // Per arc, computed by set(): its start heading, centre and bounding disc (centre at the
  // chord's middle, radius half the chord plus the sagitta), so that project() needs no
  // trigonometry for arcs far from the point.
  double h0_[kMaxWaypoints]{};
  double cx_[kMaxWaypoints]{};
  double cy_[kMaxWaypoints]{};
  double reach_[kMaxWaypoints]{};
  int count_ = 0;
  double blend_m_ = 0.1;
  // project()'s last query and answer, compared by their bits (set() forgets them).
  mutable std::uint64_t memo_x_bits_ = 0;
  mutable std::uint64_t memo_y_bits_ = 0;
  mutable double memo_s_m_ = 0.0;
  mutable bool memo_valid_ = false;
};

/// Advances the reference's arc length along the path at the path's speed, but never more than
/// `max_lead_m` ahead of the box's own projection, so a box that stalls is not left behind by
/// a reference that runs away. Returns the new arc length.
double advance_reference(const Path& path, double s_ref_m, double s_box_m, double dt_s,
                         double max_lead_m);

}  // namespace locopush::control
