// OcpProblem helpers: allocation at given sizes, objective value and constraint violation.
#include "test/mpc/reference/ocp_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace locopush::test {

void OcpProblem::resize(int horizon, int n_x, int n_u, int n_c, int n_c_terminal) {
  if (horizon < 1 || n_x < 1 || n_u < 0 || n_c < 0 || n_c_terminal < 0) {
    throw std::invalid_argument("OcpProblem::resize: bad dimensions");
  }
  N = horizon;
  nx = n_x;
  nu = n_u;
  nc = n_c;
  nc_N = n_c_terminal;

  x0 = Eigen::VectorXd::Zero(nx);
  A.assign(N, Eigen::MatrixXd::Zero(nx, nx));
  B.assign(N, Eigen::MatrixXd::Zero(nx, nu));
  c.assign(N, Eigen::VectorXd::Zero(nx));
  Q.assign(N + 1, Eigen::MatrixXd::Zero(nx, nx));
  S.assign(N, Eigen::MatrixXd::Zero(nx, nu));
  R.assign(N, Eigen::MatrixXd::Zero(nu, nu));
  q.assign(N + 1, Eigen::VectorXd::Zero(nx));
  r.assign(N, Eigen::VectorXd::Zero(nu));
  C.assign(N, Eigen::MatrixXd::Zero(nc, nx));
  C.push_back(Eigen::MatrixXd::Zero(nc_N, nx));
  D.assign(N, Eigen::MatrixXd::Zero(nc, nu));
  lb.assign(N, Eigen::VectorXd::Constant(nc, -kNoBound));
  lb.push_back(Eigen::VectorXd::Constant(nc_N, -kNoBound));
  ub.assign(N, Eigen::VectorXd::Constant(nc, kNoBound));
  ub.push_back(Eigen::VectorXd::Constant(nc_N, kNoBound));
  lbu.assign(N, Eigen::VectorXd::Constant(nu, -kNoBound));
  ubu.assign(N, Eigen::VectorXd::Constant(nu, kNoBound));
}

namespace {

void check_solution_sizes(const OcpProblem& p, const OcpSolution& s) {
  bool ok = static_cast<int>(s.x.size()) == p.N + 1 && static_cast<int>(s.u.size()) == p.N;
  for (const auto& x : s.x) ok = ok && x.size() == p.nx;
  for (const auto& u : s.u) ok = ok && u.size() == p.nu;
  if (!ok) throw std::invalid_argument("OcpSolution sizes do not match the OcpProblem");
}

/// Violation of lo <= v <= hi, ignoring a side whose magnitude is >= kNoBound.
double bound_violation(double v, double lo, double hi) {
  double viol = 0.0;
  if (std::abs(lo) < kNoBound) viol = std::max(viol, lo - v);
  if (std::abs(hi) < kNoBound) viol = std::max(viol, v - hi);
  return viol;
}

double vector_bound_violation(const Eigen::VectorXd& v, const Eigen::VectorXd& lo,
                              const Eigen::VectorXd& hi) {
  double viol = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) viol = std::max(viol, bound_violation(v(i), lo(i), hi(i)));
  return viol;
}

}  // namespace

double ocp_objective(const OcpProblem& p, const OcpSolution& s) {
  check_solution_sizes(p, s);
  double f = 0.0;
  for (int k = 0; k < p.N; ++k) {
    const Eigen::VectorXd& x = s.x[k];
    const Eigen::VectorXd& u = s.u[k];
    f += 0.5 * x.dot(p.Q[k] * x) + x.dot(p.S[k] * u) + 0.5 * u.dot(p.R[k] * u) + p.q[k].dot(x) +
         p.r[k].dot(u);
  }
  const Eigen::VectorXd& xN = s.x[p.N];
  f += 0.5 * xN.dot(p.Q[p.N] * xN) + p.q[p.N].dot(xN);
  return f;
}

double ocp_max_violation(const OcpProblem& p, const OcpSolution& s) {
  check_solution_sizes(p, s);
  double viol = (s.x[0] - p.x0).lpNorm<Eigen::Infinity>();
  for (int k = 0; k < p.N; ++k) {
    const Eigen::VectorXd defect = p.A[k] * s.x[k] + p.B[k] * s.u[k] + p.c[k] - s.x[k + 1];
    viol = std::max(viol, defect.lpNorm<Eigen::Infinity>());
    if (p.nc > 0) {
      const Eigen::VectorXd row = p.C[k] * s.x[k] + p.D[k] * s.u[k];
      viol = std::max(viol, vector_bound_violation(row, p.lb[k], p.ub[k]));
    }
    viol = std::max(viol, vector_bound_violation(s.u[k], p.lbu[k], p.ubu[k]));
  }
  if (p.nc_N > 0) {
    const Eigen::VectorXd row = p.C[p.N] * s.x[p.N];
    viol = std::max(viol, vector_bound_violation(row, p.lb[p.N], p.ub[p.N]));
  }
  return viol;
}

}  // namespace locopush::test
