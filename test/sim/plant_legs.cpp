#include "test/sim/plant_legs.hpp"

#include <cmath>

namespace locopush::sim {

namespace {

/// Below this squared length [m^2] a direction is undefined and a default is used.
constexpr double kTinyLengthSq_m2 = 1e-18;

/// Sines and cosines of one leg configuration, and the planar foot position they give.
struct LegTrig {
  double s0, c0;    ///< hip
  double s1, c1;    ///< thigh
  double s12, c12;  ///< thigh + calf
};

// In the hip-rotated frame the leg is planar: the thigh joint sits at (0, side * l_abd, 0) and
// the foot at (x, side * l_abd, z) with
//   x = -l1 sin(q1) - l2 sin(q1 + q2),   z = -l1 cos(q1) - l2 cos(q1 + q2).
// The hip rotation Rx(q0) then takes that frame to the body frame.
void kinematics_from_trig(const LegGeometry& g, int leg, const LegTrig& t,
                          Eigen::Vector3d& position, Eigen::Matrix3d& jacobian) {
  const double l1 = g.thigh_m;
  const double l2 = g.calf_m;
  const double y = leg_side_sign(leg) * g.abduction_m;
  const double x = -l1 * t.s1 - l2 * t.s12;
  const double z = -l1 * t.c1 - l2 * t.c12;

  position = hip_position_body(g, leg) +
             Eigen::Vector3d(x, t.c0 * y - t.s0 * z, t.s0 * y + t.c0 * z);

  // Column 0: d(Rx(q0) v)/dq0 with v = (x, y, z).
  jacobian(0, 0) = 0.0;
  jacobian(1, 0) = -t.s0 * y - t.c0 * z;
  jacobian(2, 0) = t.c0 * y - t.s0 * z;
  // Columns 1, 2: Rx(q0) applied to the planar derivatives (dx, 0, dz).
  const double dx1 = z, dz1 = -x;                  // d/dq1
  const double dx2 = -l2 * t.c12, dz2 = l2 * t.s12;  // d/dq2
  jacobian(0, 1) = dx1;
  jacobian(1, 1) = -t.s0 * dz1;
  jacobian(2, 1) = t.c0 * dz1;
  jacobian(0, 2) = dx2;
  jacobian(1, 2) = -t.s0 * dz2;
  jacobian(2, 2) = t.c0 * dz2;
}

/// (s, c) scaled to unit length; (0, 1) when it has none.
void normalise(double& s, double& c) {
  const double n_sq = s * s + c * c;
  if (n_sq < kTinyLengthSq_m2) {
    s = 0.0;
    c = 1.0;
    return;
  }
  const double inv = 1.0 / std::sqrt(n_sq);
  s *= inv;
  c *= inv;
}

}  // namespace

Eigen::Vector3d hip_position_body(const LegGeometry& g, int leg) {
  return {leg_front_sign(leg) * g.hip_x_m, leg_side_sign(leg) * g.hip_y_m, 0.0};
}

void foot_kinematics_body(const LegGeometry& g, int leg, const Eigen::Vector3d& q,
                          Eigen::Vector3d& position, Eigen::Matrix3d& jacobian) {
  LegTrig t;
  t.s0 = std::sin(q(0));
  t.c0 = std::cos(q(0));
  t.s1 = std::sin(q(1));
  t.c1 = std::cos(q(1));
  t.s12 = std::sin(q(1) + q(2));
  t.c12 = std::cos(q(1) + q(2));
  kinematics_from_trig(g, leg, t, position, jacobian);
}

Eigen::Vector3d foot_position_body(const LegGeometry& g, int leg, const Eigen::Vector3d& q) {
  Eigen::Vector3d p;
  Eigen::Matrix3d j;
  foot_kinematics_body(g, leg, q, p, j);
  return p;
}

Eigen::Matrix3d foot_jacobian_body(const LegGeometry& g, int leg, const Eigen::Vector3d& q) {
  Eigen::Vector3d p;
  Eigen::Matrix3d j;
  foot_kinematics_body(g, leg, q, p, j);
  return j;
}

IkResult leg_inverse_kinematics(const LegGeometry& g, int leg, const Eigen::Vector3d& foot_body,
                                const KneeLimit& knee, Eigen::Vector3d& q,
                                Eigen::Matrix3d* jacobian) {
  const double l1 = g.thigh_m;
  const double l2 = g.calf_m;
  const double y0 = leg_side_sign(leg) * g.abduction_m;
  const Eigen::Vector3d r = foot_body - hip_position_body(g, leg);
  bool reachable = true;

  // Hip: in the y-z plane the foot lies at distance sqrt(y0^2 + z^2) from the hip axis, with
  // z < 0 the planar height of the foot below the thigh joint.
  double z_sq = r.y() * r.y() + r.z() * r.z() - y0 * y0;
  if (z_sq < 0.0) {
    reachable = false;
    z_sq = 0.0;
  }
  const double z = -std::sqrt(z_sq);
  // Rx(q0) (y0, z) = (r.y, r.z), solved for (cos q0, sin q0).
  LegTrig t;
  t.c0 = y0 * r.y() + z * r.z();
  t.s0 = y0 * r.z() - z * r.y();
  normalise(t.s0, t.c0);

  // Knee from the planar distance; bent backward means q2 <= 0.
  const double x = r.x();
  double c2 = (x * x + z * z - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (c2 > knee.cos_max) {
    reachable = false;
    c2 = knee.cos_max;
  }
  if (c2 < -1.0) {
    reachable = false;
    c2 = -1.0;
  }
  const double s2 = -std::sqrt(1.0 - c2 * c2);

  // Thigh: with a = l1 + l2 cos(q2), b = l2 sin(q2):
  //   -x = a sin(q1) + b cos(q1),  -z = a cos(q1) - b sin(q1).
  const double a = l1 + l2 * c2;
  const double b = l2 * s2;
  t.s1 = -a * x + b * z;
  t.c1 = -b * x - a * z;
  normalise(t.s1, t.c1);
  t.s12 = t.s1 * c2 + t.c1 * s2;
  t.c12 = t.c1 * c2 - t.s1 * s2;

  q = Eigen::Vector3d(std::atan2(t.s0, t.c0), std::atan2(t.s1, t.c1), -std::acos(c2));
  if (jacobian != nullptr) {
    Eigen::Vector3d p;
    kinematics_from_trig(g, leg, t, p, *jacobian);
  }
  return reachable ? IkResult::Ok : IkResult::OutOfReach;
}

}  // namespace locopush::sim
