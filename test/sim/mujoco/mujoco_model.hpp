// The MuJoCo plant's model handling: the contract a robot file must meet, and the scene MJCF
// the plant composes around it. Host code (test/sim/mujoco only; MuJoCo's header is included
// here and nowhere outside test/sim/mujoco).
#pragma once

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "test/sim/plant_geometry.hpp"
#include "test/sim/plant_legs.hpp"

namespace locopush::sim::mj {

/// Names of the contract: joint j of leg l is kJointNames[3 l + j].
extern const char* const kJointNames[12];
extern const char* const kFootNames[4];
inline constexpr const char* kTrunkBody = "trunk";
inline constexpr const char* kHeadGeom = "head";
inline constexpr const char* kImuSite = "imu";  ///< optional: the IMU's place on the trunk

// Names the scene gives its own elements.
inline constexpr const char* kFloorGeom = "locopush_floor";
inline constexpr const char* kBoxBody = "locopush_box";
inline constexpr const char* kBoxShellGeom = "locopush_box_shell";
inline constexpr const char* kBoxPadPrefix = "locopush_box_pad_";
inline constexpr const char* kBoxEdgesGeom = "locopush_box_edges";
inline constexpr const char* kSceneFileName = "locopush_scene.xml";

/// What is wrong with a robot model (compiled from the robot file alone) against the
/// contract: one entry per problem, empty when it meets it. Besides the names and types it
/// checks, at all joint angles zero, that each leg's hip sits in its own quarter of the trunk
/// (front/rear, left/right) with its foot below it, and the sign convention: a small positive
/// hip angle moves the foot toward +y, a positive thigh or calf angle toward -x.
std::vector<std::string> contract_violations(const mjModel* m);

/// One line: "FILE: breaks the model contract: A; B; C".
std::string contract_message(const std::string& file, const std::vector<std::string>& problems);

/// The scene around the robot file.
struct SceneSpec {
  std::string robot_include;  ///< the <include file=...> (the robot file's name in its directory)
  double ground_mu = 0.8;     ///< feet on the floor
  double foot_box_mu = 0.5;
  double head_mu = 0.1;
  double foot_timeconst_s = 0.005;
  double box_timeconst_s = 0.005;
  double head_timeconst_s = 0.01;
  // The box.
  double box_mass_kg = 5.0;
  double box_depth_m = 0.4, box_width_m = 0.4, box_height_m = 0.4;
  double box_mu = 0.5;
  int pads_per_side = 4;
  bool box_upright = false;  ///< slides x, y, z and a hinge z in place of the free joint
  /// One central pad with torsional friction mu * torsion_arm_m (condim 4) instead of the grid.
  bool box_ellipsoid = false;
  double torsion_arm_m = 0.153;
  double pad_radius_m = 0.005;
  /// The box's footprint as a thin box geom whose base sits edge_gap_m above the pads'
  /// bottoms: it touches the floor only once the box tilts, at its edges, where a real box
  /// tips. Negative: no such geom (the pads alone). Not with box_ellipsoid.
  double edge_gap_m = 0.0003;
  std::vector<Obstacle> obstacles;  ///< markers only: they collide with nothing
};

/// The scene MJCF: it includes the robot file, adds the floor, the box (a free body with a
/// shell the robot touches and pads under it that touch the floor) and the obstacle markers,
/// and the explicit contact pairs (feet-floor, feet-box, head-box, pads-floor) with their
/// friction and stiffness. The plant turns the feet's and the head's own collisions off after
/// compiling, so those pairs are their only contacts.
std::string compose_scene_xml(const SceneSpec& s);

}  // namespace locopush::sim::mj
