// Stage 2, the loco-manipulation MPC: a convex single-rigid-body model of the robot (Di Carlo
// et al. 2018) whose dynamics carry the box's predicted reaction and whose reference is the
// contact point the box plan asks for (docs/model-notes.md).
//
//   x = [roll, pitch, yaw, p (3), omega_world (3), v (3)],  u = [f_FR, f_FL, f_RR, f_RL]
//   Theta' = Rz(yaw_k)^T omega,  p' = v,  omega' = I_W,k^-1 sum (r_i,k - p_ref,k) x f_i,
//   v' = sum f_i / m + g e_z - (f_c,k / m) e1(psi_box,k)
// with the world inertia rotated by the reference yaw, lever arms from the feet's planned
// positions to the reference trunk position, and the reaction and gravity as a per-step affine
// term. (The spec's 13th state, g with g' = 0, is a constant: it sits in c_k instead, which
// is the same QP with one state fewer; docs/model-notes.md.) Exact ZOH: the continuous A
// satisfies A^2 = 0.
// Constraints: friction pyramid |f_x|, |f_y| <= mu f_z and f_min <= f_z <= f_max on stance feet;
// swing feet have their forces fixed to zero (the solver drops them from the Newton step).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "firmware/control/contact_optimizer.hpp"
#include "firmware/control/gait.hpp"
#include "firmware/control/qp_stages.hpp"
#include "firmware/model/a1_params.hpp"
#include "mpc/qp_types.hpp"

namespace locopush::control {

struct RobotParams {
  double mass_kg = 12.0;                                  ///< SRBD: legs lumped in
  Eigen::Vector3d inertia_diag_kgm2{0.0168, 0.0565, 0.064};
  double head_reach_m = 0.28;   ///< trunk origin to the contact point, along body x
  double stand_height_m = 0.30;
  /// The trunk's height for the push that follows a box tipping at stand height (its lower
  /// push point lowers the tipping moment in proportion); 0: no lower push.
  double low_push_height_m = 0.25;
  double foot_ground_z_m = 0.02;  ///< foot-sphere centre on flat ground
  /// The robot's centre of mass from the trunk origin, body axes: stage 2's lever arms (the
  /// feet's and the head's) are about it. Zero for the SRBD plant's body; a1_com_offset() for
  /// the A1, whose trunk carries its mass 4.1 mm to the left (left out, the trot on the
  /// multibody plant rolled 2 degrees to that side, and a hard push rolled it on to the push
  /// monitor's limit).
  Eigen::Vector3d com_offset_body_m = Eigen::Vector3d::Zero();
  static Eigen::Vector3d a1_com_offset() { return {model::a1::kComOffsetX_m, model::a1::kComOffsetY_m, 0.0}; }
};

/// The weights and limits of stage 2: a table a user may retune at run time.
struct LocoMpcParams {
  double mu_foot = 0.6;
  double fz_min_N = 5.0;
  double fz_max_N = 180.0;
  double gravity_mps2 = 9.81;
  double solve_period_s = 0.003;
  double dt_s = Stage2Qp::kDt;  ///< prediction step [s], as ContactOptimizerParams::dt_s
  // Diagonal Q: roll, pitch, yaw | px, py, pz | omega x, y, z | vx, vy, vz.
  double q_roll_pitch = 1000.0, q_yaw = 1000.0;
  double q_pxy = 300.0, q_pz = 600.0;
  double q_omega = 5.0, q_omega_z = 2.0;
  double q_vxy = 10.0, q_vz = 5.0;
  double terminal_factor = 2.0;
  double r_force = 3e-5;
  /// The yaw reference turns away from the trunk's yaw at most this fast over the horizon (a
  /// plan that asks for a sudden turn twists the trunk off its feet).
  double max_yaw_ref_rate_radps = 1.0;
};

/// What stage 2 follows: the box's predicted motion and the push the box plan needs, k = 0..N.
template <int N>
struct BoxPlanForRobot {
  BoxPlanarState box[N + 1];
  double f_c_N[N] = {};
  double d_m[N] = {};
};

/// The SRBD state of stage 2.
struct SrbdState {
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_world_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
};

template <int N>
struct LocoMpcInput {
  SrbdState x0;
  bool contact[N][kNumLegs] = {};
  Eigen::Vector3d foot_world_m[kNumLegs];      ///< feet now (stance feet stay there)
  Eigen::Vector3d hip_offset_body_m[kNumLegs]; ///< for footholds of feet that land later
  BoxPlanForRobot<N> plan;
};

template <int N>
struct LocoMpcOutput {
  Eigen::Vector3d grf_world_N[N][kNumLegs];
  Eigen::Matrix<double, Stage2Qp::nx, 1> predicted[N + 1];
  Eigen::Matrix<double, Stage2Qp::nx, 1> reference[N + 1];
  mpc::QpResult qp{};
  bool valid = false;
};

enum class LocoStatus : std::uint8_t {
  Ok,
  SolverFailed,
  BadInput,
  InProgress,  ///< a solve in slices (begin/resume) that has not ended yet
};

/// The trunk reference that puts the head on the box's rear face at offset d:
///   p_ref = p_box - (a/2 + head_reach) e1(psi) + d e2(psi), at stand height.
Eigen::Vector3d trunk_reference_position(const BoxPlanarState& box, double d_m, double box_depth_m,
                                         const RobotParams& robot);

template <class Qp>
class LocoMpc {
 public:
  static constexpr int N = Qp::N;
  using Input = LocoMpcInput<N>;
  using Output = LocoMpcOutput<N>;

  void configure(const RobotParams& robot, const BoxParams& box, const LocoMpcParams& params);
  const LocoMpcParams& params() const { return params_; }
  /// The trunk height the reference holds (RobotParams::stand_height_m until changed).
  void set_stand_height(double height_m) { robot_.stand_height_m = height_m; }
  double stand_height_m() const { return robot_.stand_height_m; }
  void reset() { have_solution_ = false; }
  /// WCET hook: every solve runs all of its capped iterations (RiccatiIpm::set_cap_path).
  void set_qp_cap_path(bool on) { workspace_.set_cap_path(on); }

  LocoStatus solve(const Input& in, Output& out);

  /// The same solve in slices, for the executive: begin() builds the problem and places the
  /// starting point (InProgress, or BadInput at once); each resume() runs at most
  /// `max_iterations` more Newton steps and gives InProgress until the solve has ended, then
  /// Ok (with `out` filled) or SolverFailed. `in` is not needed after begin(); `out` must be
  /// the same object for begin() and every resume().
  LocoStatus begin(const Input& in, Output& out);
  LocoStatus resume(int max_iterations, Output& out);
  bool in_progress() const { return workspace_.in_progress(); }

  const typename Qp::Problem& problem() const { return problem_; }

 private:
  void build(const Input& in, Output& out);
  LocoStatus finish(Output& out);

  RobotParams robot_{};
  BoxParams box_{};
  LocoMpcParams params_{};
  typename Qp::Problem problem_{};
  typename Qp::Workspace workspace_{};
  bool have_solution_ = false;
};

extern template class LocoMpc<Stage2Qp>;

}  // namespace locopush::control
