// Unitree A1 parameters: geometry, joint limits, actuator limits and mass properties.
//
// Source: unitree_ros `a1_description` (xacro/const.xacro), as adopted by the locopush spec.
// The SRBD values are the lumped ones DRCL uses for its convex MPC.
//
// Leg and joint order everywhere in locopush: FR, FL, RR, RL, and within a leg hip (abduction),
// thigh, calf. Joint j of leg l sits at flat index 3*l + j (see joint_index).
#pragma once

#include <cstdint>

#include "hal/a1_ranges.hpp"
#include "hal/types.hpp"

namespace locopush::model {

enum class Leg : std::uint8_t { FR = 0, FL = 1, RR = 2, RL = 3 };
enum class Joint : std::uint8_t { Hip = 0, Thigh = 1, Calf = 2 };

inline constexpr int kNumLegs = hal::kNumLegs;
inline constexpr int kJointsPerLeg = hal::kJointsPerLeg;
inline constexpr int kNumJoints = hal::kNumJoints;

inline constexpr Leg kAllLegs[kNumLegs] = {Leg::FR, Leg::FL, Leg::RR, Leg::RL};

constexpr int leg_index(Leg leg) { return static_cast<int>(leg); }

/// Position of a joint in the flat 12-joint vector (motor commands, joint states).
constexpr int joint_index(Leg leg, Joint joint) {
  return leg_index(leg) * kJointsPerLeg + static_cast<int>(joint);
}

/// +1 for the left legs (FL, RL), -1 for the right legs: the sign of the leg's y offsets.
constexpr double side_sign(Leg leg) { return (leg == Leg::FL || leg == Leg::RL) ? 1.0 : -1.0; }

/// +1 for the front legs (FR, FL), -1 for the rear legs: the sign of the hip's x offset.
constexpr double fore_sign(Leg leg) { return (leg == Leg::FR || leg == Leg::FL) ? 1.0 : -1.0; }

constexpr const char* to_string(Leg leg) {
  switch (leg) {
    case Leg::FR: return "FR";
    case Leg::FL: return "FL";
    case Leg::RR: return "RR";
    case Leg::RL: return "RL";
  }
  return "??";
}

/// Closed interval of admissible joint angles.
struct JointLimits {
  double min_rad;
  double max_rad;
};

/// Principal moments of inertia about the body axes (products of inertia neglected).
struct PrincipalInertia {
  double xx_kgm2;
  double yy_kgm2;
  double zz_kgm2;
};

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;

/// Standard gravity as used by the MPC models [m/s^2].
inline constexpr double kGravity_mps2 = 9.81;

namespace a1 {

// ---- Geometry -------------------------------------------------------------------------------
// Body frame: origin at the trunk origin, x forward, y left, z up. The hip (abduction) joint of
// leg l sits at (fore_sign(l) * kHipOffsetX_m, side_sign(l) * kHipOffsetY_m, 0).

inline constexpr double kHipOffsetX_m = 0.1805;  ///< trunk origin to hip joint, along x
inline constexpr double kHipOffsetY_m = 0.047;   ///< trunk origin to hip joint, along y
/// Hip joint to thigh joint along the abduction-rotated y axis, outward (URDF "thigh_offset").
inline constexpr double kAbductionOffset_m = 0.0838;
inline constexpr double kThighLength_m = 0.2;  ///< thigh joint to knee (calf joint)
inline constexpr double kCalfLength_m = 0.2;   ///< knee to the centre of the foot sphere
/// Radius of the foot sphere. Kinematics works with the sphere's centre; the contact point on
/// flat ground is kFootRadius_m below it.
inline constexpr double kFootRadius_m = 0.02;

// ---- Joint and actuator limits --------------------------------------------------------------
// Written once, in hal/a1_ranges.hpp (the bus checks commands against the same doubles).
inline constexpr JointLimits kHipLimits = {hal::a1::kJointMin_rad[0], hal::a1::kJointMax_rad[0]};
inline constexpr JointLimits kThighLimits = {hal::a1::kJointMin_rad[1], hal::a1::kJointMax_rad[1]};
inline constexpr JointLimits kCalfLimits = {hal::a1::kJointMin_rad[2], hal::a1::kJointMax_rad[2]};

/// Angle limits indexed by Joint (hip, thigh, calf); the same for every leg.
inline constexpr JointLimits kJointLimits[kJointsPerLeg] = {kHipLimits, kThighLimits, kCalfLimits};

inline constexpr double kMaxJointTorque_Nm = hal::a1::kMaxJointTorque_Nm;
inline constexpr double kMaxJointSpeed_radps = hal::a1::kMaxJointSpeed_radps;

// ---- Mass properties ------------------------------------------------------------------------

inline constexpr double kTrunkMass_kg = 6.0;
inline constexpr double kHipMass_kg = 0.696;
inline constexpr double kThighMass_kg = 1.013;
inline constexpr double kCalfMass_kg = 0.166;
inline constexpr double kFootMass_kg = 0.06;
inline constexpr double kLegMass_kg = kHipMass_kg + kThighMass_kg + kCalfMass_kg + kFootMass_kg;
/// Sum of the links (13.74 kg): what the feet carry when the robot stands.
inline constexpr double kTotalMass_kg = kTrunkMass_kg + kNumLegs * kLegMass_kg;

/// A link's centre of mass in its own joint's frame [m], as the URDF gives it for the front
/// right leg (FR_*). The other legs mirror it: the hip link's x with fore_sign (x_l =
/// fore_sign(l) * x_FR), the hip's and the thigh's y with the side (y_l = -side_sign(l) * y_FR).
/// Frames: the hip link's at the hip joint, the thigh's at the thigh joint (kAbductionOffset_m
/// out along the hip's y), the calf's at the knee (kThighLength_m down the thigh); the foot
/// (a point mass) sits kCalfLength_m down the calf.
struct LinkCom {
  double x_m, y_m, z_m;
};
inline constexpr LinkCom kTrunkCom = {0.0, 0.0041, -0.0005};  ///< from the trunk origin
inline constexpr LinkCom kHipCom_FR = {-0.003311, -0.000635, 3.1e-05};
inline constexpr LinkCom kThighCom_FR = {-0.003237, 0.022327, -0.027326};
inline constexpr LinkCom kCalfCom = {0.006435, 0.0, -0.107388};

/// The whole robot's centre of mass across the trunk's axes, from the trunk origin [m]: the
/// trunk link's offset weighted by its share of the mass. The legs mirror each other across
/// both axes (to a few tenths of a millimetre standing), so they add nothing here; the trunk's
/// 4.1 mm to the left puts the robot's centre 1.8 mm left of the origin. The height is left
/// out: along gravity it makes no moment with the trunk level.
inline constexpr double kComOffsetX_m = kTrunkMass_kg * kTrunkCom.x_m / kTotalMass_kg;
inline constexpr double kComOffsetY_m = kTrunkMass_kg * kTrunkCom.y_m / kTotalMass_kg;

/// Hip, thigh, calf, foot: masses, and inertias about the centres of mass in the link frames
/// as the URDF gives them for the front right leg (xx, yy, zz, xy, xz, yz). The mirrored legs
/// flip the products as their centres of mass flip: xy and yz with the side, xy and xz with
/// the end for the hip link.
inline constexpr double kLinkMass_kg[4] = {kHipMass_kg, kThighMass_kg, kCalfMass_kg, kFootMass_kg};
inline constexpr double kLinkInertia_FR_kgm2[4][6] = {
    {0.000469246, 0.00080749, 0.000552929, 9.409e-06, -3.42e-07, 4.66e-07},
    {0.005529065, 0.005139339, 0.001367788, -4.825e-06, 0.000343869, -2.2448e-05},
    {0.002997972, 0.003014022, 3.2426e-05, 0.0, -0.000141163, 0.0},
    {9.6e-06, 9.6e-06, 9.6e-06, 0.0, 0.0, 0.0}};
/// Each joint's rotor inertia through its gearbox [kg m^2] (the simulator's A1 model's armature,
/// this project's estimate: the URDF has none).
inline constexpr double kRotorInertia_kgm2 = 0.005;

/// Dry (Coulomb) friction of each joint [N m]: the URDF's <dynamics friction="0.2">. The
/// motors' reported torque includes the part that only overcomes it.
inline constexpr double kJointFriction_Nm = 0.2;

/// Trunk alone, about its centre of mass.
inline constexpr PrincipalInertia kTrunkInertia = {0.0159, 0.0378, 0.0457};

/// Single-rigid-body model with the legs lumped into the trunk (DRCL's values).
inline constexpr double kSrbdMass_kg = 12.0;
inline constexpr PrincipalInertia kSrbdInertia = {0.0168, 0.0565, 0.064};

// ---- Standing ---------------------------------------------------------------------------------
// Stand height = height of the trunk origin above flat ground.

inline constexpr double kStandHeightMin_m = 0.28;
inline constexpr double kStandHeightMax_m = 0.30;
inline constexpr double kStandHeightNominal_m = 0.30;

static_assert(kStandHeightMin_m <= kStandHeightNominal_m &&
              kStandHeightNominal_m <= kStandHeightMax_m);
static_assert(kThighLimits.max_rad - kThighLimits.min_rad < 2.0 * kPi,
              "inverse kinematics relies on the thigh range being shorter than a full turn");
static_assert(kCalfLimits.max_rad < 0.0,
              "the A1's knee bends backward only: calf angles are negative");

}  // namespace a1
}  // namespace locopush::model
