// Seeded random OcpProblem generators with the exact structure of the two locopush MPC
// stages, a small dense "general" structure, infeasible variants and closed-loop-like
// sequences. Test/host code only. Everything is deterministic in the seed (std::mt19937_64,
// own uniform mapping, so results do not depend on the standard library's distributions).
#pragma once

#include "test/mpc/reference/ocp_problem.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace locopush::test {

constexpr int kStageHorizon = 10;
constexpr double kStageDt = 0.03;      ///< prediction step of both stages
constexpr double kSolvePeriod = 0.003; ///< time between two problems of a sequence

// Stage 1 (box contact optimizer): x = [psi, px, py, omega, vx, vy, g], u = [f_c, d].
constexpr int kStage1Nx = 7;
constexpr int kStage1Nu = 2;
// Stage 2 (robot SRBD): x = [roll, pitch, yaw, px, py, pz, wx, wy, wz, vx, vy, vz, g],
// u = [f_FR, f_FL, f_RR, f_RL] (each [fx, fy, fz], world frame); 4 friction rows per foot.
constexpr int kStage2Nx = 12;
constexpr int kStage2Nu = 12;
constexpr int kStage2Nc = 16;
// General small structure.
constexpr int kGeneralN = 8;
constexpr int kGeneralNx = 4;
constexpr int kGeneralNu = 2;
constexpr int kGeneralNc = 3;
constexpr int kGeneralNcN = 2;

enum class Stage1Variant {
  Nominal,       ///< moderate references, bounds mostly inactive
  ActiveBounds,  ///< references pulling f_c to F_max or 0 and d to its bounds
  AffineTerm,    ///< as Nominal, plus small random c_k
};

enum class Stage2Variant {
  Nominal,             ///< trot, random phase offset, moderate references
  ManyActiveFriction,  ///< low mu, aggressive references: many friction rows / fz bounds active
  ChangingContacts,    ///< irregular switch steps (often right after step 0), short segments
  FourStance,          ///< all four feet in stance on every step
};

enum class InfeasibleKind {
  ContradictoryInputBounds,  ///< (a) lbu > ubu for one entry
  ContradictoryRowBounds,    ///< (b) lb > ub for one polytopic row
  UnreachableTerminalState,  ///< (c) terminal row on a state component beyond its reachable set
};

OcpProblem random_stage1(std::uint64_t seed, Stage1Variant variant = Stage1Variant::Nominal);
OcpProblem random_stage2(std::uint64_t seed, Stage2Variant variant = Stage2Variant::Nominal);
OcpProblem random_general(std::uint64_t seed);

/// An infeasible copy of a feasible problem. (a) works on any problem with nu > 0; (b) needs
/// nc > 0 or nc_N > 0; (c) needs nc_N > 0: it tightens every non-fixed input bound to a small
/// interval around its midpoint, removes all other polytopic rows (so nothing but the terminal
/// row is unattainable) and bounds one state component of x_N from below beyond the largest
/// value reachable under those input bounds. Throws std::invalid_argument otherwise.
OcpProblem make_infeasible(const OcpProblem& feasible, InfeasibleKind kind, std::uint64_t seed);
/// make_infeasible(random_general(seed), kind, seed).
OcpProblem random_general_infeasible(std::uint64_t seed, InfeasibleKind kind);

/// Successive problems as the MPC sees them every kSolvePeriod: the initial state follows a
/// smooth path plus a slowly varying tracking error, the reference and the linearisation
/// points move with time, the trot phase advances by kSolvePeriod per problem (so the
/// discretised contact pattern shifts by one step every kStageDt/kSolvePeriod = 10 problems),
/// footholds stay fixed in the world during each stance.
std::vector<OcpProblem> stage1_sequence(std::uint64_t seed, int count);
std::vector<OcpProblem> stage2_sequence(std::uint64_t seed, int count);

/// Exact zero-order-hold discretisation of x' = Ac x + Bc u + cc for a nilpotent Ac (the series
/// terminates; throws std::invalid_argument if Ac^nx != 0).
void zoh_nilpotent(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& Bc, const Eigen::VectorXd& cc,
                   double dt, Eigen::MatrixXd& A, Eigen::MatrixXd& B, Eigen::VectorXd& c);

/// Stage-2 stance flags per step, read back from the input bounds (a foot is in swing when all
/// three of its inputs are fixed to 0). Order FR, FL, RR, RL.
std::vector<std::array<bool, 4>> stage2_stance(const OcpProblem& p);

}  // namespace locopush::test
