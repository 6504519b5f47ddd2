// A host-side, dynamically sized description of one OCP QP, for the reference solver,
// random problem generators and the instance dump format. Test/host code only: the
// firmware's generated solvers use fixed-size storage of their own.
//
//   min  sum_{k=0}^{N-1} ( 1/2 x_k' Q_k x_k + x_k' S_k u_k + 1/2 u_k' R_k u_k + q_k' x_k + r_k' u_k )
//        + 1/2 x_N' Q_N x_N + q_N' x_N
//   s.t. x_0 = x0
//        x_{k+1} = A_k x_k + B_k u_k + c_k                     k = 0..N-1
//        lb_k <= C_k x_k + D_k u_k <= ub_k                    k = 0..N-1   (nc rows)
//        lb_N <= C_N x_N <= ub_N                              (nc_N rows, may be 0)
//        lbu_k <= u_k <= ubu_k                                k = 0..N-1
//
// A bound whose magnitude is >= kNoBound means "no bound" on that side. Non-finite values
// (NaN, +-Inf) are never valid data. An input with lbu == ubu is fixed to that value.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace locopush::test {

constexpr double kNoBound = 1e20;

struct OcpProblem {
  int N = 0;
  int nx = 0;
  int nu = 0;
  int nc = 0;    ///< polytopic rows per step k < N
  int nc_N = 0;  ///< polytopic rows on the terminal state

  Eigen::VectorXd x0;
  std::vector<Eigen::MatrixXd> A, B;     ///< N each: nx x nx, nx x nu
  std::vector<Eigen::VectorXd> c;        ///< N: nx
  std::vector<Eigen::MatrixXd> Q;        ///< N+1: nx x nx (Q[N] terminal)
  std::vector<Eigen::MatrixXd> S;        ///< N: nx x nu
  std::vector<Eigen::MatrixXd> R;        ///< N: nu x nu
  std::vector<Eigen::VectorXd> q;        ///< N+1: nx
  std::vector<Eigen::VectorXd> r;        ///< N: nu
  std::vector<Eigen::MatrixXd> C;        ///< N+1: nc x nx (C[N] is nc_N x nx)
  std::vector<Eigen::MatrixXd> D;        ///< N: nc x nu
  std::vector<Eigen::VectorXd> lb, ub;   ///< N+1: nc (lb[N], ub[N] have nc_N rows)
  std::vector<Eigen::VectorXd> lbu, ubu; ///< N: nu

  /// Allocates every member at the given sizes, zero data, no bounds, identity-free.
  void resize(int horizon, int n_x, int n_u, int n_c, int n_c_terminal);
};

struct OcpSolution {
  std::vector<Eigen::VectorXd> x;  ///< N+1
  std::vector<Eigen::VectorXd> u;  ///< N
};

/// Objective value of a candidate (x, u) on the problem (dynamics not checked).
double ocp_objective(const OcpProblem& p, const OcpSolution& s);

/// Largest violation of dynamics, x_0 = x0, polytopic rows and input bounds (>= 0).
double ocp_max_violation(const OcpProblem& p, const OcpSolution& s);

}  // namespace locopush::test
