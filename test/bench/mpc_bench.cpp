// mpc_bench: solve-time distribution of the generated QP solvers on closed-loop-like
// sequences of problems (host program).
//
//   mpc_bench --stage {1,2} --solves N [--variant dt3ms] [--seed S] [--shift X] [--cold]
//             [--new-contacts carry|cold] [--repeat R] [--json] [--dump DIR] [--profile]
//
// Each problem of a sequence comes from stage1_sequence/stage2_sequence (test/mpc/reference):
// the initial state moves, the trot phase advances by 3 ms per problem, yaw and footholds
// change, so A_k, B_k, c_k, the friction rows and the contact pattern all change between
// solves. Nothing is reused from one solve to the next except the warm start (the previous
// solution shifted by --shift steps, default solve period / prediction step = 0.1).
//
// --variant dt3ms solves the same sequence re-discretised at 3 ms per step (the continuous
// model is recovered from each step's exact zero-order-hold matrices, which is exact for
// these nilpotent models) with the same solvers: the step is data, not structure. Its
// default shift is then one step (solve period = prediction step).
//
// Times are std::chrono::steady_clock around the solve call only. --repeat R solves the whole
// sequence R times (each pass from a fresh workspace, so every pass does the same work) and
// keeps each problem's fastest time, which filters out preemption on a shared machine. --dump DIR writes every
// instance with its solution and status in the text format of docs/solver.md. --profile
// (only in the mpc_bench_profile build) adds the time per solver phase. --new-contacts says
// what a warm start does where the pattern of fixed inputs changed (QpOptions::on_new_contacts,
// default carry); the figures of those solves are also given on their own.
#include "test/mpc/ocp_convert.hpp"  // first: it lifts EIGEN_NO_MALLOC for this host code

#include "test/bench/flop_floor.hpp"

#include "mpc/generated/stage1_qp.hpp"
#include "mpc/generated/stage2_qp.hpp"
#include "test/mpc/reference/ocp_text.hpp"
#include "test/mpc/reference/random_ocp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace mpc = locopush::mpc;
namespace t = locopush::test;

namespace {

using Clock = std::chrono::steady_clock;

#ifdef LOCOPUSH_QP_PROFILE
double g_phase_us[mpc::core::kPhaseCount] = {};
int g_current_phase = -1;
Clock::time_point g_phase_start;
bool g_profiling = false;

void end_phase() {
  if (g_current_phase >= 0) {
    g_phase_us[g_current_phase] +=
        std::chrono::duration<double, std::micro>(Clock::now() - g_phase_start).count();
  }
  g_current_phase = -1;
}
#endif

struct Options {
  int stage = 2;
  int solves = 1000;
  bool dt3ms = false;
  std::uint64_t seed = 1;
  double shift = -1.0;  ///< -1: the solve period over the prediction step
  bool cold = false;
  mpc::NewContacts new_contacts = mpc::NewContacts::Carry;
  int repeat = 1;
  bool json = false;
  bool profile = false;
  std::string dump_dir;
};

void usage() {
  std::fprintf(stderr,
               "usage: mpc_bench --stage {1,2} --solves N [--variant dt3ms] [--seed S] [--shift X]\n"
               "                 [--cold] [--new-contacts carry|cold] [--repeat R] [--json] [--dump DIR]\n"
               "                 [--profile]\n");
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--stage" && has_value) {
      o.stage = std::atoi(argv[++i]);
    } else if (a == "--solves" && has_value) {
      o.solves = std::atoi(argv[++i]);
    } else if (a == "--variant" && has_value) {
      const std::string v = argv[++i];
      if (v != "dt3ms" && v != "default") return false;
      o.dt3ms = v == "dt3ms";
    } else if (a == "--seed" && has_value) {
      o.seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--shift" && has_value) {
      o.shift = std::atof(argv[++i]);
    } else if (a == "--repeat" && has_value) {
      o.repeat = std::atoi(argv[++i]);
    } else if (a == "--dump" && has_value) {
      o.dump_dir = argv[++i];
    } else if (a == "--new-contacts" && has_value) {
      const std::string v = argv[++i];
      if (v != "carry" && v != "cold") return false;
      o.new_contacts = v == "carry" ? mpc::NewContacts::Carry : mpc::NewContacts::Cold;
    } else if (a == "--cold") {
      o.cold = true;
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--profile") {
      o.profile = true;
    } else {
      return false;
    }
  }
  if (o.shift < 0.0) o.shift = t::kSolvePeriod / (o.dt3ms ? 0.003 : t::kStageDt);
  return (o.stage == 1 || o.stage == 2) && o.solves > 0 && o.repeat > 0;
}

// x' = Ac x + Bc u + cc recovered from the exact ZOH step (A, B, c) of a nilpotent Ac, then
// discretised again with step dt_to. log(A) = sum (-1)^{j+1} (A - I)^j / j terminates.
void rediscretise(t::OcpProblem& p, double dt_from, double dt_to) {
  const int n = p.nx;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  for (int k = 0; k < p.N; ++k) {
    const Eigen::MatrixXd X = p.A[k] - I;
    Eigen::MatrixXd term = X;
    Eigen::MatrixXd log_a = Eigen::MatrixXd::Zero(n, n);
    for (int j = 1; j <= n; ++j) {
      log_a += ((j % 2 == 1) ? 1.0 : -1.0) / j * term;
      term = term * X;
    }
    const Eigen::MatrixXd Ac = log_a / dt_from;
    // Gamma = sum_j Ac^j dt^{j+1} / (j+1)!, so B = Gamma Bc and c = Gamma cc.
    Eigen::MatrixXd gamma = Eigen::MatrixXd::Zero(n, n);
    Eigen::MatrixXd power = I;
    double coeff = dt_from;
    for (int j = 0; j <= n; ++j) {
      gamma += coeff * power;
      power = power * Ac;
      coeff *= dt_from / (j + 2);
    }
    const Eigen::MatrixXd Bc = gamma.lu().solve(p.B[k]);
    const Eigen::VectorXd cc = gamma.lu().solve(p.c[k]);
    t::zoh_nilpotent(Ac, Bc, cc, dt_to, p.A[k], p.B[k], p.c[k]);
  }
}

struct Figures {
  std::vector<double> times_us;
  std::vector<int> iterations;
  std::vector<long> flops_per_iteration;  ///< iteration_flops() of each problem's structure
  int status_count[mpc::kQpStatusCount] = {};
  double max_stationarity = 0.0;
  double max_primal = 0.0;
  double max_complementarity = 0.0;
};

// True when problem `cur`'s pattern of fixed inputs (lbu == ubu) differs from `prev`'s after
// the warm start's shift (one step when it shifts by half a step or more).
bool pattern_changed(const t::OcpProblem& prev, const t::OcpProblem& cur, double shift) {
  const int offset = shift >= 0.5 ? 1 : 0;
  for (int k = 0; k < cur.N; ++k) {
    const int kp = std::min(k + offset, cur.N - 1);
    for (int i = 0; i < cur.nu; ++i) {
      const bool fixed_now = cur.lbu[k](i) == cur.ubu[k](i);
      const bool fixed_before = prev.lbu[kp](i) == prev.ubu[kp](i);
      if (fixed_now != fixed_before) return true;
    }
  }
  return false;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

template <class Workspace>
constexpr bool kIsCondensed = std::is_same_v<Workspace, mpc::core::CondensedIpm<typename Workspace::Structure>>;

/// This core's throughput on the kernels of the stage's solver (flops per microsecond).
template <class Workspace>
double kernel_throughput() {
  if constexpr (kIsCondensed<Workspace>) {
    return locopush::bench::condensed_kernel_throughput<typename Workspace::Structure>();
  } else {
    return locopush::bench::small_kernel_throughput<typename Workspace::Structure>();
  }
}

template <class Workspace>
long problem_iteration_flops(const t::OcpProblem& p) {
  using St = typename Workspace::Structure;
  if constexpr (kIsCondensed<Workspace>) {
    long nv = 0;
    for (int k = 0; k < St::N; ++k) {
      for (int i = 0; i < St::nu; ++i) nv += p.lbu[k](i) == p.ubu[k](i) ? 0 : 1;
    }
    return locopush::bench::condensed_iteration_flops(nv);
  }
  int m[St::N];
  int rows[St::N];
  for (int k = 0; k < St::N; ++k) {
    m[k] = 0;
    rows[k] = 0;
    for (int i = 0; i < St::nu; ++i) {
      if (p.lbu[k](i) == p.ubu[k](i)) continue;
      ++m[k];
      rows[k] += locopush::bench::b_column_rows<St>(i);
    }
  }
  return locopush::bench::iteration_flops<St>(m, rows);
}

template <class Problem, class Workspace, class Convert>
bool run(const Options& o, const std::vector<t::OcpProblem>& sequence, Convert convert, Figures& f) {
  for (const t::OcpProblem& p : sequence) f.flops_per_iteration.push_back(problem_iteration_flops<Workspace>(p));
  std::vector<std::unique_ptr<Problem>> problems;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    problems.push_back(std::make_unique<Problem>());
    if (!convert(sequence[i], *problems.back())) {
      std::fprintf(stderr, "mpc_bench: problem %zu does not have the stage's structure\n", i);
      return false;
    }
  }
  mpc::QpOptions options;
  options.warm_start = o.cold ? mpc::WarmStart::Cold : mpc::WarmStart::Warm;
  options.shift_steps = o.shift;
  options.on_new_contacts = o.new_contacts;
  f.times_us.assign(sequence.size(), 0.0);
  f.iterations.assign(sequence.size(), 0);
  for (int pass = 0; pass < o.repeat; ++pass) {
    auto ws = std::make_unique<Workspace>();
    const bool last = pass + 1 == o.repeat;
    for (std::size_t i = 0; i < sequence.size(); ++i) {
#ifdef LOCOPUSH_QP_PROFILE
      g_profiling = o.profile && last;
#endif
      const Clock::time_point start = Clock::now();
      const mpc::QpResult r = ws->solve(*problems[i], options);
      const Clock::time_point stop = Clock::now();
#ifdef LOCOPUSH_QP_PROFILE
      end_phase();
      g_profiling = false;
#endif
      const double us = std::chrono::duration<double, std::micro>(stop - start).count();
      f.times_us[i] = pass == 0 ? us : std::min(f.times_us[i], us);
      f.iterations[i] = r.iterations;
      if (!last) continue;
      ++f.status_count[static_cast<int>(r.status)];
      if (r.status == mpc::QpStatus::Solved) {
        f.max_stationarity = std::max(f.max_stationarity, r.residuals.stationarity);
        f.max_primal = std::max(f.max_primal, r.residuals.primal);
        f.max_complementarity = std::max(f.max_complementarity, r.residuals.complementarity);
      }
      if (!o.dump_dir.empty()) {
        char name[64];
        std::snprintf(name, sizeof name, "/stage%d%s_%06zu.txt", o.stage, o.dt3ms ? "_dt3ms" : "", i);
        std::ofstream out(o.dump_dir + name);
        if (!out) {
          std::fprintf(stderr, "mpc_bench: cannot write %s%s\n", o.dump_dir.c_str(), name);
          return false;
        }
        const t::OcpSolution sol = t::solution_of(*ws);
        t::write_ocp_text(out, sequence[i], &sol, mpc::to_string(r.status));
      }
    }
  }
  return true;
}

}  // namespace

#ifdef LOCOPUSH_QP_PROFILE
namespace locopush::mpc::core {
void profile_phase(Phase phase) {
  if (!g_profiling) return;
  end_phase();
  g_current_phase = static_cast<int>(phase);
  g_phase_start = Clock::now();
}
}  // namespace locopush::mpc::core
#endif

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    usage();
    return 2;
  }
  if (!o.dump_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.dump_dir, ec);
    if (ec) {
      std::fprintf(stderr, "mpc_bench: cannot create %s: %s\n", o.dump_dir.c_str(), ec.message().c_str());
      return 2;
    }
  }
#ifndef LOCOPUSH_QP_PROFILE
  if (o.profile) {
    std::fprintf(stderr, "mpc_bench: --profile needs the mpc_bench_profile build\n");
    return 2;
  }
#endif
  std::vector<t::OcpProblem> sequence =
      o.stage == 1 ? t::stage1_sequence(o.seed, o.solves) : t::stage2_sequence(o.seed, o.solves);
  if (o.dt3ms) {
    for (t::OcpProblem& p : sequence) rediscretise(p, t::kStageDt, 0.003);
  }
  Figures f;
  std::size_t workspace_bytes = 0;
  std::size_t problem_bytes = 0;
  int cap = 0;
  bool ok = false;
  auto c1 = [](const t::OcpProblem& p, auto& q) { return t::to_stage1(p, q); };
  auto c2 = [](const t::OcpProblem& p, auto& q) { return t::to_stage2(p, q); };
  if (o.stage == 1) {
    ok = run<mpc::stage1::Problem, mpc::stage1::Workspace>(o, sequence, c1, f);
    workspace_bytes = sizeof(mpc::stage1::Workspace);
    problem_bytes = sizeof(mpc::stage1::Problem);
    cap = mpc::stage1::Structure::kMaxIterations;
  } else {
    ok = run<mpc::stage2::Problem, mpc::stage2::Workspace>(o, sequence, c2, f);
    workspace_bytes = sizeof(mpc::stage2::Workspace);
    problem_bytes = sizeof(mpc::stage2::Problem);
    cap = mpc::stage2::Structure::kMaxIterations;
  }
  if (!ok) return 1;

  // The solves whose warm start met a new pattern of fixed inputs, on their own.
  std::vector<double> change_us;
  std::vector<double> change_its;
  for (std::size_t i = 1; i < sequence.size(); ++i) {
    if (!pattern_changed(sequence[i - 1], sequence[i], o.shift)) continue;
    change_us.push_back(f.times_us[i]);
    change_its.push_back(f.iterations[i]);
  }
  const bool any_change = !change_us.empty();
  const double change_median = any_change ? percentile(change_us, 0.5) : 0.0;
  const double change_max = any_change ? *std::max_element(change_us.begin(), change_us.end()) : 0.0;
  const double change_it_median = any_change ? percentile(change_its, 0.5) : 0.0;
  const double change_it_max = any_change ? *std::max_element(change_its.begin(), change_its.end()) : 0.0;
  const char* new_contacts = o.new_contacts == mpc::NewContacts::Carry ? "carry" : "cold";

  // The floor: each solve's iterations times its iteration's flops, at the throughput this
  // core reaches on the stage's own small products. The fit time = fixed + ratio * floor over
  // the solves that iterated gives the cost per iteration relative to the floor (ratio) and
  // the cost of a solve that no iteration explains (setup, checks, the warm start).
  const double throughput = o.stage == 1 ? kernel_throughput<mpc::stage1::Workspace>()
                                         : kernel_throughput<mpc::stage2::Workspace>();
  std::vector<double> floor_iteration_us;
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int fitted = 0;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const double per_iteration = static_cast<double>(f.flops_per_iteration[i]) / throughput;
    floor_iteration_us.push_back(per_iteration);
    if (f.iterations[i] < 1) continue;
    const double x = f.iterations[i] * per_iteration;
    sx += x;
    sy += f.times_us[i];
    sxx += x * x;
    sxy += x * f.times_us[i];
    ++fitted;
  }
  const double denominator = fitted * sxx - sx * sx;
  const double ratio_to_floor = denominator > 0.0 ? (fitted * sxy - sx * sy) / denominator : 0.0;
  const double fixed_us = fitted > 0 ? (sy - ratio_to_floor * sx) / fitted : 0.0;
  const double floor_us = percentile(floor_iteration_us, 0.5);
  std::vector<double> flops(f.flops_per_iteration.begin(), f.flops_per_iteration.end());
  const double flops_median = percentile(flops, 0.5);

  std::vector<double> its(f.iterations.begin(), f.iterations.end());
  const double median = percentile(f.times_us, 0.5);
  const double p99 = percentile(f.times_us, 0.99);
  const double max = *std::max_element(f.times_us.begin(), f.times_us.end());
  const double it_median = percentile(its, 0.5);
  const int it_max = *std::max_element(f.iterations.begin(), f.iterations.end());
  double it_mean = 0.0;
  for (int i : f.iterations) it_mean += i;
  it_mean /= static_cast<double>(f.iterations.size());
  const char* variant = o.dt3ms ? "dt3ms" : "default";
  if (o.json) {
    std::printf("{\"stage\": %d, \"variant\": \"%s\", \"solves\": %d, \"repeat\": %d, \"warm_start\": %s, "
                "\"shift_steps\": %.6g, \"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, "
                "\"iterations_median\": %.1f, \"iterations_mean\": %.3f, \"iterations_max\": %d, "
                "\"iteration_cap\": %d, \"workspace_bytes\": %zu, \"problem_bytes\": %zu, "
                "\"max_stationarity\": %.3e, \"max_primal\": %.3e, \"max_complementarity\": %.3e, "
                "\"status\": {",
                o.stage, variant, o.solves, o.repeat, o.cold ? "false" : "true", o.shift, median, p99, max,
                it_median, it_mean, it_max, cap, workspace_bytes, problem_bytes, f.max_stationarity,
                f.max_primal, f.max_complementarity);
    for (int s = 0; s < mpc::kQpStatusCount; ++s) {
      std::printf("%s\"%s\": %d", s ? ", " : "", mpc::kQpStatusNames[s], f.status_count[s]);
    }
    std::printf("}, \"flops_per_iteration\": %.0f, \"throughput_flops_per_us\": %.1f, "
                "\"floor_us_per_iteration\": %.3f, \"ratio_to_floor\": %.3f, \"fixed_us_per_solve\": %.3f",
                flops_median, throughput, floor_us, ratio_to_floor, fixed_us);
    std::printf(", \"new_contacts\": \"%s\", \"pattern_change\": {\"solves\": %zu, \"median_us\": %.3f, "
                "\"max_us\": %.3f, \"iterations_median\": %.1f, \"iterations_max\": %.0f}",
                new_contacts, change_us.size(), change_median, change_max, change_it_median, change_it_max);
#ifdef LOCOPUSH_QP_PROFILE
    if (o.profile) {
      const char* names[mpc::core::kPhaseCount] = {"setup", "residuals", "factorisation",
                                                   "back_substitution", "step_length"};
      std::printf(", \"phase_us_per_solve\": {");
      for (int i = 0; i < mpc::core::kPhaseCount; ++i) {
        std::printf("%s\"%s\": %.3f", i ? ", " : "", names[i], g_phase_us[i] / o.solves);
      }
      std::printf("}");
    }
#endif
    std::printf("}\n");
  } else {
    std::printf("mpc_bench stage %d (%s), %d closed-loop solves, %s start (shift %.3g steps)%s\n",
                o.stage, variant, o.solves, o.cold ? "cold" : "warm", o.shift,
                o.repeat > 1 ? ", fastest of the passes per problem" : "");
    std::printf("  solve time [us]: median %.2f  p99 %.2f  max %.2f\n", median, p99, max);
    std::printf("  iterations: median %.0f  mean %.2f  max %d  (cap %d)\n", it_median, it_mean, it_max, cap);
    std::printf("  new fixed-input pattern (%s): %zu solves, time median %.2f max %.2f us, iterations "
                "median %.0f max %.0f\n",
                new_contacts, change_us.size(), change_median, change_max, change_it_median, change_it_max);
    std::printf("  floor: %.0f flops per iteration (median), %.0f flops/us on the stage's products -> "
                "floor_us_per_iteration %.3f; fit over %d solves: ratio_to_floor %.2f, fixed %.2f us per solve\n",
                flops_median, throughput, floor_us, fitted, ratio_to_floor, fixed_us);
    std::printf("  workspace %zu B, problem data %zu B\n", workspace_bytes, problem_bytes);
    std::printf("  largest KKT residuals of solved problems: stationarity %.2e  primal %.2e  "
                "complementarity %.2e\n",
                f.max_stationarity, f.max_primal, f.max_complementarity);
    std::printf("  status:");
    for (int s = 0; s < mpc::kQpStatusCount; ++s) {
      std::printf(" %s %d", mpc::kQpStatusNames[s], f.status_count[s]);
    }
    std::printf("\n");
#ifdef LOCOPUSH_QP_PROFILE
    if (o.profile) {
      const char* names[mpc::core::kPhaseCount] = {"setup", "residuals", "factorisation",
                                                   "back-substitution", "step length"};
      std::printf("  time per solve by phase [us]:");
      for (int i = 0; i < mpc::core::kPhaseCount; ++i) {
        std::printf(" %s %.2f", names[i], g_phase_us[i] / o.solves);
      }
      std::printf("\n");
    }
#endif
  }
  return f.status_count[static_cast<int>(mpc::QpStatus::Solved)] == o.solves ? 0 : 1;
}
