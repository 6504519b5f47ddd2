// Planar geometry of the plant: rectangles on the ground plane (the box footprint, the
// obstacles) and the head sphere's contact with the box. World x-y plane, metres, radians.
#pragma once

#include <Eigen/Core>

namespace locopush::sim {

/// An axis-aligned rectangle: an obstacle as the user's file gives it.
struct Obstacle {
  double cx_m = 0.0;
  double cy_m = 0.0;
  double half_x_m = 0.0;
  double half_y_m = 0.0;
};

/// A rectangle of half-sizes (half_a along its own x, half_b along its own y), centred at
/// (cx, cy) and turned by yaw: the box's footprint.
struct OrientedRect {
  double cx_m = 0.0;
  double cy_m = 0.0;
  double yaw_rad = 0.0;
  double half_a_m = 0.0;
  double half_b_m = 0.0;
};

/// Separating-axis test. Touching edges (zero overlap) do not count as overlap.
bool rectangles_overlap(const OrientedRect& rect, const Obstacle& obstacle);

/// The four faces of the box, named from the pusher's side: Rear is the face at local
/// x = -a/2 (the one the robot pushes in the SPEC's convention), Front at +a/2, Left at
/// +b/2, Right at -b/2.
enum class BoxFace { Rear, Front, Left, Right };

/// Contact of a disc (the head sphere cut at its centre's height) with a rectangle.
struct DiscContact {
  bool touching = false;             ///< penetration > 0
  double penetration_m = 0.0;        ///< radius minus distance to the rectangle (> 0 inside)
  Eigen::Vector2d normal_w{1.0, 0.0};       ///< unit, out of the rectangle toward the disc
  Eigen::Vector2d point_local{0.0, 0.0};    ///< nearest boundary point, rectangle frame
  Eigen::Vector2d point_w{0.0, 0.0};        ///< the same point, world frame
  BoxFace face = BoxFace::Rear;      ///< the face that point lies on (at a corner: the face
                                     ///< the disc centre is farther outside of)
};

/// Nearest-boundary-point contact between a disc of `radius_m` centred at `centre_w` and
/// `rect`. Also correct when the disc's centre is inside the rectangle (deep penetration):
/// the normal then points out of the nearest face.
DiscContact disc_rectangle_contact(const OrientedRect& rect, const Eigen::Vector2d& centre_w,
                                   double radius_m);

}  // namespace locopush::sim
