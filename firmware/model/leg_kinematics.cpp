#include "firmware/model/leg_kinematics.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "firmware/model/angles.hpp"

namespace locopush::model {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kThigh_m = a1::kThighLength_m;
constexpr double kCalf_m = a1::kCalfLength_m;

/// Slack on the squared-distance reachability tests [m^2]: lets a target that FK put exactly
/// on a boundary (leg plane through the hip axis, fully stretched leg) survive rounding. A
/// target accepted through the slack is off by at most ~1e-11 m.
constexpr double kReachTolerance_m2 = 1e-12;

/// Slack on the joint-limit tests inside IK [rad]; accepted angles are clamped onto the limit.
/// Moving a joint by this much moves the foot by less than 0.5e-9 m.
constexpr double kIkLimitTolerance_rad = 1e-9;

/// Centre of the thigh range. Wrapping thigh angles into [centre - pi, centre + pi) splits the
/// unreachable 60 degree gap of the range, so no admissible angle sits on the wrap boundary.
constexpr double kThighCentre_rad = 0.5 * (a1::kThighLimits.min_rad + a1::kThighLimits.max_rad);

/// Foot relative to the thigh joint in the leg plane: the frame after the abduction rotation,
/// x along body x, z along the rotated z axis (down the straight leg is -z).
struct LegPlanePoint {
  double x_m;
  double z_m;
  double sin_knee, cos_knee;  ///< of the calf's direction, which the Jacobian reuses
};

LegPlanePoint leg_plane_foot(double q_thigh_rad, double q_calf_rad) {
  const double knee_rad = q_thigh_rad + q_calf_rad;  // calf direction relative to straight down
  const double s12 = std::sin(knee_rad);
  const double c12 = std::cos(knee_rad);
  return {-kThigh_m * std::sin(q_thigh_rad) - kCalf_m * s12, -kThigh_m * std::cos(q_thigh_rad) - kCalf_m * c12,
          s12, c12};
}

/// Signed abduction offset: the thigh joint sits this far along the rotated y axis [m].
double abduction_offset_m(Leg leg) { return side_sign(leg) * a1::kAbductionOffset_m; }

/// The foot in the hip frame: the leg-plane point (x, abduction offset, z) rotated about x by
/// the hip angle, with the pieces the Jacobian reuses (one set of sines and cosines for both).
struct FootPointHip {
  LegPlanePoint plane;
  double c0, s0;  ///< cos, sin of the hip angle
  Vector3d position_m;
};

FootPointHip foot_point_hip(Leg leg, const Vector3d& q_rad) {
  FootPointHip f;
  f.plane = leg_plane_foot(q_rad(1), q_rad(2));
  const double abd_m = abduction_offset_m(leg);
  f.c0 = std::cos(q_rad(0));
  f.s0 = std::sin(q_rad(0));
  f.position_m = {f.plane.x_m, f.c0 * abd_m - f.s0 * f.plane.z_m, f.s0 * abd_m + f.c0 * f.plane.z_m};
  return f;
}

Matrix3d jacobian_at(const FootPointHip& f) {
  const double c = f.c0;
  const double s = f.s0;
  const double y_m = f.position_m.y();  // foot in the hip frame
  const double z_m = f.position_m.z();

  // Leg-plane derivatives: d(x, z)/d(thigh) = (z, -x); d(x, z)/d(calf) = lc (-cos, sin)(knee).
  const double dx_dthigh = f.plane.z_m;
  const double dz_dthigh = -f.plane.x_m;
  const double dx_dcalf = -kCalf_m * f.plane.cos_knee;
  const double dz_dcalf = kCalf_m * f.plane.sin_knee;

  Matrix3d jacobian;
  // clang-format off
  // Hip: rotation about x moves the foot along x_axis × p = (0, -z, y).
  // Thigh, calf: leg-plane motion, with the plane's z axis rotated to (0, -s, c).
  jacobian << 0.0, dx_dthigh, dx_dcalf,
              -z_m, -s * dz_dthigh, -s * dz_dcalf,
              y_m, c * dz_dthigh, c * dz_dcalf;
  // clang-format on
  return jacobian;
}

double clamp_angle(double q_rad, JointLimits limits) {
  if (std::isnan(q_rad)) q_rad = 0.0;
  return std::clamp(q_rad, limits.min_rad, limits.max_rad);
}

bool within(double q_rad, JointLimits limits, double tolerance_rad) {
  return std::isfinite(q_rad) && q_rad >= limits.min_rad - tolerance_rad &&
         q_rad <= limits.max_rad + tolerance_rad;
}

bool within_limits_by(const Vector3d& q_rad, double tolerance_rad) {
  for (int j = 0; j < kJointsPerLeg; ++j) {
    if (!within(q_rad(j), a1::kJointLimits[j], tolerance_rad)) return false;
  }
  return true;
}

}  // namespace

const char* to_string(IkStatus status) {
  switch (status) {
    case IkStatus::Ok: return "Ok";
    case IkStatus::OutOfReach: return "OutOfReach";
    case IkStatus::OutsideJointLimits: return "OutsideJointLimits";
    case IkStatus::NonFiniteInput: return "NonFiniteInput";
  }
  return "Unknown";
}

bool all_finite(const Vector3d& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

Vector3d hip_position_body(Leg leg) {
  return {fore_sign(leg) * a1::kHipOffsetX_m, side_sign(leg) * a1::kHipOffsetY_m, 0.0};
}

Vector3d foot_position_hip(Leg leg, const Vector3d& q_rad) {
  return foot_point_hip(leg, q_rad).position_m;
}

Vector3d foot_position_body(Leg leg, const Vector3d& q_rad) {
  return hip_position_body(leg) + foot_position_hip(leg, q_rad);
}

Matrix3d foot_jacobian(Leg leg, const Vector3d& q_rad) {
  return jacobian_at(foot_point_hip(leg, q_rad));
}

FootKinematics foot_kinematics(Leg leg, const Vector3d& q_rad) {
  const FootPointHip f = foot_point_hip(leg, q_rad);
  return {hip_position_body(leg) + f.position_m, jacobian_at(f)};
}

LegLinks leg_links(Leg leg, const Vector3d& q_rad) {
  const double fore = fore_sign(leg), side = side_sign(leg);
  const double c0 = std::cos(q_rad(0)), s0 = std::sin(q_rad(0));
  const double c1 = std::cos(q_rad(1)), s1 = std::sin(q_rad(1));
  const double c12 = std::cos(q_rad(1) + q_rad(2)), s12 = std::sin(q_rad(1) + q_rad(2));
  Matrix3d R0;
  // clang-format off
  R0 << 1.0, 0.0, 0.0,
        0.0, c0, -s0,
        0.0, s0, c0;
  const auto about_y = [](double c, double s) {
    Matrix3d R;
    R << c, 0.0, s,
         0.0, 1.0, 0.0,
         -s, 0.0, c;
    return R;
  };
  // clang-format on
  LegLinks L;
  L.rotation[0] = R0;
  L.rotation[1] = R0 * about_y(c1, s1);
  L.rotation[2] = R0 * about_y(c12, s12);
  L.rotation[3] = L.rotation[2];
  L.origin[0] = Vector3d::Zero();
  L.origin[1] = R0 * Vector3d(0.0, abduction_offset_m(leg), 0.0);
  L.origin[2] = L.origin[1] + L.rotation[1] * Vector3d(0.0, 0.0, -kThigh_m);
  L.axis[0] = Vector3d::UnitX();
  L.axis[1] = R0.col(1);
  L.axis[2] = R0.col(1);
  // The URDF mirrors the front right leg's links: the hip's x with the leg's end, both y with its side.
  L.com[0] = R0 * Vector3d(fore * a1::kHipCom_FR.x_m, -side * a1::kHipCom_FR.y_m, a1::kHipCom_FR.z_m);
  L.com[1] = L.origin[1] + L.rotation[1] * Vector3d(a1::kThighCom_FR.x_m, -side * a1::kThighCom_FR.y_m, a1::kThighCom_FR.z_m);
  L.com[2] = L.origin[2] + L.rotation[2] * Vector3d(a1::kCalfCom.x_m, a1::kCalfCom.y_m, a1::kCalfCom.z_m);
  L.com[3] = L.origin[2] + L.rotation[2] * Vector3d(0.0, 0.0, -kCalf_m);
  return L;
}

Vector3d leg_gravity_torque(const LegLinks& L, const Vector3d& g_body_mps2) {
  // Q_k = a_k . sum over the links joint k carries (links k.. 3) of (p_i - o_k) x m_i g.
  Vector3d Q;
  for (int k = 0; k < kJointsPerLeg; ++k) {
    Vector3d moment = Vector3d::Zero();
    for (int i = k; i < LegLinks::kLinks; ++i) moment += (L.com[i] - L.origin[k]).cross(a1::kLinkMass_kg[i] * g_body_mps2);
    Q(k) = L.axis[k].dot(moment);
  }
  return Q;
}

Vector3d leg_gravity_torque(Leg leg, const Vector3d& q_rad, const Vector3d& g_body_mps2) {
  return leg_gravity_torque(leg_links(leg, q_rad), g_body_mps2);
}

namespace {

/// Link i's inertia about its centre of mass in its own frame, the front right leg's mirrored.
Matrix3d link_inertia(Leg leg, int i) {
  const double* c = a1::kLinkInertia_FR_kgm2[i];
  const double sy = i <= 1 ? -side_sign(leg) : 1.0;  // the hip's and thigh's y mirror with the side
  const double sx = i == 0 ? fore_sign(leg) : 1.0;   // the hip's x with the end
  Matrix3d I;
  // clang-format off
  I << c[0], sx * sy * c[3], sx * c[4],
       sx * sy * c[3], c[1], sy * c[5],
       sx * c[4], sy * c[5], c[2];
  // clang-format on
  return I;
}

}  // namespace

LegMotion leg_motion(Leg leg, const LegLinks& L, const Vector3d& dq_radps) {
  LegMotion m;
  m.momentum = a1::kRotorInertia_kgm2 * dq_radps;
  m.kinetic_energy_J = 0.5 * a1::kRotorInertia_kgm2 * dq_radps.squaredNorm();
  m.first_moment_kgm.setZero();
  m.linear_momentum_kgmps.setZero();
  const Vector3d hip = hip_position_body(leg);
  Vector3d omega = Vector3d::Zero();
  for (int i = 0; i < LegLinks::kLinks; ++i) {
    const int joints = std::min(i, kJointsPerLeg - 1) + 1;  // the joints that carry link i
    Vector3d columns[kJointsPerLeg];
    Vector3d v = Vector3d::Zero();
    if (i < kJointsPerLeg) omega += dq_radps(i) * L.axis[i];  // the foot turns with the calf
    for (int k = 0; k < joints; ++k) {
      columns[k] = L.axis[k].cross(L.com[i] - L.origin[k]);
      v += dq_radps(k) * columns[k];
    }
    const Vector3d spin = L.rotation[i] * (link_inertia(leg, i) * (L.rotation[i].transpose() * omega));
    const double mass = a1::kLinkMass_kg[i];
    for (int k = 0; k < joints; ++k) m.momentum(k) += mass * columns[k].dot(v) + L.axis[k].dot(spin);
    m.kinetic_energy_J += 0.5 * (mass * v.squaredNorm() + omega.dot(spin));
    m.first_moment_kgm += mass * (hip + L.com[i]);
    m.linear_momentum_kgmps += mass * v;
  }
  return m;
}

Vector3d joint_torque_from_foot_force(const Matrix3d& jacobian, const Vector3d& f_foot_N) {
  return jacobian.transpose() * f_foot_N;
}

Vector3d joint_torque_from_foot_force(Leg leg, const Vector3d& q_rad, const Vector3d& f_foot_N) {
  return joint_torque_from_foot_force(foot_jacobian(leg, q_rad), f_foot_N);
}

Vector3d stance_torque_from_grf(const Matrix3d& jacobian, const Vector3d& f_grf_N) {
  return joint_torque_from_foot_force(jacobian, -f_grf_N);
}

Vector3d stance_torque_from_grf(Leg leg, const Vector3d& q_rad, const Vector3d& f_grf_N) {
  return stance_torque_from_grf(foot_jacobian(leg, q_rad), f_grf_N);
}

namespace {

/// The cofactors of J (C(i, j) = (-1)^(i+j) times the minor of J(i, j)) and det J, expanded
/// along the first column: J^-1 = C^T / det, J^-T = C / det.
struct Adjugate {
  Matrix3d cofactor;
  double det;
};

Adjugate adjugate(const Matrix3d& J) {
  Adjugate a;
  Matrix3d& C = a.cofactor;
  C(0, 0) = J(1, 1) * J(2, 2) - J(2, 1) * J(1, 2);
  C(1, 0) = J(2, 1) * J(0, 2) - J(0, 1) * J(2, 2);
  C(2, 0) = J(0, 1) * J(1, 2) - J(1, 1) * J(0, 2);
  C(0, 1) = J(2, 0) * J(1, 2) - J(1, 0) * J(2, 2);
  C(1, 1) = J(0, 0) * J(2, 2) - J(2, 0) * J(0, 2);
  C(2, 1) = J(1, 0) * J(0, 2) - J(0, 0) * J(1, 2);
  C(0, 2) = J(1, 0) * J(2, 1) - J(2, 0) * J(1, 1);
  C(1, 2) = J(2, 0) * J(0, 1) - J(0, 0) * J(2, 1);
  C(2, 2) = J(0, 0) * J(1, 1) - J(1, 0) * J(0, 1);
  a.det = J(0, 0) * C(0, 0) + J(1, 0) * C(1, 0) + J(2, 0) * C(2, 0);
  return a;
}

}  // namespace

bool foot_force_from_joint_torque(const Matrix3d& jacobian, const Vector3d& tau_Nm, double min_abs_det,
                                  Vector3d& f_foot_N) {
  const Adjugate a = adjugate(jacobian);
  // isgreater: false for a NaN, without the invalid-operation flag a plain > would raise.
  if (!std::isgreater(std::fabs(a.det), min_abs_det)) return false;
  f_foot_N = (a.cofactor * tau_Nm) / a.det;
  return true;
}

bool joint_rates_from_foot_velocity(const Matrix3d& jacobian, const Vector3d& v_foot_mps, double min_abs_det,
                                    Vector3d& dq_radps) {
  const Adjugate a = adjugate(jacobian);
  if (!std::isgreater(std::fabs(a.det), min_abs_det)) return false;
  dq_radps = (a.cofactor.transpose() * v_foot_mps) / a.det;
  return true;
}

IkStatus inverse_kinematics(Leg leg, const Vector3d& p_foot_body_m, Vector3d& q_rad) {
  if (!all_finite(p_foot_body_m)) return IkStatus::NonFiniteInput;
  const Vector3d p = p_foot_body_m - hip_position_body(leg);  // hip frame
  const double abd_m = abduction_offset_m(leg);

  // Abduction. Seen along x, the foot is the leg-plane point (abd, z_plane) rotated by the hip
  // angle, so y^2 + z^2 = abd^2 + z_plane^2. Closer to the hip axis than abd is unreachable.
  const double z_plane_sq = p.y() * p.y() + p.z() * p.z() - abd_m * abd_m;
  if (z_plane_sq < -kReachTolerance_m2) return IkStatus::OutOfReach;
  const double z_plane_abs = std::sqrt(std::max(z_plane_sq, 0.0));

  // Knee. The thigh-joint-to-foot distance in the leg plane fixes the calf angle (law of
  // cosines); the knee-backward branch is the negative one.
  const double reach_sq = p.x() * p.x() + z_plane_abs * z_plane_abs;
  const double longest_sq = (kThigh_m + kCalf_m) * (kThigh_m + kCalf_m);
  const double shortest_sq = (kThigh_m - kCalf_m) * (kThigh_m - kCalf_m);
  if (reach_sq > longest_sq + kReachTolerance_m2 || reach_sq < shortest_sq - kReachTolerance_m2) {
    return IkStatus::OutOfReach;
  }
  const double cos_calf =
      (reach_sq - kThigh_m * kThigh_m - kCalf_m * kCalf_m) / (2.0 * kThigh_m * kCalf_m);
  const double q_calf = -std::acos(std::clamp(cos_calf, -1.0, 1.0));
  if (!within(q_calf, a1::kCalfLimits, kIkLimitTolerance_rad)) return IkStatus::OutsideJointLimits;

  // Thigh. With the calf fixed the leg is a rigid link of length D at angle phi from the thigh:
  // (x, z_plane) = -D (sin(thigh + phi), cos(thigh + phi)).
  const double phi_rad =
      std::atan2(kCalf_m * std::sin(q_calf), kThigh_m + kCalf_m * std::cos(q_calf));

  // Two abduction solutions: the foot below the thigh axis in the leg plane (the standing
  // branch, tried first) or above it. Within the limits at most these two exist: the calf is
  // unique on its branch and the hip and thigh ranges are shorter than a full turn.
  const double z_plane_candidates[2] = {-z_plane_abs, z_plane_abs};
  for (const double z_plane : z_plane_candidates) {
    const double q_hip = unwrap_near(std::atan2(p.z(), p.y()) - std::atan2(z_plane, abd_m), 0.0);
    const double q_thigh = unwrap_near(std::atan2(-p.x(), -z_plane) - phi_rad, kThighCentre_rad);
    const Vector3d q(q_hip, q_thigh, q_calf);
    if (within_limits_by(q, kIkLimitTolerance_rad)) {
      q_rad = clamp_to_limits(q);
      return IkStatus::Ok;
    }
  }
  return IkStatus::OutsideJointLimits;
}

bool within_limits(const Vector3d& q_rad) { return within_limits_by(q_rad, 0.0); }

Vector3d clamp_to_limits(const Vector3d& q_rad) {
  return {clamp_angle(q_rad(0), a1::kHipLimits), clamp_angle(q_rad(1), a1::kThighLimits),
          clamp_angle(q_rad(2), a1::kCalfLimits)};
}

Vector3d stand_foot_position_body(Leg leg, double stand_height_m) {
  return hip_position_body(leg) +
         Vector3d(0.0, abduction_offset_m(leg), -(stand_height_m - a1::kFootRadius_m));
}

}  // namespace locopush::model
