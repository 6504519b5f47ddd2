// Text dump format of an OcpProblem: writer and strict reader (see ocp_text.hpp).
#include "test/mpc/reference/ocp_text.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>
#include <vector>

namespace locopush::test {

namespace {

void write_block(std::ostream& out, const char* name, int k, const Eigen::MatrixXd& m) {
  out << name << ' ' << k << ' ' << m.rows() << ' ' << m.cols();
  char buf[40];
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      std::snprintf(buf, sizeof buf, "%.17g", m(i, j));
      out << ' ' << buf;
    }
  }
  out << '\n';
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream ss(line);
  std::string t;
  while (ss >> t) tokens.push_back(t);
  return tokens;
}

bool parse_int(const std::string& s, long& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtol(s.c_str(), &end, 10);
  return errno == 0 && end != nullptr && *end == '\0';
}

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0' && std::isfinite(v);
}

struct Target {
  Eigen::MatrixXd* mat = nullptr;
  Eigen::VectorXd* vec = nullptr;
  Eigen::Index rows = 0, cols = 0;
};

}  // namespace

void write_ocp_text(std::ostream& out, const OcpProblem& p, const OcpSolution* sol, const std::string& status) {
  out << "ocp " << p.N << ' ' << p.nx << ' ' << p.nu << ' ' << p.nc << ' ' << p.nc_N << '\n';
  out << "# locopush OCP dump: blocks '<name> <k> <rows> <cols> <row-major values>'\n";
  write_block(out, "x0", 0, p.x0);
  for (int k = 0; k < p.N; ++k) {
    write_block(out, "A", k, p.A[k]);
    write_block(out, "B", k, p.B[k]);
    write_block(out, "c", k, p.c[k]);
    write_block(out, "Q", k, p.Q[k]);
    write_block(out, "S", k, p.S[k]);
    write_block(out, "R", k, p.R[k]);
    write_block(out, "q", k, p.q[k]);
    write_block(out, "r", k, p.r[k]);
    write_block(out, "C", k, p.C[k]);
    write_block(out, "D", k, p.D[k]);
    write_block(out, "lb", k, p.lb[k]);
    write_block(out, "ub", k, p.ub[k]);
    write_block(out, "lbu", k, p.lbu[k]);
    write_block(out, "ubu", k, p.ubu[k]);
  }
  write_block(out, "Q", p.N, p.Q[p.N]);
  write_block(out, "q", p.N, p.q[p.N]);
  write_block(out, "C", p.N, p.C[p.N]);
  write_block(out, "lb", p.N, p.lb[p.N]);
  write_block(out, "ub", p.N, p.ub[p.N]);
  if (sol != nullptr) {
    for (size_t k = 0; k < sol->x.size(); ++k) write_block(out, "xsol", static_cast<int>(k), sol->x[k]);
    for (size_t k = 0; k < sol->u.size(); ++k) write_block(out, "usol", static_cast<int>(k), sol->u[k]);
  }
  std::string word = status.empty() ? std::string("none") : status;
  for (char& ch : word) {
    if (ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r') ch = '_';
  }
  out << "status " << word << '\n';
}

bool read_ocp_text(std::istream& in, OcpProblem& p, OcpSolution* sol, std::string* status, std::string* error) {
  long line_no = 0;
  auto fail = [&](long line, const std::string& what) {
    if (error != nullptr) *error = "line " + std::to_string(line) + ": " + what;
    return false;
  };

  OcpProblem prob;
  OcpSolution s;
  bool have_header = false, have_status = false;
  std::string status_word;
  std::map<std::string, std::vector<bool>> seen;
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::vector<std::string> tok = split(line);
    if (have_status) return fail(line_no, "content after the status line");

    if (!have_header) {
      long v[5];
      if (tok.size() != 6 || tok[0] != "ocp") return fail(line_no, "expected the header 'ocp N nx nu nc nc_N'");
      for (int i = 0; i < 5; ++i) {
        if (!parse_int(tok[static_cast<size_t>(i + 1)], v[i]) || v[i] < 0 || v[i] > 100000) {
          return fail(line_no, "bad dimension '" + tok[static_cast<size_t>(i + 1)] + "' in the header");
        }
      }
      if (v[0] < 1 || v[1] < 1) return fail(line_no, "N and nx must be >= 1");
      prob.resize(static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]), static_cast<int>(v[3]),
                  static_cast<int>(v[4]));
      s.x.assign(static_cast<size_t>(prob.N + 1), Eigen::VectorXd::Zero(prob.nx));
      s.u.assign(static_cast<size_t>(prob.N), Eigen::VectorXd::Zero(prob.nu));
      const int N = prob.N;
      for (const char* name : {"A", "B", "c", "S", "R", "r", "D", "lbu", "ubu", "usol"}) seen[name].assign(static_cast<size_t>(N), false);
      for (const char* name : {"Q", "q", "C", "lb", "ub", "xsol"}) seen[name].assign(static_cast<size_t>(N + 1), false);
      seen["x0"].assign(1, false);
      have_header = true;
      continue;
    }

    if (tok[0] == "status") {
      if (tok.size() != 2) return fail(line_no, "expected 'status <word>'");
      status_word = tok[1];
      have_status = true;
      continue;
    }
    if (tok[0] == "ocp") return fail(line_no, "second header");
    const auto it = seen.find(tok[0]);
    if (it == seen.end()) return fail(line_no, "unknown block name '" + tok[0] + "'");
    if (tok.size() < 4) return fail(line_no, "block '" + tok[0] + "' needs '<k> <rows> <cols>'");
    long k = 0, rows = 0, cols = 0;
    if (!parse_int(tok[1], k) || k < 0 || k >= static_cast<long>(it->second.size())) {
      return fail(line_no, "step '" + tok[1] + "' out of range for block '" + tok[0] + "'");
    }
    if (!parse_int(tok[2], rows) || !parse_int(tok[3], cols)) return fail(line_no, "bad block size");
    const int kk = static_cast<int>(k);
    const std::string& name = tok[0];
    Target t;
    const int nc_k = kk < prob.N ? prob.nc : prob.nc_N;
    if (name == "x0") t = {nullptr, &prob.x0, prob.nx, 1};
    else if (name == "A") t = {&prob.A[kk], nullptr, prob.nx, prob.nx};
    else if (name == "B") t = {&prob.B[kk], nullptr, prob.nx, prob.nu};
    else if (name == "c") t = {nullptr, &prob.c[kk], prob.nx, 1};
    else if (name == "Q") t = {&prob.Q[kk], nullptr, prob.nx, prob.nx};
    else if (name == "S") t = {&prob.S[kk], nullptr, prob.nx, prob.nu};
    else if (name == "R") t = {&prob.R[kk], nullptr, prob.nu, prob.nu};
    else if (name == "q") t = {nullptr, &prob.q[kk], prob.nx, 1};
    else if (name == "r") t = {nullptr, &prob.r[kk], prob.nu, 1};
    else if (name == "C") t = {&prob.C[kk], nullptr, nc_k, prob.nx};
    else if (name == "D") t = {&prob.D[kk], nullptr, prob.nc, prob.nu};
    else if (name == "lb") t = {nullptr, &prob.lb[kk], nc_k, 1};
    else if (name == "ub") t = {nullptr, &prob.ub[kk], nc_k, 1};
    else if (name == "lbu") t = {nullptr, &prob.lbu[kk], prob.nu, 1};
    else if (name == "ubu") t = {nullptr, &prob.ubu[kk], prob.nu, 1};
    else if (name == "xsol") t = {nullptr, &s.x[static_cast<size_t>(kk)], prob.nx, 1};
    else if (name == "usol") t = {nullptr, &s.u[static_cast<size_t>(kk)], prob.nu, 1};
    if (rows != t.rows || cols != t.cols) {
      return fail(line_no, "block '" + name + " " + tok[1] + "' is " + tok[2] + "x" + tok[3] + ", expected " +
                               std::to_string(t.rows) + "x" + std::to_string(t.cols));
    }
    const size_t n_values = static_cast<size_t>(rows * cols);
    if (tok.size() != 4 + n_values) {
      return fail(line_no, "block '" + name + " " + tok[1] + "' has " + std::to_string(tok.size() - 4) +
                               " values, expected " + std::to_string(n_values));
    }
    if (it->second[static_cast<size_t>(kk)]) return fail(line_no, "duplicate block '" + name + " " + tok[1] + "'");
    it->second[static_cast<size_t>(kk)] = true;
    for (size_t v = 0; v < n_values; ++v) {
      double value = 0.0;
      if (!parse_double(tok[4 + v], value)) {
        return fail(line_no, "bad value '" + tok[4 + v] + "' in block '" + name + " " + tok[1] + "'");
      }
      const Eigen::Index i = static_cast<Eigen::Index>(v) / t.cols, j = static_cast<Eigen::Index>(v) % t.cols;
      if (t.mat != nullptr) (*t.mat)(i, j) = value;
      else (*t.vec)(i) = value;
    }
  }

  const long eof_line = line_no + 1;
  if (!have_header) return fail(eof_line, "end of file before the header 'ocp N nx nu nc nc_N'");
  if (!have_status) return fail(eof_line, "end of file before the status line (truncated file?)");
  for (const auto& [name, flags] : seen) {
    if (name == "xsol" || name == "usol") continue;
    for (size_t k = 0; k < flags.size(); ++k) {
      if (!flags[k]) return fail(eof_line, "missing block '" + name + " " + std::to_string(k) + "'");
    }
  }
  size_t n_sol = 0, n_sol_total = 0;
  for (const char* name : {"xsol", "usol"}) {
    for (bool f : seen[name]) n_sol += f ? 1 : 0;
    n_sol_total += seen[name].size();
  }
  if (n_sol != 0 && n_sol != n_sol_total) return fail(eof_line, "incomplete solution (xsol/usol blocks missing)");

  p = std::move(prob);
  if (sol != nullptr) {
    if (n_sol == 0) *sol = OcpSolution{};
    else *sol = std::move(s);
  }
  if (status != nullptr) *status = status_word;
  return true;
}

}  // namespace locopush::test
