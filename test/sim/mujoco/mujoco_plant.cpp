#include "test/sim/mujoco/mujoco_plant.hpp"

#include "test/sim/mujoco/mujoco_model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#ifndef LOCOPUSH_MUJOCO_DEFAULT_MODEL
#define LOCOPUSH_MUJOCO_DEFAULT_MODEL "test/sim/mujoco/a1.xml"
#endif

namespace locopush::sim {

namespace {

constexpr TimeUs kMaxStepUs = 500;
constexpr double kUsPerS = 1.0e6;
constexpr int kMocapQueueSpareSamples = 3;
// Room in MuJoCo's data for contacts and constraint rows (feet, box pads, head, legs or
// trunk on the floor, joint limits and friction loss), far above what a run needs.
constexpr int kMinContacts = 256;
constexpr int kMinConstraintRows = 2048;

// MuJoCo's warnings go here instead of its default handler (which prints and appends to
// MUJOCO_LOG.TXT): counted, the last one kept, no I/O and no heap inside a step.
std::atomic<std::uint32_t> g_warnings{0};
char g_last_warning[256] = "";
void count_warning(const char* msg) {
  ++g_warnings;
  std::strncpy(g_last_warning, msg, sizeof(g_last_warning) - 1);
}

double clamp(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

bool finite_command(const hal::JointCommand& c) {
  return std::isfinite(c.q) && std::isfinite(c.dq) && std::isfinite(c.kp) && std::isfinite(c.kd) &&
         std::isfinite(c.tau_ff);
}

bool in_window(TimeUs t, TimeUs from, TimeUs until) { return from >= 0 && t >= from && t < until; }

Eigen::Quaterniond yaw_quaternion(double yaw) {
  return Eigen::Quaterniond(std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw));
}

std::string one_line(const char* text) {
  std::string s(text);
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};

const char* settings_error(const PlantConfig& c, const MujocoSettings& s) {
  if (s.step_us <= 0 || s.step_us > kMaxStepUs) return "MuJoCo step_us must be in (0, 500]";
  if (c.joints.period_us <= 0 || c.joints.period_us % s.step_us != 0)
    return "joints.period_us must be a positive multiple of the MuJoCo step";
  if (c.imu.period_us <= 0 || c.imu.period_us % s.step_us != 0)
    return "imu.period_us must be a positive multiple of the MuJoCo step";
  if (c.mocap.period_us <= 0 || c.mocap.period_us % s.step_us != 0)
    return "mocap.period_us must be a positive multiple of the MuJoCo step";
  if (c.mocap.latency_us < 0) return "mocap.latency_us must be >= 0";
  if (!(s.impratio >= 1.0) || s.iterations < 1 || !(s.tolerance >= 0.0) || s.noslip_iterations < 0)
    return "MuJoCo solver settings out of range";
  if (!(s.foot_timeconst_s > 0.0) || !(s.box_timeconst_s > 0.0) || !(s.head_timeconst_s > 0.0))
    return "MuJoCo contact time constants must be > 0";
  if (s.box_pads_per_side < 1 || s.box_pads_per_side > 10 || !(s.box_pad_radius_m > 0.0))
    return "box pads: 1..10 per side, radius > 0";
  if (std::isnan(s.box_edge_gap_m) || s.box_edge_gap_m > 0.01)
    return "box edge gap: negative (no edges) or 0..0.01 m";
  if (!(s.slip_speed_mps > 0.0) || !(s.foot_box_mu >= 0.0)) return "slip speed must be > 0, foot-box mu >= 0";
  if (!(c.box.mass_kg > 0.0) || !(c.box.depth_a_m > 0.0) || !(c.box.width_b_m > 0.0) || !(c.box.height_m > 0.0))
    return "box mass and size must be > 0";
  if (!(c.box.mu >= 0.0) || !(c.ground.mu >= 0.0) || !(c.head.mu >= 0.0)) return "friction coefficients must be >= 0";
  return nullptr;
}

}  // namespace

std::string default_a1_model_file() { return LOCOPUSH_MUJOCO_DEFAULT_MODEL; }

MujocoPlant::MujocoPlant(const PlantConfig& config, const MujocoSettings& settings)
    : config_(config), settings_(settings) {
  if (const char* why = settings_error(config_, settings_)) throw std::invalid_argument(why);
  dt_s_ = static_cast<double>(settings_.step_us) / kUsPerS;
  mju_user_warning = count_warning;
  load(config);
  const int per_body = static_cast<int>(config_.mocap.latency_us / config_.mocap.period_us) +
                       kMocapQueueSpareSamples;
  mocap_queue_.resize(static_cast<std::size_t>(hal::kNumMocapBodies * per_body));
  reset();
}

MujocoPlant::~MujocoPlant() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

// ---------------------------------------------------------------------------------------
// Loading: the robot file alone (the contract), then the scene around it.

void MujocoPlant::load(const PlantConfig& config) {
  model_file_ = settings_.model_file.empty() ? default_a1_model_file() : settings_.model_file;
  char err[1024] = "";
  {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(model_file_, ec)) throw ModelError(model_file_ + ": cannot open the file");
    std::unique_ptr<mjModel, ModelDeleter> robot(mj_loadXML(model_file_.c_str(), nullptr, err, sizeof(err)));
    if (!robot) throw ModelError(model_file_ + ": MuJoCo cannot load it: " + one_line(err));
    const std::vector<std::string> problems = mj::contract_violations(robot.get());
    if (!problems.empty()) throw ModelError(mj::contract_message(model_file_, problems));
  }

  const std::filesystem::path file(model_file_);
  mj::SceneSpec spec;
  spec.robot_include = file.filename().string();
  spec.ground_mu = config.ground.mu;
  spec.foot_box_mu = settings_.foot_box_mu;
  spec.head_mu = config.head.mu;
  spec.foot_timeconst_s = settings_.foot_timeconst_s;
  spec.box_timeconst_s = settings_.box_timeconst_s;
  spec.head_timeconst_s = settings_.head_timeconst_s;
  spec.box_mass_kg = config.box.mass_kg;
  spec.box_depth_m = config.box.depth_a_m;
  spec.box_width_m = config.box.width_b_m;
  spec.box_height_m = config.box.height_m;
  spec.box_mu = config.box.mu;
  spec.pads_per_side = settings_.box_pads_per_side;
  spec.box_upright = settings_.box_upright || settings_.box_ellipsoid;
  spec.box_ellipsoid = settings_.box_ellipsoid;
  spec.torsion_arm_m = rotational_friction_arm(config.box.depth_a_m, config.box.width_b_m);
  spec.pad_radius_m = settings_.box_pad_radius_m;
  spec.edge_gap_m = settings_.box_edge_gap_m;
  spec.obstacles = config.obstacles;
  scene_xml_ = mj::compose_scene_xml(spec);

  // The scene lives in MuJoCo's virtual file system under a name in the robot file's
  // directory, so the include and the robot's own relative asset paths resolve as they
  // would for the robot file itself.
  const std::string dir = file.parent_path().string();
  const std::string scene_name = dir.empty() ? mj::kSceneFileName : dir + "/" + mj::kSceneFileName;
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), scene_name.c_str(), static_cast<int>(scene_xml_.size())) != 0) {
    throw ModelError(model_file_ + ": cannot compose the scene (name too long for MuJoCo's file system)");
  }
  std::memcpy(vfs->filedata[vfs->nfile - 1], scene_xml_.data(), scene_xml_.size());
  m_ = mj_loadXML(scene_name.c_str(), vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (m_ == nullptr) throw ModelError(model_file_ + ": the scene around it does not compile: " + one_line(err));

  // Options: ours, whatever the file says.
  mjOption& o = m_->opt;
  o.timestep = dt_s_;
  o.gravity[0] = o.gravity[1] = 0.0;
  o.gravity[2] = -config.gravity_mps2;
  o.integrator = mjINT_EULER;
  o.cone = settings_.elliptic_cone ? mjCONE_ELLIPTIC : mjCONE_PYRAMIDAL;
  o.impratio = settings_.impratio;
  o.solver = mjSOL_NEWTON;
  o.iterations = settings_.iterations;
  o.tolerance = settings_.tolerance;
  o.noslip_iterations = settings_.noslip_iterations;
  o.disableflags |= mjDSBL_ACTUATION;  // the file's actuators: the plant drives the joints
  o.enableflags &= ~mjENBL_OVERRIDE;
  m_->nconmax = std::max(m_->nconmax, kMinContacts);
  m_->njmax = std::max(m_->njmax, kMinConstraintRows);

  trunk_body_ = mj_name2id(m_, mjOBJ_BODY, mj::kTrunkBody);
  trunk_qpos_ = m_->jnt_qposadr[m_->body_jntadr[trunk_body_]];
  trunk_dof_ = m_->jnt_dofadr[m_->body_jntadr[trunk_body_]];
  for (int k = 0; k < hal::kNumJoints; ++k) {
    const int j = mj_name2id(m_, mjOBJ_JOINT, mj::kJointNames[k]);
    joint_qpos_[k] = m_->jnt_qposadr[j];
    joint_dof_[k] = m_->jnt_dofadr[j];
  }
  for (int l = 0; l < kLegs; ++l) {
    foot_geom_[l] = mj_name2id(m_, mjOBJ_GEOM, mj::kFootNames[l]);
    foot_radius_m_[l] = m_->geom_size[3 * foot_geom_[l]];
    // The feet touch only through the scene's pairs.
    m_->geom_contype[foot_geom_[l]] = 0;
    m_->geom_conaffinity[foot_geom_[l]] = 0;
  }
  head_geom_ = mj_name2id(m_, mjOBJ_GEOM, mj::kHeadGeom);
  m_->geom_contype[head_geom_] = 0;
  m_->geom_conaffinity[head_geom_] = 0;
  head_offset_b_ = Eigen::Vector3d(m_->geom_pos[3 * head_geom_], m_->geom_pos[3 * head_geom_ + 1],
                                   m_->geom_pos[3 * head_geom_ + 2]);
  head_radius_m_ = m_->geom_size[3 * head_geom_];  // the bounding sphere's radius for other types
  if (m_->geom_type[head_geom_] != mjGEOM_SPHERE) head_radius_m_ = m_->geom_rbound[head_geom_];
  const int imu = mj_name2id(m_, mjOBJ_SITE, mj::kImuSite);
  if (imu >= 0 && m_->site_bodyid[imu] == trunk_body_) {
    imu_offset_b_ = Eigen::Vector3d(m_->site_pos[3 * imu], m_->site_pos[3 * imu + 1], m_->site_pos[3 * imu + 2]);
  }
  box_body_ = mj_name2id(m_, mjOBJ_BODY, mj::kBoxBody);
  box_qpos_ = m_->jnt_qposadr[m_->body_jntadr[box_body_]];
  box_dof_ = m_->jnt_dofadr[m_->body_jntadr[box_body_]];
  floor_geom_ = mj_name2id(m_, mjOBJ_GEOM, mj::kFloorGeom);
  box_shell_geom_ = mj_name2id(m_, mjOBJ_GEOM, mj::kBoxShellGeom);
  first_pad_geom_ = mj_name2id(m_, mjOBJ_GEOM, (std::string(mj::kBoxPadPrefix) + "0").c_str());
  box_edges_geom_ = mj_name2id(m_, mjOBJ_GEOM, mj::kBoxEdgesGeom);
  if (settings_.box_ellipsoid) settings_.box_upright = true;
  pad_count_ = settings_.box_ellipsoid ? 1 : settings_.box_pads_per_side * settings_.box_pads_per_side;
  for (int k = 0; k < pad_count_; ++k) {  // the pads are consecutive geoms of the box body
    if (m_->geom_bodyid[first_pad_geom_ + k] != box_body_) throw ModelError(model_file_ + ": scene: box pads not found");
  }
  double mass = 0.0;
  for (int b = 0; b < m_->nbody; ++b) {
    if (m_->body_rootid[b] == trunk_body_) mass += m_->body_mass[b];
  }
  stats_.robot_mass_kg = mass;

  d_ = mj_makeData(m_);
  if (d_ == nullptr) throw ModelError(model_file_ + ": MuJoCo cannot allocate its data");

  // The stand pose: feet under the hips (hip angle 0), by the SRBD plant's own leg
  // kinematics (docs/plant.md's convention, which the contract checks the file against).
  const KneeLimit knee(config.ground.min_knee_bend_rad);
  const double foot_drop = config.initial.stand_height_m - config.legs.foot_radius_m;
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d foot_b = hip_position_body(config.legs, leg) +
                                   Eigen::Vector3d(0.0, leg_side_sign(leg) * config.legs.abduction_m, -foot_drop);
    Eigen::Vector3d q;
    if (leg_inverse_kinematics(config.legs, leg, foot_b, knee, q) != IkResult::Ok) {
      throw std::invalid_argument("initial.stand_height_m is out of the legs' reach");
    }
    for (int j = 0; j < kLegJoints; ++j) stand_q_[kLegJoints * leg + j] = q(j);
  }
}

// ---------------------------------------------------------------------------------------
// State setup

void MujocoPlant::reset() {
  const InitialState& init = config_.initial;
  mj_resetData(m_, d_);
  now_us_ = 0;
  rng_.seed(config_.noise_seed);
  unit_normal_.reset();
  g_warnings = 0;

  // The box where the SRBD plant puts it (its rear face box_gap_m ahead of the configured
  // head); the robot behind it so that the model's own head is box_gap_m from the face.
  const Eigen::Vector2d e1(std::cos(init.yaw_rad), std::sin(init.yaw_rad));
  const Eigen::Vector2d e2(-e1.y(), e1.x());
  const double half_a = 0.5 * config_.box.depth_a_m;
  const Eigen::Vector3d& cfg_head = config_.head.offset_body_m;
  const Eigen::Vector2d box_xy = Eigen::Vector2d(init.x_m, init.y_m) +
                                 (cfg_head.x() + config_.head.radius_m + init.box_gap_m + half_a) * e1 +
                                 cfg_head.y() * e2;
  const Eigen::Vector2d robot_xy =
      box_xy - (head_offset_b_.x() + head_radius_m_ + init.box_gap_m + half_a) * e1 - head_offset_b_.y() * e2;

  const Eigen::Quaterniond qy = yaw_quaternion(init.yaw_rad);
  mjtNum* q = d_->qpos;
  q[trunk_qpos_ + 0] = robot_xy.x();
  q[trunk_qpos_ + 1] = robot_xy.y();
  q[trunk_qpos_ + 2] = init.stand_height_m;
  q[trunk_qpos_ + 3] = qy.w();
  q[trunk_qpos_ + 4] = qy.x();
  q[trunk_qpos_ + 5] = qy.y();
  q[trunk_qpos_ + 6] = qy.z();
  for (int k = 0; k < hal::kNumJoints; ++k) q[joint_qpos_[k]] = stand_q_[k];
  // Feet resting on the floor: lift or lower the trunk until the lowest foot sphere touches.
  mj_kinematics(m_, d_);
  double lowest = std::numeric_limits<double>::infinity();
  for (int l = 0; l < kLegs; ++l) lowest = std::min(lowest, d_->geom_xpos[3 * foot_geom_[l] + 2] - foot_radius_m_[l]);
  q[trunk_qpos_ + 2] -= lowest;

  for (int i = 0; i < m_->nv; ++i) d_->qvel[i] = 0.0;
  write_box(Eigen::Vector3d(box_xy.x(), box_xy.y(), 0.5 * config_.box.height_m), init.yaw_rad,
            Eigen::Vector3d::Zero(), 0.0);
  mj_forward(m_, d_);

  commands_ = stand_hold_commands(init.hold_kp, init.hold_kd);
  for (double& t : tau_) t = 0.0;
  trunk_ext_force_w_.setZero();
  trunk_ext_torque_w_.setZero();
  box_ext_force_w_.setZero();
  box_ext_torque_Nm_ = 0.0;
  yank_done_ = false;
  for (bool& c : foot_in_contact_) c = true;
  const double mass = stats_.robot_mass_kg;
  stats_ = MujocoStats{};
  stats_.robot_mass_kg = mass;
  truth_ = PlantTruth{};

  joint_sample_ = hal::MotorStates{};
  joint_sample_new_ = false;
  imu_sample_ = hal::ImuSample{};
  imu_sample_new_ = false;
  imu_nan_done_ = false;
  imu_sample_us_ = -1;
  next_mocap_us_ = 0;
  mocap_head_ = 0;
  mocap_count_ = 0;

  update_truth(imu_point_velocity_w());
  truth_.specific_force_b = truth_.trunk.orientation.conjugate() * Eigen::Vector3d(0.0, 0.0, config_.gravity_mps2);
  sample_sensors();
}

void MujocoPlant::stand_pose(double q_rad[hal::kNumJoints]) const {
  for (int j = 0; j < hal::kNumJoints; ++j) q_rad[j] = stand_q_[j];
}

hal::MotorCommands MujocoPlant::stand_hold_commands(double kp, double kd) const {
  hal::MotorCommands c;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    c.joint[j].q = stand_q_[j];
    c.joint[j].dq = 0.0;
    c.joint[j].kp = kp;
    c.joint[j].kd = kd;
    c.joint[j].tau_ff = 0.0;
  }
  return c;
}

void MujocoPlant::set_motor_commands(const hal::MotorCommands& commands) {
  for (int j = 0; j < hal::kNumJoints; ++j) {
    if (finite_command(commands.joint[j])) {
      commands_.joint[j] = commands.joint[j];
    } else {
      commands_.joint[j] = hal::JointCommand{};  // limp: zero gains, zero torque
      ++truth_.rejected_commands;
    }
  }
}

void MujocoPlant::set_trunk_state(const TrunkState& s) {
  const double n = s.orientation.norm();
  const Eigen::Quaterniond qn = n > 0.0 ? Eigen::Quaterniond(s.orientation.coeffs() / n) : Eigen::Quaterniond::Identity();
  mjtNum* q = d_->qpos;
  for (int i = 0; i < 3; ++i) q[trunk_qpos_ + i] = s.position_w(i);
  q[trunk_qpos_ + 3] = qn.w();
  q[trunk_qpos_ + 4] = qn.x();
  q[trunk_qpos_ + 5] = qn.y();
  q[trunk_qpos_ + 6] = qn.z();
  for (int i = 0; i < 3; ++i) {
    d_->qvel[trunk_dof_ + i] = s.velocity_w(i);
    d_->qvel[trunk_dof_ + 3 + i] = s.omega_b(i);
  }
  mj_forward(m_, d_);
  update_truth(imu_point_velocity_w());
  imu_sample_us_ = -1;
}

void MujocoPlant::set_joint_state(const double q_rad[hal::kNumJoints], const double dq_radps[hal::kNumJoints]) {
  for (int k = 0; k < hal::kNumJoints; ++k) {
    d_->qpos[joint_qpos_[k]] = q_rad[k];
    d_->qvel[joint_dof_[k]] = dq_radps[k];
  }
  mj_forward(m_, d_);
  update_truth(imu_point_velocity_w());
  imu_sample_us_ = -1;
}

void MujocoPlant::set_box_state(const BoxState& s, double z_m) {
  write_box(Eigen::Vector3d(s.x_m, s.y_m, z_m < 0.0 ? 0.5 * config_.box.height_m : z_m), s.yaw_rad,
            Eigen::Vector3d(s.vx_mps, s.vy_mps, 0.0), s.yaw_rate_radps);
  mj_forward(m_, d_);
  update_truth(imu_point_velocity_w());
  imu_sample_us_ = -1;
}

void MujocoPlant::set_trunk_external_wrench(const Eigen::Vector3d& force_w, const Eigen::Vector3d& torque_w) {
  trunk_ext_force_w_ = force_w;
  trunk_ext_torque_w_ = torque_w;
}

void MujocoPlant::set_box_external_wrench(const Eigen::Vector2d& force_w, double torque_Nm) {
  box_ext_force_w_ = force_w;
  box_ext_torque_Nm_ = torque_Nm;
}

void MujocoPlant::yank_box(double dx_m, double dy_m) {
  d_->qpos[box_qpos_ + 0] += dx_m;  // x and y come first in either joint layout
  d_->qpos[box_qpos_ + 1] += dy_m;
  update_box_and_obstacles();
}

void MujocoPlant::write_box(const Eigen::Vector3d& p_w, double yaw, const Eigen::Vector3d& v_w, double yaw_rate) {
  mjtNum* q = d_->qpos + box_qpos_;
  mjtNum* v = d_->qvel + box_dof_;
  if (settings_.box_upright) {  // slides from the body's place (0, 0, h/2), then the yaw hinge
    q[0] = p_w.x();
    q[1] = p_w.y();
    q[2] = p_w.z() - 0.5 * config_.box.height_m;
    q[3] = yaw;
    v[0] = v_w.x();
    v[1] = v_w.y();
    v[2] = v_w.z();
    v[3] = yaw_rate;
    return;
  }
  const Eigen::Quaterniond qy = yaw_quaternion(yaw);
  for (int i = 0; i < 3; ++i) q[i] = p_w(i);
  q[3] = qy.w();
  q[4] = qy.x();
  q[5] = qy.y();
  q[6] = qy.z();
  for (int i = 0; i < 3; ++i) v[i] = v_w(i);
  v[3] = v[4] = 0.0;
  v[5] = yaw_rate;  // body frame = world z for an upright box
}

void MujocoPlant::read_box(Eigen::Vector3d& p_w, Eigen::Quaterniond& q_out, Eigen::Vector3d& v_w,
                           Eigen::Vector3d& omega_w) const {
  const mjtNum* q = d_->qpos + box_qpos_;
  const mjtNum* v = d_->qvel + box_dof_;
  if (settings_.box_upright) {
    p_w = Eigen::Vector3d(q[0], q[1], q[2] + 0.5 * config_.box.height_m);
    q_out = yaw_quaternion(q[3]);
    v_w = Eigen::Vector3d(v[0], v[1], v[2]);
    omega_w = Eigen::Vector3d(0.0, 0.0, v[3]);
    return;
  }
  p_w = Eigen::Vector3d(q[0], q[1], q[2]);
  q_out = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized();
  v_w = Eigen::Vector3d(v[0], v[1], v[2]);
  omega_w = q_out * Eigen::Vector3d(v[3], v[4], v[5]);
}

Eigen::Vector3d MujocoPlant::foot_position_body(int leg, const Eigen::Vector3d& qleg) {
  std::vector<mjtNum> saved(d_->qpos, d_->qpos + m_->nq);
  for (int j = 0; j < kLegJoints; ++j) d_->qpos[joint_qpos_[kLegJoints * leg + j]] = qleg(j);
  mj_kinematics(m_, d_);
  const mjtNum* o = d_->xpos + 3 * trunk_body_;
  const mjtNum* R = d_->xmat + 9 * trunk_body_;
  const mjtNum* p = d_->geom_xpos + 3 * foot_geom_[leg];
  const Eigen::Vector3d v(p[0] - o[0], p[1] - o[1], p[2] - o[2]);
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) out(i) = R[0 + i] * v(0) + R[3 + i] * v(1) + R[6 + i] * v(2);
  std::copy(saved.begin(), saved.end(), d_->qpos);
  mj_forward(m_, d_);
  return out;
}

// ---------------------------------------------------------------------------------------
// The step

void MujocoPlant::run_until(TimeUs t_us) {
  while (now_us_ < t_us) step();
}

double MujocoPlant::motor_torque(int joint, double q, double dq) const {
  const hal::JointCommand& c = commands_.joint[joint];
  const double tau = c.kp * (c.q - q) + c.kd * (c.dq - dq) + c.tau_ff;
  const double limit = config_.motors.tau_max_Nm;
  return clamp(tau, -limit, limit);
}

Eigen::Vector3d MujocoPlant::imu_point_velocity_w() const {
  const mjtNum* q = d_->qpos + trunk_qpos_;
  const mjtNum* v = d_->qvel + trunk_dof_;
  const Eigen::Quaterniond r(q[3], q[4], q[5], q[6]);
  const Eigen::Vector3d w_b(v[3], v[4], v[5]);
  return Eigen::Vector3d(v[0], v[1], v[2]) + r.normalized() * w_b.cross(imu_offset_b_);
}

void MujocoPlant::step() {
  if (!yank_done_ && config_.yank.at_us >= 0 && now_us_ >= config_.yank.at_us) {
    yank_done_ = true;
    yank_box(config_.yank.dx_m, config_.yank.dy_m);
  }
  const Eigen::Vector3d imu_velocity_before = imu_point_velocity_w();

  mj_step1(m_, d_);  // positions, velocities, contacts of the state at t
  for (int k = 0; k < hal::kNumJoints; ++k) {
    const double tau = motor_torque(k, d_->qpos[joint_qpos_[k]], d_->qvel[joint_dof_[k]]);
    if (std::abs(tau) >= config_.motors.tau_max_Nm) ++truth_.torque_saturations;
    tau_[k] = tau;
    d_->qfrc_applied[joint_dof_[k]] = tau;
  }
  mjtNum* ft = d_->xfrc_applied + 6 * trunk_body_;
  for (int i = 0; i < 3; ++i) {
    ft[i] = trunk_ext_force_w_(i);
    ft[3 + i] = trunk_ext_torque_w_(i);
  }
  mjtNum* fb = d_->xfrc_applied + 6 * box_body_;
  fb[0] = box_ext_force_w_.x();
  fb[1] = box_ext_force_w_.y();
  fb[5] = box_ext_torque_Nm_;
  if (box_ext_height_m_ >= 0.0) {  // r x F with r from the centre up to the push's height
    const double r = box_ext_height_m_ - d_->xipos[3 * box_body_ + 2];
    fb[3] = -r * box_ext_force_w_.y();
    fb[4] = r * box_ext_force_w_.x();
  } else {
    fb[3] = fb[4] = 0.0;
  }
  mj_step2(m_, d_);  // forces, constraint solve, integration to t + dt
  now_us_ += settings_.step_us;

  stats_.warnings = g_warnings.load();
  if (d_->warning[mjWARN_BADQACC].number > 0) stats_.unstable = true;
  stats_.max_contacts = std::max(stats_.max_contacts, d_->ncon);

  update_truth(imu_velocity_before);
  bool over_speed = false;
  for (int k = 0; k < hal::kNumJoints; ++k) {
    over_speed = over_speed || std::abs(truth_.dq_radps[k]) > config_.motors.dq_max_radps;
  }
  if (over_speed) ++truth_.speed_over_limit_steps;
  sample_sensors();
}

// The truth after a step. Trunk, box and joints: the state at the new time. Contacts (feet,
// head, box on the floor) and foot positions: MuJoCo's contacts and forces of the step just
// taken, i.e. of the state at its start (at most one step, 0.5 ms, old).
void MujocoPlant::update_truth(const Eigen::Vector3d& imu_velocity_before_w) {
  PlantTruth& t = truth_;
  t.time_us = now_us_;
  const mjtNum* q = d_->qpos + trunk_qpos_;
  const mjtNum* v = d_->qvel + trunk_dof_;
  t.trunk.position_w = Eigen::Vector3d(q[0], q[1], q[2]);
  t.trunk.orientation = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized();
  t.trunk.velocity_w = Eigen::Vector3d(v[0], v[1], v[2]);
  t.trunk.omega_b = Eigen::Vector3d(v[3], v[4], v[5]);
  const Eigen::Matrix3d R = t.trunk.orientation.toRotationMatrix();
  // Specific force at the IMU: its point's acceleration over the step, less gravity.
  const Eigen::Vector3d accel_w = (imu_point_velocity_w() - imu_velocity_before_w) / dt_s_;
  t.specific_force_b = R.transpose() * (accel_w + Eigen::Vector3d(0.0, 0.0, config_.gravity_mps2));
  for (int k = 0; k < hal::kNumJoints; ++k) {
    t.q_rad[k] = d_->qpos[joint_qpos_[k]];
    t.dq_radps[k] = d_->qvel[joint_dof_[k]];
    t.tau_Nm[k] = tau_[k];
  }

  // Contacts of the step.
  Eigen::Vector3d foot_force[kLegs];
  bool foot_touch[kLegs] = {};
  for (auto& f : foot_force) f.setZero();
  Eigen::Vector3d head_force = Eigen::Vector3d::Zero();
  double head_normal = 0.0, head_depth = 0.0;
  bool head_touch = false, body_ground = false;
  Eigen::Vector3d box_friction = Eigen::Vector3d::Zero();
  double box_friction_torque = 0.0;
  const mjtNum* box_c = d_->xpos + 3 * box_body_;
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    if (c.efc_address < 0) continue;  // excluded from the solve
    mjtNum f6[6];
    mj_contactForce(m_, d_, i, f6);
    // The contact frame's first row is the normal, from geom1 toward geom2; the force acts
    // on geom2 along it (and on geom1 opposite).
    Eigen::Vector3d on2 = Eigen::Vector3d::Zero();
    for (int r = 0; r < 3; ++r) {
      on2 += f6[r] * Eigen::Vector3d(c.frame[3 * r], c.frame[3 * r + 1], c.frame[3 * r + 2]);
    }
    const int g1 = c.geom1, g2 = c.geom2;
    auto is = [&](int g) { return g1 == g || g2 == g; };
    auto force_on = [&](int g) { return g == g2 ? on2 : Eigen::Vector3d(-on2); };
    if (is(floor_geom_)) {
      const int other = g1 == floor_geom_ ? g2 : g1;
      bool foot = false;
      for (int l = 0; l < kLegs; ++l) {
        if (other == foot_geom_[l]) {
          foot_force[l] += force_on(other);
          foot_touch[l] = foot_touch[l] || f6[0] > 0.0;
          foot = true;
        }
      }
      if (foot) continue;
      if ((other >= first_pad_geom_ && other < first_pad_geom_ + pad_count_) || other == box_edges_geom_) {
        const Eigen::Vector3d f = force_on(other);
        box_friction += f;
        box_friction_torque += (c.pos[0] - box_c[0]) * f.y() - (c.pos[1] - box_c[1]) * f.x();
      } else if (m_->body_rootid[m_->geom_bodyid[other]] == trunk_body_) {
        body_ground = true;
      }
    } else if (is(head_geom_) && is(box_shell_geom_)) {
      head_force += force_on(head_geom_);
      head_normal += f6[0];
      head_depth = std::max(head_depth, -c.dist);
      head_touch = true;
    }
  }
  if (body_ground) ++stats_.body_ground_steps;

  for (int l = 0; l < kLegs; ++l) {
    FootTruth& ft = t.feet[l];
    const int g = foot_geom_[l];
    ft.position_w = Eigen::Vector3d(d_->geom_xpos[3 * g], d_->geom_xpos[3 * g + 1], d_->geom_xpos[3 * g + 2]);
    ft.force_w = foot_force[l];
    ft.out_of_reach = false;
    if (foot_touch[l]) {
      mjtNum vel[6];
      mj_objectVelocity(m_, d_, mjOBJ_GEOM, g, vel, 0);  // [angular, linear], world frame
      // The contact point's slide: the sphere centre's velocity less the rolling part.
      const Eigen::Vector3d w(vel[0], vel[1], vel[2]);
      const Eigen::Vector3d slide = Eigen::Vector3d(vel[3], vel[4], vel[5]) +
                                    w.cross(Eigen::Vector3d(0.0, 0.0, -foot_radius_m_[l]));
      const double speed = std::hypot(slide.x(), slide.y());
      stats_.foot_slide_mps[l] = speed;
      if (!foot_in_contact_[l]) ++ft.touchdowns;
      if (speed > settings_.slip_speed_mps) {
        ft.mode = FootMode::Slip;
        ++ft.slip_steps;
        ft.slip_distance_m += speed * dt_s_;
      } else {
        ft.mode = FootMode::Stick;
      }
    } else {
      stats_.foot_slide_mps[l] = 0.0;
      if (foot_in_contact_[l]) ++ft.liftoffs;
      ft.mode = FootMode::Swing;
    }
    foot_in_contact_[l] = foot_touch[l];
  }
  t.box_friction.fx_N = box_friction.x();
  t.box_friction.fy_N = box_friction.y();
  t.box_friction.torque_Nm = box_friction_torque;

  update_box_and_obstacles();

  // Head: face, point and offset d from the geometry (as the SRBD plant reports them, head
  // disc against the box footprint at the new state); contact and forces from MuJoCo.
  HeadContactTruth& H = t.head;
  H = HeadContactTruth{};
  H.head_position_w = t.trunk.position_w + R * head_offset_b_;
  const OrientedRect rect{t.box.x_m, t.box.y_m, t.box.yaw_rad, 0.5 * config_.box.depth_a_m,
                          0.5 * config_.box.width_b_m};
  const DiscContact dc = disc_rectangle_contact(rect, H.head_position_w.head<2>(), head_radius_m_);
  H.face = dc.face;
  H.point_box_m = dc.point_local;
  H.d_m = (dc.face == BoxFace::Rear || dc.face == BoxFace::Front) ? dc.point_local.y() : dc.point_local.x();
  H.active = head_touch;
  H.penetration_m = head_touch ? head_depth : dc.penetration_m;
  H.normal_force_N = head_normal;
  H.force_on_robot_w = head_force;
  const Eigen::Vector2d tangent(-dc.normal_w.y(), dc.normal_w.x());
  H.tangential_force_N = head_force.head<2>().dot(tangent);

  if (stats_.unstable && !t.fell) {
    t.fell = true;
    t.fell_at_us = now_us_;
  }
  if (!t.fell && (t.trunk.position_w.z() < config_.fall_height_m || R(2, 2) < std::cos(config_.fall_tilt_rad))) {
    t.fell = true;
    t.fell_at_us = now_us_;
  }
  const mjtNum* com = d_->subtree_com + 3 * trunk_body_;
  stats_.robot_com_w = Eigen::Vector3d(com[0], com[1], com[2]);
}

void MujocoPlant::update_box_and_obstacles() {
  PlantTruth& t = truth_;
  Eigen::Vector3d p, v, w_w;
  Eigen::Quaterniond bq;
  read_box(p, bq, v, w_w);
  const Eigen::Matrix3d Rb = bq.toRotationMatrix();
  t.box.x_m = p.x();
  t.box.y_m = p.y();
  t.box.yaw_rad = std::atan2(Rb(1, 0), Rb(0, 0));
  t.box.vx_mps = v.x();
  t.box.vy_mps = v.y();
  t.box.yaw_rate_radps = w_w.z();
  t.box.sticking = std::hypot(v.x(), v.y()) < 1e-3 && std::abs(w_w.z()) < 1e-3;
  stats_.box_tilt_rad = std::acos(clamp(Rb(2, 2), -1.0, 1.0));
  stats_.box_z_m = p.z();

  const OrientedRect footprint{t.box.x_m, t.box.y_m, t.box.yaw_rad, 0.5 * config_.box.depth_a_m,
                               0.5 * config_.box.width_b_m};
  t.collision = false;
  t.colliding_obstacle = -1;
  for (std::size_t i = 0; i < config_.obstacles.size(); ++i) {
    if (rectangles_overlap(footprint, config_.obstacles[i])) {
      t.collision = true;
      t.colliding_obstacle = static_cast<int>(i);
      break;
    }
  }
  t.collided = t.collided || t.collision;
}

// ---------------------------------------------------------------------------------------
// Sensors: the SRBD plant's rates, stamps, latency, noise and faults, on this plant's state.

void MujocoPlant::sample_sensors() {
  if (now_us_ % config_.joints.period_us == 0) {
    for (int k = 0; k < hal::kNumJoints; ++k) {
      hal::JointState& s = joint_sample_.joint[k];
      s.q = truth_.q_rad[k];
      s.dq = truth_.dq_radps[k];
      s.tau = truth_.tau_Nm[k];
      s.stamp_us = now_us_;
      s.fault = false;
    }
    joint_sample_new_ = true;
  }

  if (now_us_ % config_.imu.period_us == 0) {
    const ImuConfig& ic = config_.imu;
    if (in_window(now_us_, ic.stall_from_us, ic.stall_until_us)) {
      ++truth_.imu_samples_stalled;
    } else {
      hal::ImuSample& s = imu_sample_;
      const Eigen::Quaterniond& q = truth_.trunk.orientation;
      s.quat_wxyz[0] = q.w();
      s.quat_wxyz[1] = q.x();
      s.quat_wxyz[2] = q.y();
      s.quat_wxyz[3] = q.z();
      Eigen::Vector3d specific_force_b = truth_.specific_force_b;
      const Eigen::Vector3d v_imu = imu_point_velocity_w();
      if (imu_sample_us_ >= 0 && now_us_ > imu_sample_us_) {
        const Eigen::Vector3d accel_w = (v_imu - imu_velocity_at_sample_w_) / (1e-6 * static_cast<double>(now_us_ - imu_sample_us_));
        specific_force_b = q.conjugate() * (accel_w + Eigen::Vector3d(0.0, 0.0, config_.gravity_mps2));
      }
      imu_velocity_at_sample_w_ = v_imu;
      imu_sample_us_ = now_us_;
      for (int i = 0; i < 3; ++i) {
        s.gyro[i] = truth_.trunk.omega_b(i);
        s.accel[i] = specific_force_b(i);
        if (ic.gyro_noise_std_radps > 0.0) s.gyro[i] += ic.gyro_noise_std_radps * unit_normal_(rng_);
        if (ic.accel_noise_std_mps2 > 0.0) s.accel[i] += ic.accel_noise_std_mps2 * unit_normal_(rng_);
      }
      if (!imu_nan_done_ && ic.nan_at_us >= 0 && now_us_ >= ic.nan_at_us) {
        s.gyro[0] = std::numeric_limits<double>::quiet_NaN();
        imu_nan_done_ = true;
      }
      s.stamp_us = now_us_;
      imu_sample_new_ = true;
    }
  }

  if (now_us_ >= next_mocap_us_) {
    sample_mocap();
    next_mocap_us_ += config_.mocap.period_us;
  }
}

void MujocoPlant::sample_mocap() {
  const MocapConfig& mc = config_.mocap;
  if (in_window(now_us_, mc.blackout_from_us, mc.blackout_until_us)) {
    truth_.mocap_samples_lost += hal::kNumMocapBodies;
    return;
  }
  const double noise = mc.position_noise_std_m;
  hal::MocapPose pose;
  pose.sample_time_us = now_us_;
  pose.arrival_us = now_us_ + mc.latency_us;

  pose.body = hal::MocapBody::Robot;
  const Eigen::Quaterniond& q = truth_.trunk.orientation;
  const double robot_q[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 4; ++i) pose.quat_wxyz[i] = robot_q[i];
  for (int i = 0; i < 3; ++i) {
    pose.position[i] = truth_.trunk.position_w(i) + (noise > 0.0 ? noise * unit_normal_(rng_) : 0.0);
  }
  push_mocap(pose);

  pose.body = hal::MocapBody::Box;
  Eigen::Vector3d bp, bv, bw;
  Eigen::Quaterniond box_q;
  read_box(bp, box_q, bv, bw);
  const double box_q_wxyz[4] = {box_q.w(), box_q.x(), box_q.y(), box_q.z()};
  for (int i = 0; i < 4; ++i) pose.quat_wxyz[i] = box_q_wxyz[i];
  for (int i = 0; i < 3; ++i) pose.position[i] = bp(i) + (noise > 0.0 ? noise * unit_normal_(rng_) : 0.0);
  push_mocap(pose);
}

void MujocoPlant::push_mocap(const hal::MocapPose& pose) {
  const int capacity = static_cast<int>(mocap_queue_.size());
  if (mocap_count_ == capacity) {
    mocap_head_ = (mocap_head_ + 1) % capacity;
    --mocap_count_;
    ++truth_.mocap_samples_lost;
  }
  mocap_queue_[static_cast<std::size_t>((mocap_head_ + mocap_count_) % capacity)] = pose;
  ++mocap_count_;
}

bool MujocoPlant::joint_states(hal::MotorStates& out) {
  if (!joint_sample_new_) return false;
  out = joint_sample_;
  joint_sample_new_ = false;
  return true;
}

bool MujocoPlant::imu(hal::ImuSample& out) {
  if (!imu_sample_new_) return false;
  out = imu_sample_;
  imu_sample_new_ = false;
  return true;
}

int MujocoPlant::mocap(hal::MocapPose out[], int max) {
  const int capacity = static_cast<int>(mocap_queue_.size());
  int n = 0;
  while (n < max && mocap_count_ > 0 && mocap_queue_[static_cast<std::size_t>(mocap_head_)].arrival_us <= now_us_) {
    out[n++] = mocap_queue_[static_cast<std::size_t>(mocap_head_)];
    mocap_head_ = (mocap_head_ + 1) % capacity;
    --mocap_count_;
  }
  return n;
}

PlantFactory mujoco_plant_factory(const MujocoSettings& settings) {
  return [settings](const PlantConfig& config) -> std::unique_ptr<PlantInterface> {
    return std::make_unique<MujocoPlant>(config, settings);
  };
}

}  // namespace locopush::sim
