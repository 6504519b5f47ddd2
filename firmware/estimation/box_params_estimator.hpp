// Online estimate of the pushed box's mass and ground friction.
//
// Model (planar, translation only, while the box slides): m dv/dt = F - mu m g v/|v|, with F
// the horizontal force the robot applies (world frame) and v the box velocity. Over a window
// [t1, t2] of about a quarter second, projected on the window's mean direction of motion u
// (friction is taken along u throughout: the box turns gently), it integrates to
//     (v2 - v1).u = a J - b T,   J = integral(F.u dt) [N s],  T = t2 - t1 [s],
// linear in theta = [a, b] = [1/m, mu g]. This form puts the noisy quantity, the velocity
// difference, on the output side; the force integral averages the force noise over hundreds
// of ticks. (m (v2 - v1).u = J - F_f T would have the velocity noise in the regressor and
// underestimate the mass.) Velocities are never differentiated. Every accepted velocity sample
// closes one window, back to the newest sample at least window_s older: windows ending at
// consecutive samples share no velocity sample (only windows window_s apart share one), so
// with white velocity noise their errors are nearly independent.
//
// Mocap velocity samples are 5-25 ms old when they arrive. The force is kept in a fixed ring
// of kBoxForceHistoryTicks ticks, and J integrates the piecewise linear force over exactly the
// samples' own interval.
//
// Estimator: a Kalman update (recursive least squares, 2x2 in closed form, Joseph form) from a
// Bayesian prior a ~ N(1/m0, s_a^2), b ~ N(mu0 g, (s_mu g)^2), independent, with
// s_a = (1/(m0 - s_m) - 1/(m0 + s_m))/2 (the reciprocal maps m0 +- s_m asymmetrically), and
// measurement variance r = 4 velocity_sigma^2: twice that of the two samples' difference, for
// what the model leaves out (windows one window_s apart share a sample, the direction u is
// itself noisy). So the estimate starts at the prior and moves only as far as the data say.
// The parameters are taken as constant: a different box needs reset(); memory_s > 0 turns on
// forgetting, the covariance divided by exp(-dt/memory_s) per update and capped at the prior's
// (P <- D P D, D diagonal) so that it never winds up.
//
// Robustness: a window whose residual exceeds max_innovation_sigma standard deviations is
// rejected (a yanked box, a collision). When kReopenAfterRejects more windows have failed the
// gate than passed it, the data and the estimate disagree for good: the covariance is reopened
// to the prior's, the estimate kept, so that nothing locks the estimator out. An update beyond
// the bounds on m or mu is moved onto them along the data (the nearest point in the metric of
// P, so the combination the windows measured survives) and counted.
//
// Excitation: the mass shows only in how the velocity change varies with the push. Under a
// constant push at constant speed every window says only F = F_f; the small spread of J that
// force noise makes would then be read as "the velocity does not depend on the push" and
// drag 1/m towards 0 (noise in the regressor). So the excitation of a window is how far its
// mean push J/T lies from a running average of the pushes (time constant excitation_tau_s).
// Below min_excitation_N the window updates b alone, as if a were known (gain on a zero,
// b's gain from its variance given a), and the Joseph form carries the true error covariance
// of that update: m and its sigma stay exactly where they are (at the prior, if never
// excited), the friction force F_f = b/a = mu m g converges, mu = F_f/(m g) keeps the mass's
// relative uncertainty, and `converged` stays false. (If no mu within its bounds explains the
// window with the current mass, the window gets the full update: the mass has to move.)
//
// A window updates only if, over all of it, the head was on the face at every force tick, no
// force tick is missing or invalid, every velocity sample is faster than min_speed_mps (the
// box slides) and the force ring covers it. Rejected inputs (non-finite, out of order,
// outliers) change nothing and are counted. A slow sample or box_jumped (the box filter
// restarted) starts the chain of samples afresh: windows never reach across either.
// A stamp far ahead would otherwise block a stream forever: after kRestartAfterRejects
// out-of-order inputs in a row, that stream (force ring or velocity chain) starts afresh.
// The estimate is always finite and within the bounds.
#pragma once

#include <cstdint>

#include "hal/types.hpp"

namespace locopush::estimation {

using hal::TimeUs;

enum class BoxParamsStatus : std::uint8_t {
  Accepted,        ///< a force tick stored
  Updated,         ///< a window completed and updated the estimate
  Waiting,         ///< the chain of sliding samples is shorter than window_s (or restarted)
  NoContact,       ///< the head left the face inside the window: window dropped
  NotSliding,      ///< the box is slower than min_speed_mps: window dropped
  NoExcitation,    ///< too weakly excited for the mass: friction updated, mass held
  NonFinite,       ///< a NaN or Inf, or a time stamp outside [0, kMaxTimeUs]: rejected
  OutOfOrder,      ///< not newer than the last accepted input of its kind: rejected
  Outlier,         ///< force above max_force_N, speed above max_speed_mps, or a window residual
                   ///< above max_innovation_sigma: rejected
  NoForceHistory,  ///< the force ring does not cover the window or has a gap in it: dropped
  Unmeasured,      ///< the caller could not measure the force this tick: a hole in the ring
};

const char* to_string(BoxParamsStatus s);

struct BoxParamsEstimatorParams {
  double prior_mass_kg = 5.0;
  double prior_mu = 0.5;
  double prior_mass_sigma_kg = 2.5;
  double prior_mu_sigma = 0.25;
  double min_mass_kg = 0.5, max_mass_kg = 40.0;  ///< hard bounds (clamped)
  double min_mu = 0.05, max_mu = 1.2;
  double window_s = 0.25;             ///< integration window (half a 2 Hz gait period)
  double min_speed_mps = 0.05;        ///< slower is not sliding
  double min_excitation_N = 0.5;      ///< |mean push - its running average| for a mass update
  double excitation_tau_s = 1.0;      ///< time constant of that running average
  double velocity_sigma_mps = 0.02;   ///< white noise of one box velocity sample
  double memory_s = 0.0;              ///< forgetting time constant; 0 = no forgetting
  double max_force_N = 400.0;         ///< |F| above is an outlier
  double max_speed_mps = 3.0;         ///< |v| above is an outlier
  double max_innovation_sigma = 6.0;  ///< window residual gate [standard deviations]
  double max_force_gap_s = 0.0015;    ///< longer between force ticks: a tick is missing
  double converged_rel_sigma = 0.1;   ///< converged: sigma/value of m and mu both below
  double gravity_mps2 = 9.81;
};

/// Force ticks kept for delayed velocity samples (1 kHz: 512 ms >= window + delay).
inline constexpr int kBoxForceHistoryTicks = 512;
/// Velocity samples kept for the windows (100 Hz: 640 ms >= window_s).
inline constexpr int kBoxVelocityHistory = 64;
/// Consecutive out-of-order inputs after which a stream is restarted.
inline constexpr int kRestartAfterRejects = 64;
/// Windows failing the residual gate (net of those passing) after which the covariance is
/// reopened.
inline constexpr int kReopenAfterRejects = 100;
/// Largest accepted time stamp (keeps every difference of stamps far from overflow).
inline constexpr TimeUs kMaxTimeUs = TimeUs{1} << 62;

struct BoxParamsEstimate {
  double mass_kg = 0.0;
  double mu = 0.0;
  double friction_force_N = 0.0;  ///< mu m g
  double mass_sigma_kg = 0.0;     ///< one standard deviation (linearised)
  double mu_sigma = 0.0;
  double confidence = 0.0;        ///< 1 - max(sigma / prior sigma) over (1/m, mu g), in [0, 1]
  std::uint32_t updates = 0;
  bool at_bound = false;          ///< m or mu within 1 % of a bound: the truth may lie beyond
  bool converged = false;         ///< sigma/value of m and mu below converged_rel_sigma, and
                                  ///< not at_bound
};

struct BoxParamsCounters {
  std::uint32_t updates = 0;                ///< windows used (including no_excitation)
  std::uint32_t no_excitation = 0;          ///< of those, friction only (mass held)
  std::uint32_t skipped_no_contact = 0;     ///< windows
  std::uint32_t skipped_slow = 0;           ///< velocity samples (or windows) not sliding
  std::uint32_t rejected_non_finite = 0;    ///< inputs (force and velocity)
  std::uint32_t unmeasured_force = 0;       ///< ticks the caller had no force for (on_no_force)
  std::uint32_t rejected_out_of_order = 0;  ///< inputs
  std::uint32_t rejected_outlier = 0;       ///< inputs: force or speed too large
  std::uint32_t rejected_innovation = 0;    ///< windows: residual too large
  std::uint32_t force_history_gaps = 0;     ///< windows: force ring short or with a gap
  std::uint32_t box_jumps = 0;              ///< samples flagged box_jumped (chain restarted)
  std::uint32_t time_restarts = 0;          ///< input streams restarted after a long run of
                                            ///< out-of-order stamps (a clock jump ahead)
  std::uint32_t clamped = 0;                ///< updates that hit a bound
  std::uint32_t reopened = 0;               ///< covariance reset to the prior's (gate lock-out)
};

class BoxParamsEstimator {
 public:
  BoxParamsEstimator() { reset(); }
  /// Takes the parameters and resets. Returns false (and keeps the old ones) if any is
  /// non-finite or inconsistent (bounds reversed, prior outside them, sigmas <= 0, ...).
  bool configure(const BoxParamsEstimatorParams& p);
  /// Back to the prior; forgets the force history, the velocity chain and the counters.
  void reset();

  /// Every control tick: the force applied to the box now [N, world] and head contact.
  BoxParamsStatus on_force(TimeUs t_us, double fx_N, double fy_N, bool head_on_face);
  /// Every control tick without a force measurement (a singular stance leg, no IMU): leaves a
  /// hole in the ring, so no window reaches across it. Not an input error: counted apart.
  BoxParamsStatus on_no_force(TimeUs t_us, bool head_on_face);
  /// Every accepted box mocap sample: the box velocity [m/s, world] at the sample's own time.
  /// `span_us` > 0: the velocity is the mean over [t - span/2, t + span/2] (a difference of
  /// positions, BoxVelocityDifference), and a window's impulse is taken with the same
  /// averaging at its two ends; 0: an instantaneous velocity.
  BoxParamsStatus on_box_motion(TimeUs t_sample_us, double vx_mps, double vy_mps, bool box_jumped,
                                TimeUs span_us = 0);

  BoxParamsEstimate estimate() const;
  const BoxParamsCounters& counters() const { return counters_; }
  const BoxParamsEstimatorParams& params() const { return params_; }

 private:
  struct Tick {
    TimeUs t_us = 0;
    double fx = 0.0, fy = 0.0;
    bool valid = false;    ///< finite and below max_force_N
    bool contact = false;
  };
  struct Sample {
    TimeUs t_us = 0;
    double vx = 0.0, vy = 0.0;
    TimeUs span_us = 0;  ///< the velocity averages [t - span/2, t + span/2]
  };
  const Tick& tick(int age) const;      ///< age 0 = newest
  const Sample& sample(int age) const;  ///< age 0 = newest
  void store(TimeUs t_us, double fx, double fy, bool valid, bool contact);
  /// integral(F w dt) from t1 - h1/2 to t2 + h2/2, w the trapezoid that ramps from 0 to 1
  /// over [t1 - h1/2, t1 + h1/2] and back to 0 over [t2 - h2/2, t2 + h2/2] (the weight with
  /// which F enters the difference of two velocities averaged over h1 and h2; h = 0: plain
  /// integral(F dt) over [t1, t2]); Updated, NoContact or NoForceHistory.
  BoxParamsStatus integrate(TimeUs t1, TimeUs h1, TimeUs t2, TimeUs h2, double& ix, double& iy) const;
  BoxParamsStatus check_force_stamp(TimeUs t_us);
  /// The window from sample(age) to sample(0).
  BoxParamsStatus close_window(int age);

  BoxParamsEstimatorParams params_{};
  BoxParamsCounters counters_{};
  Tick ring_[kBoxForceHistoryTicks];
  int newest_ = -1;
  int count_ = 0;
  Sample chain_[kBoxVelocityHistory];  ///< the newest unbroken run of sliding samples
  int chain_newest_ = -1;
  int chain_count_ = 0;
  int force_reject_run_ = 0;   ///< consecutive out-of-order force ticks
  int sample_reject_run_ = 0;  ///< consecutive out-of-order velocity samples
  int gate_reject_score_ = 0;  ///< +1 per window the residual gate rejects, -1 per accepted
  TimeUs last_sample_us_ = -1;
  // theta = [a, b] = [1/m, mu g], its covariance P and the prior's variances.
  double a_ = 0.0, b_ = 0.0;
  double paa_ = 0.0, pab_ = 0.0, pbb_ = 0.0;
  double paa0_ = 0.0, pbb0_ = 0.0;
  double push_average_N_ = 0.0;  ///< running average of the windows' mean push
  bool have_push_average_ = false;
  TimeUs last_update_us_ = -1;
};

/// The box's velocity for the estimator, from its raw mocap positions: a central difference
/// over kBoxVelocitySpan sample intervals, stamped at the middle of its interval. The box
/// filter's velocity (BoxEstimator) lags the trot's force oscillation (about 3 Hz) and would
/// shrink the velocity change each push makes, which reads as a heavier box; a central
/// difference has no lag and attenuates a 3 Hz oscillation by 3 % over 40 ms, at the cost of
/// noise (sqrt(2) sigma_p / 40 ms, 0.1 m/s for 3 mm), which the estimator's windows average.
/// A non-finite or out-of-order position, a gap longer than max_gap_us, or a jump restarts it.
inline constexpr int kBoxVelocitySpan = 4;

class BoxVelocityDifference {
 public:
  explicit BoxVelocityDifference(TimeUs max_gap_us = 30000) : max_gap_us_(max_gap_us) {}
  void reset() { count_ = 0; }
  /// One box position sample (world, at its own time). True when a velocity is ready: `t_us`
  /// its time (the middle of the span), `vx`, `vy` [m/s], and `restarted` true for the first
  /// velocity after a restart (the estimator must not join it to what came before).
  bool on_position(TimeUs t_sample_us, double x_m, double y_m, bool jumped, TimeUs& t_us, double& vx,
                   double& vy, bool& restarted);
  /// The span of the last velocity returned (its oldest to its newest position) [us].
  TimeUs span_us() const { return span_us_; }

 private:
  struct P {
    TimeUs t_us = 0;
    double x = 0.0, y = 0.0;
  };
  P ring_[kBoxVelocitySpan + 1];
  int count_ = 0;   ///< samples since the last restart
  int newest_ = 0;  ///< index of the newest
  bool restarted_ = true;
  TimeUs max_gap_us_;
  TimeUs span_us_ = 0;
};

}  // namespace locopush::estimation
