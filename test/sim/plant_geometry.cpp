#include "test/sim/plant_geometry.hpp"

#include <cmath>

namespace locopush::sim {

namespace {

/// Half-width of the oriented rectangle's projection on the unit axis u.
double projected_half_width(const OrientedRect& r, const Eigen::Vector2d& u) {
  const Eigen::Vector2d e1(std::cos(r.yaw_rad), std::sin(r.yaw_rad));
  const Eigen::Vector2d e2(-e1.y(), e1.x());
  return r.half_a_m * std::abs(e1.dot(u)) + r.half_b_m * std::abs(e2.dot(u));
}

double projected_half_width(const Obstacle& o, const Eigen::Vector2d& u) {
  return o.half_x_m * std::abs(u.x()) + o.half_y_m * std::abs(u.y());
}

}  // namespace

bool rectangles_overlap(const OrientedRect& rect, const Obstacle& obstacle) {
  const Eigen::Vector2d e1(std::cos(rect.yaw_rad), std::sin(rect.yaw_rad));
  const Eigen::Vector2d axes[4] = {{1.0, 0.0}, {0.0, 1.0}, e1, {-e1.y(), e1.x()}};
  const Eigen::Vector2d between(rect.cx_m - obstacle.cx_m, rect.cy_m - obstacle.cy_m);
  for (const Eigen::Vector2d& u : axes) {
    const double gap = std::abs(between.dot(u)) - projected_half_width(rect, u) -
                       projected_half_width(obstacle, u);
    if (gap >= 0.0) return false;  // a separating axis
  }
  return true;
}

DiscContact disc_rectangle_contact(const OrientedRect& rect, const Eigen::Vector2d& centre_w,
                                   double radius_m) {
  const double c = std::cos(rect.yaw_rad), s = std::sin(rect.yaw_rad);
  const Eigen::Vector2d rel = centre_w - Eigen::Vector2d(rect.cx_m, rect.cy_m);
  const Eigen::Vector2d local(c * rel.x() + s * rel.y(), -s * rel.x() + c * rel.y());
  const double ha = rect.half_a_m, hb = rect.half_b_m;

  // How far the centre is outside each pair of faces (negative: between them).
  const double out_x = std::abs(local.x()) - ha;
  const double out_y = std::abs(local.y()) - hb;

  DiscContact contact;
  Eigen::Vector2d normal_local;
  double distance = 0.0;  // signed: > 0 outside the rectangle
  const bool use_x_face = out_x >= out_y;
  if (out_x > 0.0 || out_y > 0.0) {
    const Eigen::Vector2d nearest(std::fmin(std::fmax(local.x(), -ha), ha),
                                  std::fmin(std::fmax(local.y(), -hb), hb));
    const Eigen::Vector2d away = local - nearest;
    distance = away.norm();  // > 0: at least one coordinate was clamped
    normal_local = away / distance;
    contact.point_local = nearest;
  } else {
    // Centre inside: push out through the nearest face.
    if (use_x_face) {
      normal_local = Eigen::Vector2d(local.x() >= 0.0 ? 1.0 : -1.0, 0.0);
      contact.point_local = Eigen::Vector2d(normal_local.x() * ha, local.y());
    } else {
      normal_local = Eigen::Vector2d(0.0, local.y() >= 0.0 ? 1.0 : -1.0);
      contact.point_local = Eigen::Vector2d(local.x(), normal_local.y() * hb);
    }
    distance = use_x_face ? out_x : out_y;  // <= 0
  }
  if (use_x_face) {
    contact.face = local.x() < 0.0 ? BoxFace::Rear : BoxFace::Front;
  } else {
    contact.face = local.y() < 0.0 ? BoxFace::Right : BoxFace::Left;
  }

  contact.penetration_m = radius_m - distance;
  contact.touching = contact.penetration_m > 0.0;
  contact.normal_w = Eigen::Vector2d(c * normal_local.x() - s * normal_local.y(),
                                     s * normal_local.x() + c * normal_local.y());
  contact.point_w = Eigen::Vector2d(rect.cx_m, rect.cy_m) +
                    Eigen::Vector2d(c * contact.point_local.x() - s * contact.point_local.y(),
                                    s * contact.point_local.x() + c * contact.point_local.y());
  return contact;
}

}  // namespace locopush::sim
