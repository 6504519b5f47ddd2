#include "firmware/estimation/box_params_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace locopush::estimation {

namespace {

constexpr double kUsToS = 1e-6;

bool valid_time(TimeUs t) { return t >= 0 && t <= kMaxTimeUs; }

bool finite_all(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

/// Integral over [s, e] of the force linear from (ta, fa) to (tb, fb), ta <= s < e <= tb [N s].
double segment_integral(double fa, double fb, TimeUs ta, TimeUs tb, TimeUs s, TimeUs e) {
  const double span = static_cast<double>(tb - ta);
  const double mid = 0.5 * static_cast<double>((s - ta) + (e - ta));  // mean of f over [s, e]
  return static_cast<double>(e - s) * kUsToS * (fa + (fb - fa) * mid / span);
}

}  // namespace

const char* to_string(BoxParamsStatus s) {
  switch (s) {
    case BoxParamsStatus::Accepted: return "accepted";
    case BoxParamsStatus::Updated: return "updated";
    case BoxParamsStatus::Waiting: return "waiting";
    case BoxParamsStatus::NoContact: return "no-contact";
    case BoxParamsStatus::NotSliding: return "not-sliding";
    case BoxParamsStatus::NoExcitation: return "no-excitation";
    case BoxParamsStatus::NonFinite: return "non-finite";
    case BoxParamsStatus::OutOfOrder: return "out-of-order";
    case BoxParamsStatus::Outlier: return "outlier";
    case BoxParamsStatus::NoForceHistory: return "no-force-history";
    case BoxParamsStatus::Unmeasured: return "unmeasured";
  }
  return "unknown";
}

bool BoxParamsEstimator::configure(const BoxParamsEstimatorParams& p) {
  const double all[] = {p.prior_mass_kg, p.prior_mu, p.prior_mass_sigma_kg, p.prior_mu_sigma,
                        p.min_mass_kg, p.max_mass_kg, p.min_mu, p.max_mu, p.window_s,
                        p.min_speed_mps, p.min_excitation_N, p.excitation_tau_s,
                        p.velocity_sigma_mps, p.memory_s,
                        p.max_force_N, p.max_speed_mps, p.max_innovation_sigma,
                        p.max_force_gap_s, p.converged_rel_sigma, p.gravity_mps2};
  if (!finite_all(all, static_cast<int>(sizeof(all) / sizeof(all[0])))) return false;
  const bool ok = p.min_mass_kg > 0.0 && p.min_mass_kg < p.max_mass_kg &&
                  p.prior_mass_kg >= p.min_mass_kg && p.prior_mass_kg <= p.max_mass_kg &&
                  p.min_mu > 0.0 && p.min_mu < p.max_mu && p.prior_mu >= p.min_mu &&
                  p.prior_mu <= p.max_mu && p.prior_mass_sigma_kg > 0.0 &&
                  p.prior_mu_sigma > 0.0 && p.window_s >= 0.02 && p.window_s <= 0.4 &&
                  p.min_speed_mps > 0.0 && p.max_speed_mps > p.min_speed_mps &&
                  p.min_excitation_N >= 0.0 && p.excitation_tau_s > 0.0 &&
                  p.velocity_sigma_mps > 0.0 && p.memory_s >= 0.0 && p.max_force_N > 0.0 &&
                  p.max_innovation_sigma > 0.0 && p.max_force_gap_s > 0.0 &&
                  p.converged_rel_sigma > 0.0 && p.gravity_mps2 > 0.0;
  if (!ok) return false;
  params_ = p;
  reset();
  return true;
}

void BoxParamsEstimator::reset() {
  const BoxParamsEstimatorParams& p = params_;
  counters_ = BoxParamsCounters{};
  newest_ = -1;
  count_ = 0;
  force_reject_run_ = 0;
  sample_reject_run_ = 0;
  gate_reject_score_ = 0;
  chain_newest_ = -1;
  chain_count_ = 0;
  last_sample_us_ = -1;
  have_push_average_ = false;
  push_average_N_ = 0.0;
  last_update_us_ = -1;
  a_ = 1.0 / p.prior_mass_kg;
  b_ = p.prior_mu * p.gravity_mps2;
  const double m_lo = std::max(p.prior_mass_kg - p.prior_mass_sigma_kg, p.min_mass_kg);
  const double m_hi = p.prior_mass_kg + p.prior_mass_sigma_kg;
  const double sa = 0.5 * (1.0 / m_lo - 1.0 / m_hi);
  const double sb = p.prior_mu_sigma * p.gravity_mps2;
  paa0_ = paa_ = sa * sa;
  pbb0_ = pbb_ = sb * sb;
  pab_ = 0.0;
}

const BoxParamsEstimator::Tick& BoxParamsEstimator::tick(int age) const {
  return ring_[(newest_ - age + kBoxForceHistoryTicks) % kBoxForceHistoryTicks];
}

const BoxParamsEstimator::Sample& BoxParamsEstimator::sample(int age) const {
  return chain_[(chain_newest_ - age + kBoxVelocityHistory) % kBoxVelocityHistory];
}

void BoxParamsEstimator::store(TimeUs t_us, double fx, double fy, bool valid, bool contact) {
  newest_ = (newest_ + 1) % kBoxForceHistoryTicks;
  ring_[newest_] = Tick{t_us, fx, fy, valid, contact};
  count_ = std::min(count_ + 1, kBoxForceHistoryTicks);
}

// The stamp of a force tick: finite, in range and newer than the ring's newest. A long run of
// older stamps means the newest one was bogus (far ahead): the ring starts afresh.
BoxParamsStatus BoxParamsEstimator::check_force_stamp(TimeUs t_us) {
  if (!valid_time(t_us)) {
    ++counters_.rejected_non_finite;
    return BoxParamsStatus::NonFinite;
  }
  if (count_ > 0 && t_us <= tick(0).t_us) {
    ++counters_.rejected_out_of_order;
    if (++force_reject_run_ < kRestartAfterRejects) return BoxParamsStatus::OutOfOrder;
    ++counters_.time_restarts;
    count_ = 0;
    newest_ = -1;
  }
  force_reject_run_ = 0;
  return BoxParamsStatus::Accepted;
}

BoxParamsStatus BoxParamsEstimator::on_force(TimeUs t_us, double fx_N, double fy_N,
                                             bool head_on_face) {
  const BoxParamsStatus stamp = check_force_stamp(t_us);
  if (stamp != BoxParamsStatus::Accepted) return stamp;
  if (!std::isfinite(fx_N) || !std::isfinite(fy_N)) {
    ++counters_.rejected_non_finite;
    store(t_us, 0.0, 0.0, false, head_on_face);  // a hole: windows over it are dropped
    return BoxParamsStatus::NonFinite;
  }
  if (std::hypot(fx_N, fy_N) > params_.max_force_N) {
    ++counters_.rejected_outlier;
    store(t_us, 0.0, 0.0, false, head_on_face);
    return BoxParamsStatus::Outlier;
  }
  store(t_us, fx_N, fy_N, true, head_on_face);
  return BoxParamsStatus::Accepted;
}

BoxParamsStatus BoxParamsEstimator::on_no_force(TimeUs t_us, bool head_on_face) {
  const BoxParamsStatus stamp = check_force_stamp(t_us);
  if (stamp != BoxParamsStatus::Accepted) return stamp;
  ++counters_.unmeasured_force;
  store(t_us, 0.0, 0.0, false, head_on_face);
  return BoxParamsStatus::Unmeasured;
}

BoxParamsStatus BoxParamsEstimator::integrate(TimeUs t1, TimeUs h1, TimeUs t2, TimeUs h2, double& ix,
                                              double& iy) const {
  ix = iy = 0.0;
  // The weight's corners: 0 at a, 1 from b to c, 0 at d (a = b, c = d without averaging).
  const TimeUs a = t1 - h1 / 2, b = a + h1, d = t2 + h2 / 2, c = d - h2;
  if (count_ < 2 || tick(0).t_us < d) return BoxParamsStatus::NoForceHistory;
  const double max_gap_us = params_.max_force_gap_s * 1e6;
  auto weight = [&](double t) {
    if (t < static_cast<double>(b)) return (t - static_cast<double>(a)) / static_cast<double>(h1);
    if (t > static_cast<double>(c)) return (static_cast<double>(d) - t) / static_cast<double>(h2);
    return 1.0;
  };
  for (int k = 0; k + 1 < count_; ++k) {  // newest segment first
    const Tick& hi = tick(k);
    const Tick& lo = tick(k + 1);
    if (lo.t_us >= d) continue;  // after the window
    if (!lo.valid || !hi.valid || static_cast<double>(hi.t_us - lo.t_us) > max_gap_us) {
      return BoxParamsStatus::NoForceHistory;
    }
    if (!lo.contact || !hi.contact) return BoxParamsStatus::NoContact;
    const TimeUs s = std::max(lo.t_us, a);
    const TimeUs e = std::min(hi.t_us, d);
    if (s >= b && e <= c) {  // weight 1: the force's own mean
      ix += segment_integral(lo.fx, hi.fx, lo.t_us, hi.t_us, s, e);
      iy += segment_integral(lo.fy, hi.fy, lo.t_us, hi.t_us, s, e);
    } else {
      // The force and the weight are linear between the corners: Simpson's rule is exact on
      // each piece. (A piece of the ramps: this segment crosses b or c at most once each.)
      const TimeUs cut[4] = {s, std::min(std::max(b, s), e), std::min(std::max(c, s), e), e};
      const double span = static_cast<double>(hi.t_us - lo.t_us);
      // Simpson's sum w0 f0 + 4 wm fm + w2 f2 of one force component at the piece's ends and middle.
      auto simpson = [&](double f_lo, double f_hi, const double (&t)[3], const double (&w)[3]) {
        double sum = 0.0;
        for (int i = 0; i < 3; ++i) {
          const double f = f_lo + (f_hi - f_lo) * ((t[i] - static_cast<double>(lo.t_us)) / span);
          sum += (i == 1 ? 4.0 : 1.0) * w[i] * f;
        }
        return sum;
      };
      for (int q = 0; q < 3; ++q) {
        if (cut[q + 1] <= cut[q]) continue;
        const double t0 = static_cast<double>(cut[q]), t3 = static_cast<double>(cut[q + 1]);
        const double t[3] = {t0, 0.5 * (t0 + t3), t3};
        const double w[3] = {weight(t[0]), weight(t[1]), weight(t[2])};
        const double len = (t3 - t0) * kUsToS / 6.0;
        ix += len * simpson(lo.fx, hi.fx, t, w);
        iy += len * simpson(lo.fy, hi.fy, t, w);
      }
    }
    if (lo.t_us <= a) return BoxParamsStatus::Updated;  // the window is covered
  }
  return BoxParamsStatus::NoForceHistory;  // the ring does not reach back to a
}

BoxParamsStatus BoxParamsEstimator::on_box_motion(TimeUs t_sample_us, double vx_mps,
                                                  double vy_mps, bool box_jumped, TimeUs span_us) {
  const BoxParamsEstimatorParams& p = params_;
  if (box_jumped) {  // whatever the sample holds, no window may reach across it
    ++counters_.box_jumps;
    chain_count_ = 0;
  }
  if (!valid_time(t_sample_us) || !std::isfinite(vx_mps) || !std::isfinite(vy_mps)) {
    ++counters_.rejected_non_finite;
    return BoxParamsStatus::NonFinite;
  }
  if (last_sample_us_ >= 0 && t_sample_us <= last_sample_us_) {
    ++counters_.rejected_out_of_order;
    if (++sample_reject_run_ < kRestartAfterRejects) return BoxParamsStatus::OutOfOrder;
    ++counters_.time_restarts;
    chain_count_ = 0;
  }
  sample_reject_run_ = 0;
  const double speed = std::hypot(vx_mps, vy_mps);
  if (speed > p.max_speed_mps) {
    ++counters_.rejected_outlier;
    return BoxParamsStatus::Outlier;
  }
  last_sample_us_ = t_sample_us;
  if (box_jumped) return BoxParamsStatus::Waiting;  // a restarted filter's first velocity
  if (speed < p.min_speed_mps) {
    chain_count_ = 0;
    ++counters_.skipped_slow;
    return BoxParamsStatus::NotSliding;
  }
  chain_newest_ = (chain_newest_ + 1) % kBoxVelocityHistory;
  // A span outside [0, window_s / 2] is not an averaging the windows can match: taken as 0.
  const bool span_ok = span_us > 0 && static_cast<double>(span_us) * kUsToS <= 0.5 * p.window_s;
  chain_[chain_newest_] = Sample{t_sample_us, vx_mps, vy_mps, span_ok ? span_us : 0};
  chain_count_ = std::min(chain_count_ + 1, kBoxVelocityHistory);
  for (int age = 1; age < chain_count_; ++age) {  // the newest sample window_s older
    if (static_cast<double>(t_sample_us - sample(age).t_us) * kUsToS >= p.window_s) {
      return close_window(age);
    }
  }
  return BoxParamsStatus::Waiting;
}

BoxParamsStatus BoxParamsEstimator::close_window(int age) {
  const BoxParamsEstimatorParams& p = params_;
  const Sample& s1 = sample(age);
  const Sample& s2 = sample(0);
  const double T = static_cast<double>(s2.t_us - s1.t_us) * kUsToS;
  double mx = 0.0, my = 0.0;
  for (int i = 0; i <= age; ++i) {
    mx += sample(i).vx;
    my += sample(i).vy;
  }
  const double mean_speed = std::hypot(mx, my) / (age + 1);
  if (mean_speed < p.min_speed_mps) {  // the direction turned over inside the window
    ++counters_.skipped_slow;
    return BoxParamsStatus::NotSliding;
  }
  const double norm = std::hypot(mx, my);
  const double ux = mx / norm, uy = my / norm;
  double ix = 0.0, iy = 0.0;
  const BoxParamsStatus covered = integrate(s1.t_us, s1.span_us, s2.t_us, s2.span_us, ix, iy);
  if (covered == BoxParamsStatus::NoContact) {
    ++counters_.skipped_no_contact;
    return covered;
  }
  if (covered != BoxParamsStatus::Updated) {
    ++counters_.force_history_gaps;
    return BoxParamsStatus::NoForceHistory;
  }
  const double J = ix * ux + iy * uy;                       // impulse along the motion [N s]
  const double y = (s2.vx - s1.vx) * ux + (s2.vy - s1.vy) * uy;  // = a J - b T + noise

  // Excitation: the mean push against its running average (updated every sample period).
  const double push = J / T;
  if (!have_push_average_) push_average_N_ = push;
  have_push_average_ = true;
  bool excited = std::fabs(push - push_average_N_) >= p.min_excitation_N;
  const double dt_sample = static_cast<double>(s2.t_us - sample(1).t_us) * kUsToS;
  push_average_N_ += std::min(1.0, dt_sample / p.excitation_tau_s) * (push - push_average_N_);

  // Forgetting, capped at the prior covariance (P <- D P D keeps it positive definite).
  double paa = paa_, pab = pab_, pbb = pbb_;
  if (p.memory_s > 0.0 && last_update_us_ >= 0) {
    const double dt = std::min(static_cast<double>(s2.t_us - last_update_us_) * kUsToS, p.window_s);
    const double grow = std::exp(dt / p.memory_s);
    paa *= grow;
    pab *= grow;
    pbb *= grow;
    const double da = paa > paa0_ ? std::sqrt(paa0_ / paa) : 1.0;
    const double db = pbb > pbb0_ ? std::sqrt(pbb0_ / pbb) : 1.0;
    paa *= da * da;
    pab *= da * db;
    pbb *= db * db;
  }

  // Kalman update with H = [J, -T]. Unexcited: the gain on a is zero and b's is the one for
  // a known a (b's variance given a); the Joseph form keeps P the true error covariance for
  // whatever gain, so b stays as uncertain as a makes it.
  const double r = 4.0 * p.velocity_sigma_mps * p.velocity_sigma_mps;
  const double pa = paa * J - pab * T, pb = pab * J - pbb * T;  // P H'
  const double S = J * pa - T * pb + r;
  const double innovation = y - (a_ * J - b_ * T);
  const double gate = p.max_innovation_sigma;
  if (!(innovation * innovation <= gate * gate * S)) {  // also false for NaN
    ++counters_.rejected_innovation;
    if (++gate_reject_score_ >= kReopenAfterRejects) {  // the data disagree for good: reopen
      ++counters_.reopened;
      gate_reject_score_ = 0;
      paa_ = paa0_;
      pab_ = 0.0;
      pbb_ = pbb0_;
    }
    return BoxParamsStatus::Outlier;
  }
  const double b_lo = p.min_mu * p.gravity_mps2, b_hi = p.max_mu * p.gravity_mps2;
  const double pbb_given_a = std::max(pbb - pab * pab / paa, 1e-12 * pbb0_);
  const double kb_alone = -T * pbb_given_a / (T * T * pbb_given_a + r);
  const double b_alone = b_ + kb_alone * innovation;
  // No friction within the bounds explains the window with this mass: the mass must move.
  if (b_alone < b_lo || b_alone > b_hi) excited = true;
  const double ka = excited ? pa / S : 0.0;
  const double kb = excited ? pb / S : kb_alone;
  double a = a_ + ka * innovation, b = b_ + kb * innovation;
  // Joseph form P <- M P M' + r K K', M = I - K H.
  const double m00 = 1.0 - ka * J, m01 = ka * T, m10 = -kb * J, m11 = 1.0 + kb * T;
  const double q00 = m00 * paa + m01 * pab, q01 = m00 * pab + m01 * pbb;
  const double q10 = m10 * paa + m11 * pab, q11 = m10 * pab + m11 * pbb;
  paa = q00 * m00 + q01 * m01 + r * ka * ka;
  pab = q00 * m10 + q01 * m11 + r * ka * kb;
  pbb = q10 * m10 + q11 * m11 + r * kb * kb;
  gate_reject_score_ = std::max(gate_reject_score_ - 1, 0);
  const double next[] = {a, b, paa, pab, pbb};
  if (!finite_all(next, 5)) {
    ++counters_.rejected_non_finite;
    return BoxParamsStatus::NonFinite;
  }
  paa = std::max(paa, 1e-12 * paa0_);  // rounding must never make P indefinite
  pbb = std::max(pbb, 1e-12 * pbb0_);
  const double max_ab = (1.0 - 1e-9) * std::sqrt(paa * pbb);
  pab = std::clamp(pab, -max_ab, max_ab);
  const double a_lo = 1.0 / p.max_mass_kg, a_hi = 1.0 / p.min_mass_kg;
  if (a < a_lo || a > a_hi || b < b_lo || b > b_hi) {
    // Onto the bound along the data: the nearest point in the metric of P, so that the
    // combination the windows have measured is kept (a plain clamp would break it).
    ++counters_.clamped;
    const double ac = std::clamp(a, a_lo, a_hi);
    const double bp = b + pab / paa * (ac - a);
    const double bc = std::clamp(bp, b_lo, b_hi);
    const double ap = ac + pab / pbb * (bc - bp);
    if (std::isfinite(ap) && std::isfinite(bc)) {  // else the plain clamp below
      a = ap;
      b = bc;
    }
  }
  a_ = std::clamp(a, a_lo, a_hi);
  b_ = std::clamp(b, b_lo, b_hi);
  paa_ = paa;
  pab_ = pab;
  pbb_ = pbb;
  last_update_us_ = s2.t_us;
  ++counters_.updates;
  if (excited) return BoxParamsStatus::Updated;
  ++counters_.no_excitation;
  return BoxParamsStatus::NoExcitation;
}

BoxParamsEstimate BoxParamsEstimator::estimate() const {
  const double g = params_.gravity_mps2;
  BoxParamsEstimate e;
  e.mass_kg = 1.0 / a_;
  e.mu = b_ / g;
  e.friction_force_N = b_ / a_;
  e.mass_sigma_kg = std::sqrt(paa_) / (a_ * a_);
  e.mu_sigma = std::sqrt(pbb_) / g;
  const double worst = std::max(std::sqrt(paa_ / paa0_), std::sqrt(pbb_ / pbb0_));
  e.confidence = std::clamp(1.0 - worst, 0.0, 1.0);
  e.updates = counters_.updates;
  const BoxParamsEstimatorParams& p = params_;
  e.at_bound = e.mass_kg > 0.99 * p.max_mass_kg || e.mass_kg < 1.01 * p.min_mass_kg ||
               e.mu > 0.99 * p.max_mu || e.mu < 1.01 * p.min_mu;
  e.converged = counters_.updates > 0 && !e.at_bound &&
                e.mass_sigma_kg < params_.converged_rel_sigma * e.mass_kg &&
                e.mu_sigma < params_.converged_rel_sigma * e.mu;
  return e;
}

bool BoxVelocityDifference::on_position(TimeUs t_sample_us, double x_m, double y_m, bool jumped, TimeUs& t_us,
                                        double& vx, double& vy, bool& restarted) {
  const bool ok = valid_time(t_sample_us) && std::isfinite(x_m) && std::isfinite(y_m);
  const bool in_order = count_ == 0 || (t_sample_us > ring_[newest_].t_us && t_sample_us - ring_[newest_].t_us <= max_gap_us_);
  if (!ok || jumped || !in_order) {
    count_ = 0;
    restarted_ = true;
    if (!ok) return false;  // the next good sample starts afresh
  }
  newest_ = count_ == 0 ? 0 : (newest_ + 1) % (kBoxVelocitySpan + 1);
  ring_[newest_] = P{t_sample_us, x_m, y_m};
  if (count_ <= kBoxVelocitySpan) ++count_;
  if (count_ <= kBoxVelocitySpan) return false;
  const P& a = ring_[(newest_ + 1) % (kBoxVelocitySpan + 1)];  // the oldest
  const P& b = ring_[newest_];
  const double dt = static_cast<double>(b.t_us - a.t_us) * 1e-6;
  t_us = a.t_us + (b.t_us - a.t_us) / 2;
  span_us_ = b.t_us - a.t_us;
  vx = (b.x - a.x) / dt;
  vy = (b.y - a.y) / dt;
  restarted = restarted_;
  restarted_ = false;
  return true;
}

}  // namespace locopush::estimation
