// The simulated plant of SPEC section 7: an A1 trunk with massless legs, a box on the ground,
// a compliant head-box contact and obstacles, stepped at a fixed rate, with sensors that
// produce the HAL's frames (hal/types.hpp) on their own clocks. Host code for tests and the
// closed-loop simulator; docs/plant.md describes the models and their parameters.
//
// Frames: world W is x forward at the start, y left, z up, ground plane z = 0. Body B is
// the trunk frame (x forward, y left, z up) at the trunk's centre of mass; the trunk's
// orientation quaternion maps B to W. Leg kinematics: test/sim/plant_legs.hpp.
//
// Use: construct with a PlantConfig (the constructor throws std::invalid_argument when
// config_error() finds a problem), reset(), then per control tick
// set_motor_commands(), step() until the next tick, and read joint_states(), imu(), mocap().
// step() does no heap allocation; all storage is reserved by the constructor.
#pragma once

#include "hal/types.hpp"
#include "test/sim/plant_box.hpp"
#include "test/sim/plant_geometry.hpp"
#include "test/sim/plant_legs.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <vector>

namespace locopush::sim {

using hal::TimeUs;

struct TrunkParams {
  double mass_kg = 12.0;  ///< SRBD lump: trunk plus legs (legs are massless in the plant)
  Eigen::Vector3d inertia_kgm2{0.0168, 0.0565, 0.064};  ///< principal, body axes
  double belly_height_m = 0.057;  ///< trunk origin to its underside, for the after-fall ground
};

/// The actuators as the plant models them (SPEC section 3 limits).
struct MotorParams {
  double tau_max_Nm = 33.5;     ///< the motor torque is clamped to +-tau_max
  double dq_max_radps = 21.0;   ///< swing joints are clamped to it; stance rates are reported
  double q_min_rad[kLegJoints] = {-0.8029, -1.0472, -2.6965};  ///< hip, thigh, calf
  double q_max_rad[kLegJoints] = {0.8029, 4.1888, -0.9163};
  /// Swing legs: each joint is a virtual rotor J q'' = tau - b q' (legs are massless, so
  /// nothing of this reaches the trunk). Small enough to follow a 1 kHz PD within a few ms.
  double swing_inertia_kgm2 = 0.01;
  double swing_damping_Nms = 0.05;
};

struct GroundParams {
  double mu = 0.8;  ///< foot-ground friction
  /// Slip: a foot whose tangential demand exceeds the cone slides (quasi-statically, the leg
  /// being massless) at the speed at which the leg's own joint damping plus this viscosity
  /// takes up the excess force. Keeps the slide finite when the joints have no kd.
  double slip_damping_Nspm = 20.0;
  /// A stance foot needing less knee bend than this is out of reach: it lifts off.
  double min_knee_bend_rad = 0.05;
  /// Ground under the trunk (only met after a fall): spring, damper, horizontal drag.
  double belly_stiffness_Npm = 2.0e4;
  double belly_damping_Nspm = 500.0;
  double belly_drag_Nspm = 200.0;
};

struct HeadParams {
  Eigen::Vector3d offset_body_m{0.25, 0.0, 0.0};  ///< head sphere centre, body frame
  double radius_m = 0.03;
  double stiffness_Npm = 5.0e3;  ///< normal spring (head-box penetration)
  double damping_Nspm = 30.0;    ///< normal damper; the total normal force is clamped >= 0
  double mu = 0.1;               ///< head-box friction
  double stick_speed_mps = 0.02; ///< friction ramps linearly below this sliding speed
};

struct ImuConfig {
  TimeUs period_us = 1000;
  double gyro_noise_std_radps = 0.0;   ///< white, per axis
  double accel_noise_std_mps2 = 0.0;   ///< white, per axis
  TimeUs nan_at_us = -1;         ///< the first sample stamped at or after this carries a NaN
                                 ///< in gyro[0]; -1 = never
  TimeUs stall_from_us = -1;     ///< no samples stamped in [stall_from, stall_until)
  TimeUs stall_until_us = -1;
};

struct MocapConfig {
  TimeUs period_us = 10000;      ///< 100 Hz; samples are taken at t = k * period
  TimeUs latency_us = 10000;     ///< a sample taken at t arrives at t + latency
  double position_noise_std_m = 0.0;  ///< white Gaussian, per axis, both bodies
  TimeUs blackout_from_us = -1;  ///< samples taken in [from, until) are lost
  TimeUs blackout_until_us = -1;
};

struct JointSensorConfig {
  TimeUs period_us = 1000;  ///< motor replies every 1 ms
};

/// Teleports the box once, at a given time (tests contact loss).
struct BoxYank {
  TimeUs at_us = -1;  ///< -1 = never
  double dx_m = 0.0;
  double dy_m = 0.0;
};

/// Where reset() puts things.
struct InitialState {
  double x_m = 0.0;  ///< trunk, world frame
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double stand_height_m = 0.30;  ///< trunk origin above the ground; feet pinned under the hips
  double box_gap_m = 0.0;        ///< head sphere to the box's rear face (0: touching)
  /// Until the first set_motor_commands(), the joints hold the stand pose with these gains.
  double hold_kp = 70.0;
  double hold_kd = 3.0;
};

struct PlantConfig {
  TimeUs step_us = 250;          ///< fixed step; must divide every sensor period, <= 500
  double gravity_mps2 = 9.81;
  LegGeometry legs;
  TrunkParams trunk;
  MotorParams motors;
  GroundParams ground;
  HeadParams head;
  BoxParams box;
  std::vector<Obstacle> obstacles;  ///< copied by the constructor
  JointSensorConfig joints;
  ImuConfig imu;
  MocapConfig mocap;
  BoxYank yank;
  InitialState initial;
  std::uint64_t noise_seed = 1;  ///< one generator for all sensor noise; reset() reseeds it
  double fall_height_m = 0.15;   ///< trunk origin below this: fell
  double fall_tilt_rad = 1.0471975511965976;  ///< body z more than this from vertical: fell
};

/// nullptr when the configuration is usable, else what is wrong with it.
const char* config_error(const PlantConfig& config);

enum class FootMode : std::uint8_t {
  Swing,  ///< in the air; the joints follow the motor commands
  Stick,  ///< pinned at its contact point, force inside the friction cone
  Slip,   ///< on the ground, sliding: tangential force on the cone's edge
};

struct TrunkState {
  Eigen::Vector3d position_w{0.0, 0.0, 0.0};  ///< centre of mass [m]
  Eigen::Quaterniond orientation{1.0, 0.0, 0.0, 0.0};  ///< body to world
  Eigen::Vector3d velocity_w{0.0, 0.0, 0.0};  ///< [m/s]
  Eigen::Vector3d omega_b{0.0, 0.0, 0.0};     ///< angular velocity, body frame [rad/s]
};

struct FootTruth {
  FootMode mode = FootMode::Swing;
  Eigen::Vector3d position_w{0.0, 0.0, 0.0};  ///< foot sphere centre
  Eigen::Vector3d force_w{0.0, 0.0, 0.0};     ///< ground reaction on the robot, last step [N]
  bool out_of_reach = false;     ///< lifted off because the leg could not reach its point
  std::uint32_t touchdowns = 0;
  std::uint32_t liftoffs = 0;
  std::uint32_t slip_steps = 0;  ///< steps spent in Slip
  double slip_distance_m = 0.0;  ///< total distance slid on the ground
};

struct HeadContactTruth {
  bool active = false;         ///< penetration > 0 and the head at the box's height
  BoxFace face = BoxFace::Rear;
  Eigen::Vector2d point_box_m{0.0, 0.0};  ///< contact point on the box, box frame
  double d_m = 0.0;  ///< offset along the touched face: box-frame y on Rear/Front, x on Left/Right
  double penetration_m = 0.0;
  double normal_force_N = 0.0;      ///< >= 0 always (the contact never pulls)
  double tangential_force_N = 0.0;  ///< signed along the face tangent (normal turned +90 deg)
  Eigen::Vector3d force_on_robot_w{0.0, 0.0, 0.0};  ///< the box pushes on the head [N]
  Eigen::Vector3d head_position_w{0.0, 0.0, 0.0};
};

/// Ground truth for metrics and tests; never an input to the firmware.
struct PlantTruth {
  TimeUs time_us = 0;
  TrunkState trunk;
  Eigen::Vector3d specific_force_b{0.0, 0.0, 0.0};  ///< what an ideal accelerometer reads
  FootTruth feet[kLegs];
  double q_rad[hal::kNumJoints] = {};
  double dq_radps[hal::kNumJoints] = {};
  double tau_Nm[hal::kNumJoints] = {};  ///< motor torques applied in the last step (clamped)
  BoxState box;
  BoxFriction box_friction;
  HeadContactTruth head;
  bool collision = false;          ///< the box footprint overlaps an obstacle now
  int colliding_obstacle = -1;     ///< index of the first overlapped obstacle, -1 = none
  bool collided = false;           ///< latched since reset()
  bool fell = false;               ///< latched: trunk too low or tilted too far
  TimeUs fell_at_us = -1;
  std::uint32_t rejected_commands = 0;  ///< non-finite joint commands (applied as zero torque)
  std::uint32_t torque_saturations = 0;  ///< joint-steps in which the torque hit tau_max
  std::uint32_t speed_over_limit_steps = 0;  ///< steps in which a joint exceeded dq_max
  std::uint32_t mocap_samples_lost = 0;  ///< to blackout, or to a full queue
  std::uint32_t imu_samples_stalled = 0;
};

/// What the closed loop needs from a plant (sim::ClosedLoop, the scenarios, the fault tests):
/// motor commands in; joint states, IMU and mocap samples out, on the plant's own clock; the
/// truth for metrics and tests; and the few test hooks the closed-loop tests use. Two
/// implementations: Plant below (the SRBD plant of this file) and sim::MujocoPlant
/// (test/sim/mujoco, a multibody plant on MuJoCo). The firmware never sees which one runs.
class PlantInterface {
 public:
  virtual ~PlantInterface() = default;

  /// Time 0, the robot standing at config().initial, the box in front of it at rest.
  virtual void reset() = 0;
  /// The latest commands, used by every step until replaced (the bus delivers them at 1 kHz).
  virtual void set_motor_commands(const hal::MotorCommands& commands) = 0;
  /// Steps until now_us() >= t_us.
  virtual void run_until(TimeUs t_us) = 0;
  virtual TimeUs now_us() const = 0;
  virtual TimeUs step_us() const = 0;

  /// True (and `out` filled) when a reply set newer than the last one read is there.
  virtual bool joint_states(hal::MotorStates& out) = 0;
  /// True (and `out` filled) when a sample newer than the last one read is there.
  virtual bool imu(hal::ImuSample& out) = 0;
  /// Moves up to `max` poses whose arrival time has come into `out`, oldest first.
  virtual int mocap(hal::MocapPose out[], int max) = 0;

  virtual const PlantTruth& truth() const = 0;
  /// The run's settings (box, obstacles, sensors, initial state) the plant was built with.
  virtual const PlantConfig& config() const = 0;
  /// "srbd" or "mujoco".
  virtual const char* kind() const = 0;

  /// Extra forces held until changed: on the trunk (world frame, at its centre of mass)...
  virtual void set_trunk_external_wrench(const Eigen::Vector3d& force_w,
                                         const Eigen::Vector3d& torque_w) = 0;
  /// ...and on the box (horizontal, through its centre, plus a yaw torque).
  virtual void set_box_external_wrench(const Eigen::Vector2d& force_w, double torque_Nm) = 0;
  /// Teleports the box now by (dx, dy), keeping its velocity.
  virtual void yank_box(double dx_m, double dy_m) = 0;
  /// Puts the box at a planar pose and velocity now (yanks that also turn it).
  virtual void place_box(const BoxState& s) = 0;
};

/// Builds a plant from the run's plant settings (sim::ClosedLoopConfig::make_plant); may
/// throw std::exception, whose what() becomes ClosedLoop::config_error().
using PlantFactory = std::function<std::unique_ptr<PlantInterface>(const PlantConfig&)>;

class Plant final : public PlantInterface {
 public:
  explicit Plant(const PlantConfig& config);

  /// Time 0; trunk at config.initial, standing at rest with the feet pinned under the hips;
  /// box in front (its rear face box_gap_m ahead of the head), at rest; joints commanded to
  /// hold the stand pose; sensors and latched flags cleared, noise reseeded.
  void reset() override;

  /// The latest commands, used by every step until replaced (the bus delivers them at 1 kHz).
  void set_motor_commands(const hal::MotorCommands& commands) override;

  /// One fixed step of config.step_us.
  void step();
  /// Steps until now_us() >= t_us.
  void run_until(TimeUs t_us) override;

  TimeUs now_us() const override { return now_us_; }
  TimeUs step_us() const override { return config_.step_us; }

  /// True (and `out` filled) when a reply set newer than the last one read is there.
  bool joint_states(hal::MotorStates& out) override;
  /// True (and `out` filled) when a sample newer than the last one read is there.
  bool imu(hal::ImuSample& out) override;
  /// Moves up to `max` poses whose arrival time has come into `out`, oldest first; returns
  /// how many. Poses not taken stay queued for the next call.
  int mocap(hal::MocapPose out[], int max) override;

  const PlantTruth& truth() const override { return truth_; }
  const PlantConfig& config() const override { return config_; }
  const char* kind() const override { return "srbd"; }

  /// Joint angles of the stand pose reset() starts from, joint order FR, FL, RR, RL.
  void stand_pose(double q_rad[hal::kNumJoints]) const;
  /// Commands that hold the stand pose with joint PD gains kp, kd.
  hal::MotorCommands stand_hold_commands(double kp, double kd) const;

  // Test hooks. They change the state between steps; sensors pick the change up as it is.
  /// Moves the trunk; every foot becomes Swing, keeping its joint angles.
  void set_trunk_state(const TrunkState& s);
  void set_box_state(const BoxState& s);
  /// Extra forces held until changed: on the trunk (world frame, at the centre of mass)...
  void set_trunk_external_wrench(const Eigen::Vector3d& force_w,
                                 const Eigen::Vector3d& torque_w) override;
  /// ...and on the box (horizontal, through its centre, plus a yaw torque).
  void set_box_external_wrench(const Eigen::Vector2d& force_w, double torque_Nm) override;
  /// Teleports the box now (config.yank does the same at a set time).
  void yank_box(double dx_m, double dy_m) override;
  void place_box(const BoxState& s) override { set_box_state(s); }

 private:
  struct LegState {
    FootMode mode = FootMode::Swing;
    Eigen::Vector3d foot_w{0.0, 0.0, 0.0};      ///< pinned point (Stick/Slip) or FK (Swing)
    Eigen::Vector3d foot_b{0.0, 0.0, 0.0};
    Eigen::Vector3d slip_velocity_w{0.0, 0.0, 0.0};
    Eigen::Vector3d q{0.0, 0.0, 0.0};
    Eigen::Vector3d dq{0.0, 0.0, 0.0};       ///< joint rates (stance: with the foot's slide)
    Eigen::Vector3d dq_held{0.0, 0.0, 0.0};  ///< stance: rates were the foot held still
    Eigen::Vector3d tau{0.0, 0.0, 0.0};
    Eigen::Matrix3d jacobian = Eigen::Matrix3d::Identity();
    /// J^-T, when jacobian_inverse_valid: pin_leg_kinematics computes it with J, and the
    /// stance leg's force balance of the next step (leg_forces) uses it.
    Eigen::Matrix3d jacobian_inverse_t = Eigen::Matrix3d::Identity();
    bool jacobian_inverse_valid = true;
  };

  double motor_torque(int joint, double q, double dq) const;
  void count_saturation(double tau);
  double held_normal_force(int leg, const Eigen::Matrix3d& R) const;
  /// J^-T of the leg's present Jacobian (kept from pin_leg_kinematics, or computed); false when
  /// J is singular.
  bool jacobian_inverse_t(const LegState& L, Eigen::Matrix3d& jt_inv) const;
  void leg_forces(int leg, const Eigen::Matrix3d& R, Eigen::Vector3d& force_w,
                  Eigen::Vector3d& torque_b);
  void head_contact(const Eigen::Matrix3d& R, Eigen::Vector3d& force_w,
                    Eigen::Vector3d& torque_b, Eigen::Vector2d& box_force_w,
                    double& box_torque_Nm);
  void integrate_trunk(const Eigen::Vector3d& force_w, const Eigen::Vector3d& torque_b);
  void update_leg_kinematics(const Eigen::Matrix3d& R);
  bool pin_leg_kinematics(int leg, const Eigen::Matrix3d& R);
  void update_reports();
  void update_reports(const Eigen::Matrix3d& R);
  void sample_sensors();
  void sample_mocap();
  void push_mocap(const hal::MocapPose& pose);

  PlantConfig config_;
  double dt_s_;
  KneeLimit knee_limit_;
  double stand_q_[hal::kNumJoints] = {};
  Eigen::Vector3d inertia_;
  Eigen::Vector3d inertia_inv_;

  TimeUs now_us_ = 0;
  TrunkState trunk_;
  LegState legs_[kLegs];
  BoxState box_;
  hal::MotorCommands commands_;
  Eigen::Vector3d trunk_ext_force_w_{0.0, 0.0, 0.0};
  Eigen::Vector3d trunk_ext_torque_w_{0.0, 0.0, 0.0};
  Eigen::Vector2d box_ext_force_w_{0.0, 0.0};
  double box_ext_torque_Nm_ = 0.0;
  bool yank_done_ = false;
  PlantTruth truth_;

  // Sensors.
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  hal::MotorStates joint_sample_;
  bool joint_sample_new_ = false;
  hal::ImuSample imu_sample_;
  bool imu_sample_new_ = false;
  bool imu_nan_done_ = false;
  TimeUs next_mocap_us_ = 0;
  std::vector<hal::MocapPose> mocap_queue_;  ///< ring buffer, capacity fixed at construction
  int mocap_head_ = 0;
  int mocap_count_ = 0;
};

}  // namespace locopush::sim
