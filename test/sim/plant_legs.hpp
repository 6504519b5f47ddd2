// The plant's own A1 leg kinematics: forward kinematics, Jacobian and inverse kinematics of
// one leg, written from SPEC section 3 and independent of firmware/model on purpose, so that
// a sign or offset error in either is caught by the other in the closed-loop tests.
//
// Conventions (body frame B: x forward, y left, z up; origin at the trunk's centre of mass):
//  - leg order FR, FL, RR, RL; joint order hip, thigh, calf;
//  - the hip joint turns about body +x; the thigh and calf joints turn about the hip-rotated
//    +y axis;
//  - all angles zero: leg straight down, the foot at hip + (0, side * l_abd, -(l_thigh + l_calf));
//  - a positive thigh angle swings the foot backward (-x); the knee bends backward, so calf
//    angles are negative; a positive hip angle swings the foot toward +y (left) on every leg;
//  - "foot" means the centre of the foot sphere, at the end of the calf.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace locopush::sim {

constexpr int kLegs = 4;
constexpr int kLegJoints = 3;

enum Leg : int { kFR = 0, kFL = 1, kRR = 2, kRL = 3 };

/// A1 dimensions (SPEC section 3, from unitree_ros a1_description).
struct LegGeometry {
  double hip_x_m = 0.1805;     ///< |x| of the hip joints from the trunk origin
  double hip_y_m = 0.047;      ///< |y| of the hip joints from the trunk origin
  double abduction_m = 0.0838; ///< hip-to-thigh offset along the hip axis' normal, outward
  double thigh_m = 0.2;
  double calf_m = 0.2;
  double foot_radius_m = 0.02;
};

/// +1 for the front legs, -1 for the rear legs.
constexpr double leg_front_sign(int leg) { return (leg == kFR || leg == kFL) ? 1.0 : -1.0; }
/// +1 for the left legs, -1 for the right legs.
constexpr double leg_side_sign(int leg) { return (leg == kFL || leg == kRL) ? 1.0 : -1.0; }

/// The hip joint's position in the body frame [m].
Eigen::Vector3d hip_position_body(const LegGeometry& g, int leg);

/// Foot centre in the body frame [m] for joint angles q = (hip, thigh, calf) [rad].
Eigen::Vector3d foot_position_body(const LegGeometry& g, int leg, const Eigen::Vector3d& q);

/// d(foot_position_body)/dq, 3x3 [m/rad].
Eigen::Matrix3d foot_jacobian_body(const LegGeometry& g, int leg, const Eigen::Vector3d& q);

/// Foot position and Jacobian together (they share the trigonometry).
void foot_kinematics_body(const LegGeometry& g, int leg, const Eigen::Vector3d& q,
                          Eigen::Vector3d& position, Eigen::Matrix3d& jacobian);

/// Result of inverse kinematics.
enum class IkResult { Ok, OutOfReach };

/// How far a leg may stretch: a foot needing the knee bent less than min_bend_rad is out of
/// reach (near full stretch the Jacobian is singular).
struct KneeLimit {
  explicit KneeLimit(double min_bend_rad) : cos_max(std::cos(min_bend_rad)) {}
  double cos_max;  ///< cos(min_bend_rad), precomputed
};

/// Joint angles that put the foot centre at `foot_body` [m, body frame], with the knee bent
/// backward (calf angle in [-pi, 0]) and the foot below the thigh joint in the leg's plane
/// (the only branch a stance foot uses). OutOfReach when the point is closer to the hip axis
/// than the abduction offset, or when it would need the knee bent less than `knee` allows
/// or folded flat;
/// `q` then holds the nearest reachable angles (always finite). When `jacobian` is given it
/// receives foot_jacobian_body at the returned angles (computed from the same trigonometry).
IkResult leg_inverse_kinematics(const LegGeometry& g, int leg, const Eigen::Vector3d& foot_body,
                                const KneeLimit& knee, Eigen::Vector3d& q,
                                Eigen::Matrix3d* jacobian = nullptr);

}  // namespace locopush::sim
