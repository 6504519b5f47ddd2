#include "firmware/estimation/box_params_estimator.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "alloc_counter.hpp"

using namespace locopush::estimation;

namespace {

constexpr double kG = 9.81;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A box sliding along a gently turning path with a speed that oscillates at 2 Hz (a trotting
// robot's push) and 0.7 Hz. The force is the one that makes the box move exactly so:
// F = m dv/dt + mu m g v/|v|. Everything analytic, so the truth is exact at any time.
struct Box {
  double m = 8.0, mu = 0.3;
  double v0 = 0.25, a2 = 0.07, a07 = 0.05, turn_radps = 0.15;
  bool stuck = false;  ///< at rest, pushed with half the friction force: it does not slide
  double speed(double t) const {
    return v0 + a2 * std::sin(2 * M_PI * 2.0 * t) + a07 * std::sin(2 * M_PI * 0.7 * t);
  }
  double speed_rate(double t) const {
    return a2 * 2 * M_PI * 2.0 * std::cos(2 * M_PI * 2.0 * t) +
           a07 * 2 * M_PI * 0.7 * std::cos(2 * M_PI * 0.7 * t);
  }
  void velocity(double t, double& vx, double& vy) const {
    const double s = stuck ? 0.0 : speed(t);
    vx = s * std::cos(turn_radps * t);
    vy = s * std::sin(turn_radps * t);
  }
  void force(double t, double& fx, double& fy) const {
    const double c = std::cos(turn_radps * t), s = std::sin(turn_radps * t);
    const double along = stuck ? 0.5 * mu * m * kG : m * speed_rate(t) + mu * m * kG;
    const double across = stuck ? 0.0 : m * speed(t) * turn_radps;  // centripetal
    fx = along * c - across * s;
    fy = along * s + across * c;
  }
};

struct Run {
  BoxParamsEstimate final;
  double mass_err = 0.0, mu_err = 0.0;  ///< relative, at the end
  double t_within_15 = 0.0;             ///< from then on both errors stay below 15 %
};

struct NoHook {
  void operator()(int /*tick*/, TimeUs /*t_us*/) const {}
};

struct Sim {
  double delay_s = 0.010;     ///< mocap sample age on arrival
  double noise_mps = 0.02;    ///< white velocity noise
  double seconds = 10.0;
  double t0_s = 0.0;          ///< start time (to continue a run)
  double yank_from_s = -1.0;  ///< a hand yanks the box for 0.3 s from then (< 0: never)
  bool contact = true;
  double contact_lost_from_s = -1.0;  ///< the head leaves the face for 0.1 s (< 0: never)
  int drop_tick_every = 0;            ///< every n-th force tick goes missing (0: none)
  int unmeasured_every = 0;           ///< every n-th force tick the caller could not measure
};

// 1 kHz force ticks (with 1.5 N noise); at 100 Hz the box velocity at its sample time, `delay`
// late, with white noise. `hook` runs first at every tick and may inject inputs of its own.
template <class Hook = NoHook>
Run push(BoxParamsEstimator& est, const Box& box, const Sim& sim = Sim{}, Hook hook = Hook{}) {
  std::mt19937 rng(42);
  std::normal_distribution<double> nf(0.0, 1.5), nv(0.0, sim.noise_mps);
  const TimeUs delay_us = static_cast<TimeUs>(std::llround(sim.delay_s * 1e6));
  Run r;
  const int k0 = static_cast<int>(std::lround(sim.t0_s * 1000));
  const int k1 = k0 + static_cast<int>(std::lround(sim.seconds * 1000));
  for (int k = k0; k <= k1; ++k) {
    const TimeUs t_us = TimeUs{k} * 1000;
    hook(k, t_us);
    double fx, fy;
    box.force(k * 1e-3, fx, fy);
    const double tf = k * 1e-3, lost = sim.contact_lost_from_s;
    const bool contact = sim.contact && !(lost >= 0 && tf >= lost && tf < lost + 0.1);
    const bool dropped = sim.drop_tick_every > 0 && k % sim.drop_tick_every == 0;
    const bool unmeasured = sim.unmeasured_every > 0 && k % sim.unmeasured_every == 0;
    if (unmeasured) {
      CHECK_TRUE(est.on_no_force(t_us, contact) == BoxParamsStatus::Unmeasured);
    } else if (!dropped) {
      est.on_force(t_us, fx + nf(rng), fy + nf(rng), contact);
    }
    const TimeUs ts = t_us - delay_us;
    if (ts >= 0 && ts % 10000 == 0) {
      double vx, vy;
      const double t = ts * 1e-6;
      box.velocity(t, vx, vy);
      // The yank: the velocity jumps by 0.8 m/s, unexplained by the push.
      const bool yanked = sim.yank_from_s >= 0 && t >= sim.yank_from_s && t < sim.yank_from_s + 0.3;
      est.on_box_motion(ts, vx + nv(rng) + (yanked ? 0.8 : 0.0), vy + nv(rng), false);
    }
    const BoxParamsEstimate e = est.estimate();
    r.mass_err = std::fabs(e.mass_kg - box.m) / box.m;
    r.mu_err = std::fabs(e.mu - box.mu) / box.mu;
    if (r.mass_err > 0.15 || r.mu_err > 0.15) r.t_within_15 = (k - k0 + 1) * 1e-3;
  }
  r.final = est.estimate();
  return r;
}

void check_sane(const BoxParamsEstimate& e) {
  CHECK_TRUE(std::isfinite(e.mass_kg) && std::isfinite(e.mu) && std::isfinite(e.friction_force_N));
  CHECK_TRUE(std::isfinite(e.mass_sigma_kg) && std::isfinite(e.mu_sigma));
  CHECK_TRUE(e.mass_kg >= 0.5 && e.mass_kg <= 40.0);
  CHECK_TRUE(e.mu >= 0.05 && e.mu <= 1.2);
  CHECK_TRUE(e.confidence >= 0.0 && e.confidence <= 1.0);
}

void check_prior(const BoxParamsEstimate& e) {
  DOUBLES_EQUAL(5.0, e.mass_kg, 1e-12);
  DOUBLES_EQUAL(0.5, e.mu, 1e-12);
  LONGS_EQUAL(0, e.updates);
  CHECK_FALSE(e.converged);
}

}  // namespace

TEST_GROUP(BoxParamsEstimator) {
  BoxParamsEstimator est;
  void report(const char* name, const Run& r) {
    std::printf("\n  %s: mass %.2f kg (err %.1f %%), mu %.3f (err %.1f %%), within 15 %% from "
                "%.2f s, %u updates, confidence %.2f\n",
                name, r.final.mass_kg, 100 * r.mass_err, r.final.mu, 100 * r.mu_err,
                r.t_within_15, r.final.updates, r.final.confidence);
  }
};

TEST(BoxParamsEstimator, StartsAtThePrior) { check_prior(est.estimate()); }

TEST(BoxParamsEstimator, LearnsAHeavySlipperyBoxThroughDelayAndNoise) {
  Box box;
  box.m = 8.0;
  box.mu = 0.3;
  const Run r = push(est, box);
  report("8 kg / 0.3, 10 ms, 0.02 m/s", r);
  CHECK_TRUE(r.mass_err < 0.15 && r.mu_err < 0.15);
  CHECK_TRUE(r.t_within_15 < 10.0);
  CHECK_TRUE(r.final.converged);
  CHECK_FALSE(r.final.at_bound);
  DOUBLES_EQUAL(box.mu * box.m * kG, r.final.friction_force_N, 0.1 * box.mu * box.m * kG);
}

TEST(BoxParamsEstimator, LearnsALightGrippyBoxThroughDelayAndNoise) {
  BoxParamsEstimatorParams p;
  p.velocity_sigma_mps = 0.03;
  CHECK_TRUE(est.configure(p));
  Box box;
  box.m = 2.0;
  box.mu = 0.7;
  const Run r = push(est, box, Sim{0.025, 0.03});
  report("2 kg / 0.7, 25 ms, 0.03 m/s", r);
  CHECK_TRUE(r.mass_err < 0.15 && r.mu_err < 0.15);
  // Tighter than asked: integrating the force over the arrival times instead (25 ms late)
  // costs about 8 % in mass here.
  CHECK_TRUE(r.mass_err < 0.05 && r.mu_err < 0.05);
  CHECK_TRUE(r.t_within_15 < 10.0);
}

TEST(BoxParamsEstimator, LearnsWithForgettingToo) {
  BoxParamsEstimatorParams p;
  p.memory_s = 3.0;
  CHECK_TRUE(est.configure(p));
  Box box;
  box.m = 8.0;
  box.mu = 0.3;
  const Run r = push(est, box);
  report("8 kg / 0.3, 3 s memory", r);
  CHECK_TRUE(r.mass_err < 0.15 && r.mu_err < 0.15);
}

TEST(BoxParamsEstimator, NothingUpdatesWithoutHeadContact) {
  Box box;
  Sim sim;
  sim.contact = false;
  push(est, box, sim);
  check_prior(est.estimate());
  CHECK_TRUE(est.counters().skipped_no_contact >= 900);  // a window per 10 ms sample
}

TEST(BoxParamsEstimator, NothingUpdatesWhileTheBoxSticks) {
  Box box;
  box.stuck = true;
  push(est, box);
  check_prior(est.estimate());
  CHECK_TRUE(est.counters().skipped_slow >= 900);  // of 1000 samples
}

// Constant push, constant speed, straight: every window says F = mu m g and nothing else
// (the pushes differ by force noise only). The friction force is learnt; the mass and its
// sigma stay at the prior although the truth is 8 kg, and mu = F_f / (m0 g) is as uncertain
// as the mass.
// The firmware's box velocity is a difference of mocap positions 40 ms apart: the mean
// velocity over that span. Two such velocities differ by the push integrated with a ramp of
// that width at each end, not over the bare interval between their stamps; with a push that
// swings at the trot's 3.3 Hz, the bare interval reads the mass high. Exact positions of a
// box on a straight line (no noise), 100 Hz, 10 ms late, the difference as BoxLearning makes
// it: told the span, the estimate is the truth; told 0 (an instantaneous velocity), not.
TEST(BoxParamsEstimator, AVelocityFromPositionsIsMatchedByTheImpulsesAveraging) {
  const double m = 8.0, mu = 0.3, v0 = 0.25, amp = 0.06, f = 1.0 / 0.3;
  const double w = 2 * M_PI * f;
  auto pos = [&](double t) { return v0 * t - amp / w * std::cos(w * t); };
  double err[2];
  for (int told_span = 0; told_span < 2; ++told_span) {
    BoxParamsEstimator e;
    BoxParamsEstimatorParams p;
    p.prior_mass_kg = m;  // from the truth: only a bias can move it
    p.prior_mu = mu;
    CHECK_TRUE(e.configure(p));
    BoxVelocityDifference diff;
    for (int k = 0; k <= 20000; ++k) {
      const double t = k * 1e-3;
      const double speed_rate = amp * w * std::cos(w * t);  // of v = v0 + amp sin(w t)
      e.on_force(TimeUs{k} * 1000, m * speed_rate + mu * m * kG, 0.0, true);
      const TimeUs ts = TimeUs{k} * 1000 - 10000;
      if (ts >= 0 && ts % 10000 == 0) {
        TimeUs tv = 0;
        double vx = 0.0, vy = 0.0;
        bool restarted = false;
        if (diff.on_position(ts, pos(ts * 1e-6), 0.0, false, tv, vx, vy, restarted)) {
          LONGS_EQUAL(40000, diff.span_us());
          e.on_box_motion(tv, vx, vy, restarted, told_span ? diff.span_us() : 0);
        }
      }
    }
    const BoxParamsEstimate r = e.estimate();
    CHECK_TRUE(r.updates > 1000);
    err[told_span] = r.mass_kg / m - 1.0;
    std::printf("\n  velocity from positions, 40 ms span %s: mass %.3f kg, mu %.4f", told_span ? "told" : "not told",
                r.mass_kg, r.mu);
    if (told_span) DOUBLES_EQUAL(mu, r.mu, 0.003 * mu);
  }
  CHECK_TRUE(std::fabs(err[1]) < 0.005);  // told: within half a percent
  CHECK_TRUE(err[0] > 0.02);              // not told: at least 2 % heavy
}

TEST(BoxParamsEstimator, ConstantPushLearnsTheFrictionForceButNotTheMass) {
  const BoxParamsEstimate prior = est.estimate();
  Box box;
  box.a2 = box.a07 = box.turn_radps = 0.0;
  const Run r = push(est, box);
  const double f_true = box.mu * box.m * kG;
  DOUBLES_EQUAL(f_true, r.final.friction_force_N, 0.02 * f_true);
  DOUBLES_EQUAL(5.0, r.final.mass_kg, 1e-12);
  DOUBLES_EQUAL(prior.mass_sigma_kg, r.final.mass_sigma_kg, 1e-12);
  DOUBLES_EQUAL(f_true / (5.0 * kG), r.final.mu, 0.02 * f_true / (5.0 * kG));
  CHECK_TRUE(r.final.mu_sigma > 0.5 * r.final.mu * (2.5 / 5.0));  // the mass's relative sigma
  CHECK_FALSE(r.final.converged);
  CHECK_TRUE(r.final.updates >= 900);
  CHECK_TRUE(est.counters().no_excitation == r.final.updates);
}

// 60 kg is beyond the 40 kg bound: the mass stops there, the friction force (what the
// measured windows pin down) is still right, and the estimate does not claim convergence.
TEST(BoxParamsEstimator, ABoxHeavierThanTheBoundStopsAtTheBoundWithTheRightFrictionForce) {
  Box box;
  box.m = 60.0;
  box.mu = 0.5;
  const Run r = push(est, box);
  check_sane(r.final);
  DOUBLES_EQUAL(40.0, r.final.mass_kg, 0.4);
  DOUBLES_EQUAL(box.mu * box.m * kG, r.final.friction_force_N, 0.05 * box.mu * box.m * kG);
  CHECK_TRUE(r.final.at_bound);
  CHECK_FALSE(r.final.converged);
  CHECK_TRUE(est.counters().clamped > 0);
}

// A velocity no push explains (5 Hz, 0.45 m/s, under a steady push): most windows fail the
// residual gate, so the covariance is reopened instead of locking every later window out.
TEST(BoxParamsEstimator, DataThatNeverFitReopenTheCovarianceAndStayInBounds) {
  for (int k = 0; k <= 20000; ++k) {
    est.on_force(TimeUs{k} * 1000, 20.0, 0.0, true);
    if (k >= 10 && k % 10 == 0) {
      const double t = (k - 10) * 1e-3;
      const double v = 0.6 + 0.45 * std::sin(2 * M_PI * 5.0 * t);
      est.on_box_motion(TimeUs{k - 10} * 1000, v, 0.0, false);
      check_sane(est.estimate());
    }
  }
  CHECK_TRUE(est.counters().rejected_innovation > 500);
  CHECK_TRUE(est.counters().reopened >= 1);
}

// A force tick missing every 0.4 s drops the windows over it (0.25 of each 0.4 s); a 0.1 s
// contact loss at 5.25 s drops the windows reaching into it (0.35 s of them). The rest learn.
TEST(BoxParamsEstimator, AMissingTickOrAContactLossDropsOnlyTheWindowsOverIt) {
  Box box;
  Sim sim;
  sim.drop_tick_every = 400;
  sim.contact_lost_from_s = 5.25;
  const Run r = push(est, box, sim);
  const BoxParamsCounters& c = est.counters();
  CHECK_TRUE(c.force_history_gaps >= 500 && c.force_history_gaps <= 680);  // 975 x 0.25 / 0.4
  CHECK_TRUE(c.skipped_no_contact >= 30 && c.skipped_no_contact <= 40);
  CHECK_TRUE(r.mass_err < 0.15 && r.mu_err < 0.15);
}

TEST(BoxParamsEstimator, AnUnmeasuredTickIsAHoleCountedApartFromBadInput) {
  // The force balance has no value on some ticks (a stance leg at a singular pose, no IMU):
  // the windows over such a tick are dropped as over a missing one, and the tick is not an
  // input error.
  Box box;
  Sim sim;
  sim.unmeasured_every = 400;
  const Run r = push(est, box, sim);
  const BoxParamsCounters& c = est.counters();
  UNSIGNED_LONGS_EQUAL(26, c.unmeasured_force);  // ticks 0, 400, ..., 10000
  UNSIGNED_LONGS_EQUAL(0, c.rejected_non_finite);
  CHECK_TRUE(c.force_history_gaps >= 500 && c.force_history_gaps <= 680);  // as for missing ticks
  CHECK_TRUE(r.mass_err < 0.15 && r.mu_err < 0.15);
}

// After box_jumped no window reaches back across the jump: the next window closes 0.25 s
// (25 samples at 100 Hz) after the first sample that follows it.
TEST(BoxParamsEstimator, ABoxJumpRestartsTheWindows) {
  int k = 0;
  auto step = [&](bool jumped) {  // 10 ticks of a steady push, then a sample 5 ms old
    for (int i = 0; i < 10; ++i, ++k) est.on_force(TimeUs{k} * 1000, 24.0, 0.0, true);
    return est.on_box_motion(TimeUs{k - 5} * 1000, 0.25, 0.0, jumped);
  };
  for (int i = 0; i < 100; ++i) step(false);
  CHECK_TRUE(est.counters().updates >= 70);
  STRCMP_EQUAL("waiting", to_string(step(true)));
  LONGS_EQUAL(1, est.counters().box_jumps);
  for (int i = 0; i < 25; ++i) STRCMP_EQUAL("waiting", to_string(step(false)));
  CHECK_TRUE(step(false) != BoxParamsStatus::Waiting);
}

// The push of the 8 kg box with bad inputs injected; each rejected input leaves the estimate
// exactly as it was, and the estimate still converges.
TEST(BoxParamsEstimator, RejectsBadInputsKeepsTheEstimateAndStillConverges) {
  Box box;
  box.m = 8.0;
  box.mu = 0.3;
  const TimeUs delay_us = 10000;
  auto hook = [&](int k, TimeUs t) {
    const BoxParamsEstimate before = est.estimate();
    const BoxParamsCounters c = est.counters();
    BoxParamsStatus s = BoxParamsStatus::Accepted;
    const TimeUs between = t - delay_us;  // k = 5 mod 10: between two mocap samples
    switch (k) {
      case 3000: s = est.on_force(t - 500, kNaN, 0.0, true); break;
      case 3300: s = est.on_force(t - 500, 1.0, kInf, true); break;
      case 3600: s = est.on_force(t - 500, 1e9, 0.0, true); break;
      case 3900: s = est.on_force(t - 5000, 20.0, 0.0, true); break;
      case 4200: s = est.on_box_motion(between - 5000, kNaN, 0.1, false); break;
      case 4500: s = est.on_box_motion(between - 20000, 0.2, 0.0, false); break;
      case 4805: s = est.on_box_motion(between, 50.0, 0.0, false); break;
      case 6005: s = est.on_box_motion(between, 0.0, 0.0, true); break;
      case 8000: s = est.on_force(kMaxTimeUs, 20.0, 0.0, true); break;  // a clock jump ahead
      default: check_sane(before); return;
    }
    const BoxParamsStatus expected[] = {
        BoxParamsStatus::NonFinite, BoxParamsStatus::NonFinite, BoxParamsStatus::Outlier,
        BoxParamsStatus::OutOfOrder, BoxParamsStatus::NonFinite, BoxParamsStatus::OutOfOrder,
        BoxParamsStatus::Outlier, BoxParamsStatus::Waiting, BoxParamsStatus::Accepted};
    const int i = k == 4805 ? 6 : k == 6005 ? 7 : k == 8000 ? 8 : (k - 3000) / 300;
    STRCMP_EQUAL(to_string(expected[i]), to_string(s));
    const BoxParamsEstimate after = est.estimate();
    CHECK_TRUE(after.mass_kg == before.mass_kg && after.mu == before.mu);
    const BoxParamsCounters& n = est.counters();
    if (i == 0 || i == 1 || i == 4) LONGS_EQUAL(c.rejected_non_finite + 1, n.rejected_non_finite);
    if (i == 2 || i == 6) LONGS_EQUAL(c.rejected_outlier + 1, n.rejected_outlier);
    if (i == 3 || i == 5) LONGS_EQUAL(c.rejected_out_of_order + 1, n.rejected_out_of_order);
    if (i == 7) LONGS_EQUAL(c.box_jumps + 1, n.box_jumps);
  };
  const Run r = push(est, box, Sim{0.010, 0.02, 14.0, 0.0, 7.0}, hook);
  report("8 kg / 0.3 with bad inputs", r);
  const BoxParamsCounters& n = est.counters();
  CHECK_TRUE(n.force_history_gaps >= 3);   // the windows over the NaN, Inf and huge ticks
  CHECK_TRUE(n.rejected_innovation >= 1);  // the yank
  LONGS_EQUAL(1, n.time_restarts);         // the force stream came back after the jump ahead
  CHECK_TRUE(n.rejected_out_of_order >= 2 + kRestartAfterRejects - 1);
  check_sane(r.final);
  CHECK_TRUE(r.mass_err < 0.15 && r.mu_err < 0.15);
}

TEST(BoxParamsEstimator, GarbageNeverEscapesTheBounds) {
  std::mt19937 rng(7);
  const double values[] = {kNaN, kInf, -kInf, 1e308, -1e308, 0.0, 1e-300, 0.3, -0.3, 2.9, 399.0};
  std::uniform_int_distribution<int> pick(0, 10), coin(0, 3);
  std::normal_distribution<double> n(0.0, 1.0);
  TimeUs t = 0;
  for (int i = 0; i < 20000; ++i) {
    const int c = coin(rng);
    t += c == 0 ? -3000 : c == 1 ? 200000 : 1000;
    const TimeUs lowest = std::numeric_limits<TimeUs>::min();
    const TimeUs ts = c == 3 && pick(rng) == 0 ? lowest : t;
    const TimeUs tv = c == 3 && pick(rng) == 0 ? lowest : t - 10000;
    const double x = pick(rng) < 5 ? values[pick(rng)] : 30.0 * n(rng);
    const double y = pick(rng) < 5 ? values[pick(rng)] : 0.3 * n(rng);
    est.on_force(ts, x, 30.0 * n(rng), coin(rng) != 0);
    const bool jumped = coin(rng) == 0 && pick(rng) == 0;
    if (i % 10 == 0) est.on_box_motion(tv, 0.3 + 0.3 * n(rng), y, jumped);
    check_sane(est.estimate());
  }
  CHECK_TRUE(est.counters().rejected_non_finite > 0 && est.counters().rejected_out_of_order > 0);
}

TEST(BoxParamsEstimator, ALongRunTouchesNoHeap) {
  CHECK_TRUE(est.configure(BoxParamsEstimatorParams{}));
  Box box;
  Run r;
  {
    locopush::testing::HeapWindow window;
    r = push(est, box, Sim{0.010, 0.02, 5.0});  // 5001 force ticks, 500 velocity samples
    est.on_force(0, kNaN, 0.0, true);
    est.on_box_motion(0, kInf, 0.0, true);
    LONGS_EQUAL(0, window.counts().allocations());
  }
  CHECK_TRUE(locopush::testing::heap_counter_is_live());
  CHECK_TRUE(r.final.updates >= 400);
}

TEST(BoxParamsEstimator, ConfigureRejectsBadParameters) {
  BoxParamsEstimatorParams p;
  p.prior_mass_kg = kNaN;
  CHECK_FALSE(est.configure(p));
  p = BoxParamsEstimatorParams{};
  p.min_mu = 1.5;  // above max_mu
  CHECK_FALSE(est.configure(p));
  p = BoxParamsEstimatorParams{};
  p.prior_mass_kg = 50.0;  // outside the mass bounds
  CHECK_FALSE(est.configure(p));
  DOUBLES_EQUAL(5.0, est.params().prior_mass_kg, 0.0);
  check_prior(est.estimate());
}

TEST(BoxParamsEstimator, EveryStatusHasAName) {
  for (int s = 0; s <= static_cast<int>(BoxParamsStatus::Unmeasured); ++s) {
    CHECK_TRUE(std::strcmp(to_string(static_cast<BoxParamsStatus>(s)), "unknown") != 0);
  }
}
