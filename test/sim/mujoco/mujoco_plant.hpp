// The multibody plant: the A1 on MuJoCo (Debian's libmujoco 2.2.2), legs with mass, soft
// contacts, the box as a free body. It meets the firmware exactly as the SRBD plant does
// (sim::PlantInterface: motor commands in; joint states, IMU and mocap out, through the
// simulated HAL backends), so sim::ClosedLoop runs loop::DefaultFirmware unchanged on it.
// Host code; docs/plant.md ("The MuJoCo plant") describes the model, the scene, the contract
// and what differs from the SRBD plant.
//
// The robot comes from an MJCF file (the project's own test/sim/mujoco/a1.xml by default, or
// a user's) that meets the model contract: a free-floating body `trunk` (a child of the
// world), hinge joints {FR,FL,RR,RL}_{hip,thigh,calf}_joint in the Unitree sign convention,
// sphere geoms {FR,FL,RR,RL}_foot and a geom `head` on the trunk. The plant composes the
// scene around it (floor, box, obstacle markers, contact pairs) as MJCF that includes the
// robot file, through MuJoCo's virtual file system. Actuators in the file are disabled: the
// plant applies the motor law as joint torques.
//
// This header does not include MuJoCo's: code that only builds the plant needs no MuJoCo
// include path.
#pragma once

#include "test/sim/plant.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

struct mjModel_;
struct mjData_;

namespace locopush::sim {

/// A model file that cannot be used: it does not load, or it breaks the contract. what() is
/// one line, "FILE: ..." naming what is missing.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The project's own A1 model (test/sim/mujoco/a1.xml in the source tree).
std::string default_a1_model_file();

/// Settings of the MuJoCo plant that the SRBD plant does not have. The rest (box, obstacles,
/// sensors, head friction, ground friction, motor limits, initial state, noise seed, fall
/// limits) come from PlantConfig, as for the SRBD plant.
struct MujocoSettings {
  std::string model_file;  ///< empty: default_a1_model_file()
  TimeUs step_us = 500;    ///< fixed step; must divide every sensor period, <= 500

  // Solver (mjOption). Newton with an elliptic friction cone; see docs/plant.md.
  bool elliptic_cone = true;
  double impratio = 1.0;
  int iterations = 50;
  double tolerance = 1e-10;
  int noslip_iterations = 0;

  // Contact pairs the scene defines (solref = time constant, damping ratio; solimp default).
  double foot_timeconst_s = 0.005;  ///< feet on the floor
  double box_timeconst_s = 0.005;   ///< box pads on the floor
  double head_timeconst_s = 0.01;   ///< head on the box
  double foot_box_mu = 0.5;         ///< a foot that steps against the box
  /// The box rests on pads_per_side^2 small spheres under its footprint (cell centres), so
  /// its friction torque under uniform load is close to the uniform-pressure one of the SRBD
  /// plant (a box geom on a plane would touch at its four corners only).
  int box_pads_per_side = 4;
  double box_pad_radius_m = 0.005;
  /// The pads sit inside the footprint (the outer row at 3/4 of the half depth for 4 per
  /// side), and a box on them alone tips about that row, a quarter early. The footprint's
  /// edges therefore meet the floor too, through a geom this far above the pads' bottoms:
  /// it carries nothing while the box stands flat and takes the load at the edge it tips
  /// about. Negative: the pads alone (the plant before 24 December 2026).
  double box_edge_gap_m = 0.0003;
  /// Diagnostics: lock the box's roll and pitch (slides x, y, z and a hinge about z instead
  /// of a free joint), so that it cannot tip and its pads share the load as under the SRBD
  /// plant's uniform pressure. Off by default: the real box is free.
  bool box_upright = false;
  /// Diagnostics: the box upright (as box_upright) on one central contact with torsional
  /// friction (condim 4, elliptic cone): |(f_t / mu, tau / (mu c))| <= N is the SRBD plant's
  /// ellipsoidal limit surface (c = rotational_friction_arm). Replaces the pads.
  bool box_ellipsoid = false;

  /// A foot in contact whose contact point moves faster than this along the ground is
  /// reported as sliding (FootMode::Slip).
  double slip_speed_mps = 0.01;
};

/// What the MuJoCo plant knows beyond PlantTruth.
struct MujocoStats {
  std::uint32_t warnings = 0;       ///< MuJoCo warnings (contact list full, bad qacc, ...)
  bool unstable = false;            ///< MuJoCo found a non-finite acceleration (latched)
  int max_contacts = 0;             ///< most contacts in one step
  std::uint32_t body_ground_steps = 0;  ///< steps in which a robot geom other than a foot touched the floor
  double robot_mass_kg = 0.0;       ///< the model's total robot mass
  Eigen::Vector3d robot_com_w{0.0, 0.0, 0.0};  ///< whole-robot centre of mass (last step)
  double box_tilt_rad = 0.0;        ///< box z axis from vertical
  double box_z_m = 0.0;             ///< box centre height
  double foot_slide_mps[kLegs] = {};  ///< ground contact point's speed along the floor (0 in the air)
};

class MujocoPlant final : public PlantInterface {
 public:
  /// Loads the robot file, checks the contract, composes and compiles the scene, allocates
  /// everything. Throws ModelError for a bad model file, std::invalid_argument for bad
  /// settings.
  MujocoPlant(const PlantConfig& config, const MujocoSettings& settings);
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  // ---- PlantInterface ----
  void reset() override;
  void set_motor_commands(const hal::MotorCommands& commands) override;
  void run_until(TimeUs t_us) override;
  TimeUs now_us() const override { return now_us_; }
  TimeUs step_us() const override { return settings_.step_us; }
  bool joint_states(hal::MotorStates& out) override;
  bool imu(hal::ImuSample& out) override;
  int mocap(hal::MocapPose out[], int max) override;
  const PlantTruth& truth() const override { return truth_; }
  const PlantConfig& config() const override { return config_; }
  const char* kind() const override { return "mujoco"; }
  void set_trunk_external_wrench(const Eigen::Vector3d& force_w,
                                 const Eigen::Vector3d& torque_w) override;
  void set_box_external_wrench(const Eigen::Vector2d& force_w, double torque_Nm) override;
  void yank_box(double dx_m, double dy_m) override;
  /// The external force of set_box_external_wrench acts at this height above the floor (the
  /// moment about the box's centre is added), not at the box's centre. Negative: the centre.
  void set_box_push_height(double z_m) { box_ext_height_m_ = z_m; }
  void place_box(const BoxState& s) override { set_box_state(s); }

  /// One fixed step of settings().step_us.
  void step();

  const MujocoSettings& settings() const { return settings_; }
  const MujocoStats& stats() const { return stats_; }
  const std::string& model_file() const { return model_file_; }
  /// The scene MJCF the plant compiled (the robot file included by name).
  const std::string& scene_xml() const { return scene_xml_; }

  /// Joint angles of the stand pose reset() starts from, joint order FR, FL, RR, RL.
  void stand_pose(double q_rad[hal::kNumJoints]) const;
  hal::MotorCommands stand_hold_commands(double kp, double kd) const;

  // ---- test hooks (between steps; sensors see the change at the next sample) ----
  /// Trunk pose and twist (position of the trunk frame's origin, world; omega in the body
  /// frame); the joints keep their angles and rates.
  void set_trunk_state(const TrunkState& s);
  /// Joint angles and rates, joint order FR, FL, RR, RL.
  void set_joint_state(const double q_rad[hal::kNumJoints], const double dq_radps[hal::kNumJoints]);
  /// The box's planar pose and velocity, upright; its centre at height z_m (< 0: resting on
  /// the floor, at half its height).
  void set_box_state(const BoxState& s, double z_m = -1.0);
  /// Foot sphere centre of a leg in the trunk frame, by MuJoCo's kinematics of the model at
  /// joint angles q (the plant's state is left as it was).
  Eigen::Vector3d foot_position_body(int leg, const Eigen::Vector3d& q);

 private:
  void load(const PlantConfig& config);
  double motor_torque(int joint, double q, double dq) const;
  Eigen::Vector3d imu_point_velocity_w() const;
  /// The box's pose and twist in MuJoCo's state (free joint, or the upright box's four joints).
  void write_box(const Eigen::Vector3d& p_w, double yaw, const Eigen::Vector3d& v_w, double yaw_rate);
  void read_box(Eigen::Vector3d& p_w, Eigen::Quaterniond& q, Eigen::Vector3d& v_w, Eigen::Vector3d& omega_w) const;
  void update_truth(const Eigen::Vector3d& imu_velocity_before_w);
  void update_box_and_obstacles();
  void sample_sensors();
  void sample_mocap();
  void push_mocap(const hal::MocapPose& pose);

  PlantConfig config_;
  MujocoSettings settings_;
  std::string model_file_;
  std::string scene_xml_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  double dt_s_ = 0.0;

  // Indices into the compiled scene.
  int trunk_body_ = -1, box_body_ = -1, floor_geom_ = -1, box_shell_geom_ = -1;
  int trunk_qpos_ = 0, trunk_dof_ = 0, box_qpos_ = 0, box_dof_ = 0;
  int joint_qpos_[hal::kNumJoints] = {};
  int joint_dof_[hal::kNumJoints] = {};
  int foot_geom_[kLegs] = {};
  double foot_radius_m_[kLegs] = {};
  int head_geom_ = -1;
  double head_radius_m_ = 0.03;
  Eigen::Vector3d head_offset_b_{0.25, 0.0, 0.0};
  Eigen::Vector3d imu_offset_b_{0.0, 0.0, 0.0};
  int first_pad_geom_ = -1, pad_count_ = 0;
  int box_edges_geom_ = -1;  ///< the footprint that meets the floor on a tilt (-1: none)

  double stand_q_[hal::kNumJoints] = {};
  TimeUs now_us_ = 0;
  hal::MotorCommands commands_;
  double tau_[hal::kNumJoints] = {};
  Eigen::Vector3d trunk_ext_force_w_{0.0, 0.0, 0.0};
  Eigen::Vector3d trunk_ext_torque_w_{0.0, 0.0, 0.0};
  Eigen::Vector2d box_ext_force_w_{0.0, 0.0};
  double box_ext_torque_Nm_ = 0.0;
  double box_ext_height_m_ = -1.0;
  bool yank_done_ = false;
  bool foot_in_contact_[kLegs] = {};
  PlantTruth truth_;
  MujocoStats stats_;

  // Sensors (as the SRBD plant's: same rates, latency, noise, faults).
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  hal::MotorStates joint_sample_;
  bool joint_sample_new_ = false;
  hal::ImuSample imu_sample_;
  bool imu_sample_new_ = false;
  bool imu_nan_done_ = false;
  // The IMU reports the mean specific force since its previous sample (a real accelerometer's
  // anti-aliasing filter does about that): taking the last 0.5 ms step alone would see half of
  // each touch-down's impulse, at random. -1: no previous sample (after a reset or a teleport).
  Eigen::Vector3d imu_velocity_at_sample_w_ = Eigen::Vector3d::Zero();
  std::int64_t imu_sample_us_ = -1;
  TimeUs next_mocap_us_ = 0;
  std::vector<hal::MocapPose> mocap_queue_;
  int mocap_head_ = 0;
  int mocap_count_ = 0;
};

/// The factory ClosedLoopConfig::make_plant takes: builds a MujocoPlant with `settings`.
PlantFactory mujoco_plant_factory(const MujocoSettings& settings);

}  // namespace locopush::sim
