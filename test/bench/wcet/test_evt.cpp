// The WCET report's extreme-value statistics on synthetic data with known answers.
#include "test/bench/wcet/evt.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <random>
#include <vector>

using namespace locopush::wcet;

namespace {

std::vector<double> gumbel_samples(double mu, double beta, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(1e-12, 1.0 - 1e-12);
  std::vector<double> x(static_cast<std::size_t>(n));
  for (double& v : x) v = mu - beta * std::log(-std::log(u(rng)));  // inverse CDF
  return x;
}

}  // namespace

TEST_GROUP(Evt) {};

TEST(Evt, GumbelFitRecoversTheParametersOfGumbelSamples) {
  const std::vector<double> x = gumbel_samples(120.0, 7.5, 4000, 11);
  const Gumbel g = fit_gumbel(x);
  CHECK_TRUE(g.ok);
  // Standard errors of the ML estimates at n = 4000: about 1.07 beta / sqrt(n) and
  // 0.78 beta / sqrt(n), i.e. 0.13 and 0.09; allow four of them.
  DOUBLES_EQUAL(120.0, g.mu, 0.55);
  DOUBLES_EQUAL(7.5, g.beta, 0.4);
}

TEST(Evt, FitIsEquivariantUnderShiftAndScale) {
  const std::vector<double> x = gumbel_samples(0.0, 1.0, 500, 3);
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) y[i] = 40.0 + 3.0 * x[i];
  const Gumbel gx = fit_gumbel(x), gy = fit_gumbel(y);
  DOUBLES_EQUAL(40.0 + 3.0 * gx.mu, gy.mu, 1e-7);
  DOUBLES_EQUAL(3.0 * gx.beta, gy.beta, 1e-8);
}

TEST(Evt, QuantileAtOneInABillionMatchesTheClosedForm) {
  Gumbel g;
  g.mu = 100.0;
  g.beta = 5.0;
  // x = mu - beta ln(-ln(1 - q)); for q = 1e-9, -ln(1 - q) = 1e-9 (1 + 5e-10) to double accuracy.
  const double expected = 100.0 - 5.0 * std::log(1e-9);
  DOUBLES_EQUAL(expected, g.quantile_exceedance(1e-9), 1e-8);
  DOUBLES_EQUAL(100.0 + 5.0 * 20.72326583694641, pwcet(g, 1e-9, 1), 1e-6);
  DOUBLES_EQUAL(1.0 - 1e-9, g.cdf(g.quantile_exceedance(1e-9)), 1e-15);
  // Blocks of 1000 runs: a run exceeds x with 1e-9 when a block does with about 1e-6.
  DOUBLES_EQUAL(100.0 - 5.0 * std::log(1000.0 * 1e-9), pwcet(g, 1e-9, 1000), 1e-5);
}

TEST(Evt, GoodnessOfFitAcceptsGumbelDataAndRejectsUniformData) {
  const std::vector<double> x = gumbel_samples(10.0, 2.0, 300, 5);
  const FitQuality good = fit_quality(x, fit_gumbel(x));
  CHECK_TRUE(good.ks_p > 0.05);
  CHECK_TRUE(good.ad_pass_5pct);

  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> flat(300);
  for (double& v : flat) v = u(rng);
  const FitQuality bad = fit_quality(flat, fit_gumbel(flat));
  CHECK_FALSE(bad.ad_pass_5pct);
  CHECK_TRUE(bad.ad_a2_star > good.ad_a2_star);
}

TEST(Evt, KolmogorovSurvivalFunctionHasItsKnownValues) {
  DOUBLES_EQUAL(0.05, kolmogorov_q(1.3581), 1e-4);  // the 5 % critical value
  DOUBLES_EQUAL(0.01, kolmogorov_q(1.6276), 1e-4);
  DOUBLES_EQUAL(1.0, kolmogorov_q(0.0), 0.0);
}

TEST(Evt, IndependenceChecksSeeCorrelationAndAlternation) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> white(2000), ar(2000), alternating(200);
  double a = 0.0;
  for (std::size_t i = 0; i < white.size(); ++i) {
    white[i] = n01(rng);
    a = 0.8 * a + n01(rng);
    ar[i] = a;
  }
  for (std::size_t i = 0; i < alternating.size(); ++i) alternating[i] = (i % 2 == 0) ? 1.0 : -1.0;
  CHECK_TRUE(std::fabs(lag1_autocorrelation(white)) < 1.96 / std::sqrt(2000.0) * 1.5);
  DOUBLES_EQUAL(0.8, lag1_autocorrelation(ar), 0.05);
  CHECK_TRUE(runs_test(white).p > 0.01);
  CHECK_TRUE(runs_test(ar).p < 1e-6);            // too few runs
  const RunsTest alt = runs_test(alternating);
  CHECK_EQUAL(200, alt.runs);
  CHECK_TRUE(alt.z > 5.0 && alt.p < 1e-6);       // too many runs
}

TEST(Evt, BlockMaximaTakeEachFullBlocksLargest) {
  const std::vector<double> x = {1, 5, 2, 7, 3, 3, 9};
  const std::vector<double> m = block_maxima(x, 3);
  LONGS_EQUAL(2, m.size());
  DOUBLES_EQUAL(5.0, m[0], 0.0);
  DOUBLES_EQUAL(7.0, m[1], 0.0);
}

TEST(Evt, NearestRankQuantiles) {
  const std::vector<double> s = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  DOUBLES_EQUAL(5.0, sorted_quantile(s, 0.5), 0.0);
  DOUBLES_EQUAL(10.0, sorted_quantile(s, 0.99), 0.0);
  DOUBLES_EQUAL(1.0, sorted_quantile(s, 0.0), 0.0);
  DOUBLES_EQUAL(10.0, sorted_quantile(s, 1.0), 0.0);
}
