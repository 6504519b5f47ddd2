// Extreme-value statistics for the WCET report (host code): block maxima, a Gumbel fit by
// maximum likelihood, its goodness of fit (Kolmogorov-Smirnov and Anderson-Darling), two
// independence checks on the maxima (lag-1 autocorrelation and a runs test) and the quantile
// at a per-run exceedance probability.
//
// Measurement-based probabilistic WCET (MBPTA): if run times are independent and identically
// distributed, the maxima of blocks of B runs tend to a generalised extreme-value law; the
// Gumbel law G(x) = exp(-exp(-(x - mu) / beta)) is its light-tailed case. One run exceeds x
// with probability p when a block of B runs does with 1 - (1 - p)^B, so the per-run quantile
// is the block quantile at that probability.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace locopush::wcet {

inline constexpr double kEulerGamma = 0.57721566490153286061;
inline constexpr double kPi = 3.14159265358979323846;

struct Gumbel {
  double mu = 0.0;    ///< location
  double beta = 1.0;  ///< scale (> 0)
  bool ok = false;    ///< the fit converged to finite parameters

  double cdf(double x) const { return std::exp(-std::exp(-(x - mu) / beta)); }
  /// The x with cdf(x) = 1 - q (q: exceedance probability of one block), accurate for tiny q.
  double quantile_exceedance(double q) const { return mu - beta * std::log(-std::log1p(-q)); }
};

/// Maxima of consecutive blocks of `block` samples (a last, partial block is dropped).
inline std::vector<double> block_maxima(const std::vector<double>& x, std::size_t block) {
  std::vector<double> m;
  if (block == 0) return m;
  for (std::size_t i = 0; i + block <= x.size(); i += block) {
    m.push_back(*std::max_element(x.begin() + static_cast<std::ptrdiff_t>(i),
                                  x.begin() + static_cast<std::ptrdiff_t>(i + block)));
  }
  return m;
}

inline double mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return x.empty() ? 0.0 : s / static_cast<double>(x.size());
}

inline double stddev(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  const double m = mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

/// Maximum-likelihood Gumbel fit. The scale solves
///   beta = mean(x) - sum x_i w_i / sum w_i,  w_i = exp(-(x_i - max) / beta)
/// (Newton's method from the moment estimate, bisection as a safeguard); then
///   mu = -beta log(mean(exp(-x_i / beta))).
inline Gumbel fit_gumbel(const std::vector<double>& x) {
  Gumbel g;
  if (x.size() < 3) return g;
  const double m = mean(x);
  const double sd = stddev(x);
  const double xmax = *std::max_element(x.begin(), x.end());
  const double xmin = *std::min_element(x.begin(), x.end());
  if (!(sd > 0.0) || !std::isfinite(sd)) {
    // All maxima equal: a degenerate law at that value.
    g.mu = m;
    g.beta = std::max(1e-12, 1e-9 * std::fabs(m));
    g.ok = true;
    return g;
  }
  // f(beta) = beta - mean + sum x w / sum w; increasing in beta, root bracketed below.
  auto f = [&](double beta, double* df) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (double v : x) {
      const double w = std::exp(-(v - xmax) / beta);  // shift: no overflow
      s0 += w;
      s1 += v * w;
      s2 += v * v * w;
    }
    const double a = s1 / s0;
    if (df) {
      const double var_w = s2 / s0 - a * a;  // d(a)/d(beta) = var_w / beta^2
      *df = 1.0 + var_w / (beta * beta);
    }
    return beta - m + a;
  };
  double lo = 1e-9 * (xmax - xmin + std::fabs(m)) + 1e-300, hi = 10.0 * sd + (xmax - xmin);
  while (f(hi, nullptr) < 0.0 && hi < 1e300) hi *= 2.0;
  double beta = sd * std::sqrt(6.0) / kPi;  // moments
  if (!(beta > lo && beta < hi)) beta = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    double df = 0.0;
    const double fv = f(beta, &df);
    if (fv > 0.0) hi = beta; else lo = beta;
    double next = beta - fv / df;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::fabs(next - beta) <= 1e-12 * beta) {
      beta = next;
      break;
    }
    beta = next;
  }
  double s = 0.0;
  for (double v : x) s += std::exp(-(v - xmax) / beta);
  g.beta = beta;
  g.mu = xmax - beta * std::log(s / static_cast<double>(x.size()));
  g.ok = std::isfinite(g.mu) && std::isfinite(g.beta) && g.beta > 0.0;
  return g;
}

/// The Kolmogorov distribution's survival function Q(lambda) = P(sqrt(n) D > lambda).
inline double kolmogorov_q(double lambda) {
  if (lambda < 1e-3) return 1.0;
  double s = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * lambda * lambda);
    s += (k % 2 == 1 ? 2.0 : -2.0) * term;
    if (term < 1e-16) break;
  }
  return std::clamp(s, 0.0, 1.0);
}

struct FitQuality {
  double ks_d = 0.0;       ///< Kolmogorov-Smirnov statistic
  double ks_p = 0.0;       ///< its p-value (parameters estimated from the same data: optimistic)
  double ad_a2 = 0.0;      ///< Anderson-Darling statistic A^2
  double ad_a2_star = 0.0; ///< A^2 (1 + 0.2 / sqrt(n)), Stephens' form for a fitted Gumbel law
  bool ad_pass_5pct = false;  ///< ad_a2_star below 0.757, the 5 % critical value for that case
};

inline FitQuality fit_quality(std::vector<double> x, const Gumbel& g) {
  FitQuality q;
  const std::size_t n = x.size();
  if (n == 0) return q;
  std::sort(x.begin(), x.end());
  const double dn = static_cast<double>(n);
  double d = 0.0, a2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double F = std::clamp(g.cdf(x[i]), 1e-300, 1.0 - 1e-16);
    d = std::max(d, std::max(F - static_cast<double>(i) / dn, static_cast<double>(i + 1) / dn - F));
    const double Fr = std::clamp(g.cdf(x[n - 1 - i]), 1e-300, 1.0 - 1e-16);
    a2 += (2.0 * static_cast<double>(i) + 1.0) * (std::log(F) + std::log1p(-Fr));
  }
  q.ks_d = d;
  const double sn = std::sqrt(dn);
  q.ks_p = kolmogorov_q((sn + 0.12 + 0.11 / sn) * d);
  q.ad_a2 = -dn - a2 / dn;
  q.ad_a2_star = q.ad_a2 * (1.0 + 0.2 / sn);
  q.ad_pass_5pct = q.ad_a2_star < 0.757;
  return q;
}

/// Lag-1 autocorrelation; |r| below 1.96 / sqrt(n) is consistent with independence at 5 %.
inline double lag1_autocorrelation(const std::vector<double>& x) {
  if (x.size() < 3) return 0.0;
  const double m = mean(x);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    den += (x[i] - m) * (x[i] - m);
    if (i + 1 < x.size()) num += (x[i] - m) * (x[i + 1] - m);
  }
  return den > 0.0 ? num / den : 0.0;
}

struct RunsTest {
  int runs = 0;
  double z = 0.0;  ///< standardised number of runs
  double p = 1.0;  ///< two-sided p-value
};

/// Wald-Wolfowitz runs test above/below the median (values equal to it are skipped).
inline RunsTest runs_test(const std::vector<double>& x) {
  RunsTest r;
  if (x.size() < 3) return r;
  std::vector<double> s = x;
  std::sort(s.begin(), s.end());
  const double med = 0.5 * (s[(s.size() - 1) / 2] + s[s.size() / 2]);
  double n1 = 0.0, n2 = 0.0;
  int last = 0;
  for (double v : x) {
    if (v == med) continue;
    const int side = v > med ? 1 : -1;
    if (side > 0) n1 += 1.0; else n2 += 1.0;
    if (side != last) ++r.runs;
    last = side;
  }
  const double n = n1 + n2;
  if (n1 < 1.0 || n2 < 1.0) return r;
  const double mean_runs = 2.0 * n1 * n2 / n + 1.0;
  const double var = 2.0 * n1 * n2 * (2.0 * n1 * n2 - n) / (n * n * (n - 1.0));
  if (!(var > 0.0)) return r;
  r.z = (r.runs - mean_runs) / std::sqrt(var);
  r.p = std::erfc(std::fabs(r.z) / std::sqrt(2.0));
  return r;
}

/// The per-run quantile from a fit to maxima of blocks of `block` runs: the x that one run
/// exceeds with probability `p_run`.
inline double pwcet(const Gumbel& g, double p_run, std::size_t block) {
  // 1 - (1 - p)^B, computed without cancellation.
  const double q_block = -std::expm1(static_cast<double>(block) * std::log1p(-p_run));
  return g.quantile_exceedance(q_block);
}

/// Value at quantile q in [0, 1] of sorted data (nearest rank).
inline double sorted_quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double pos = std::ceil(q * static_cast<double>(sorted.size()));
  std::size_t i = pos < 1.0 ? 0 : static_cast<std::size_t>(pos) - 1;
  if (i >= sorted.size()) i = sorted.size() - 1;
  return sorted[i];
}

}  // namespace locopush::wcet
