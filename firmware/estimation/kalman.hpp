// The one linear filter the estimators are built from: a position/velocity pair along one
// axis, driven by a known acceleration (zero for a constant-velocity model) and corrected by
// position measurements. White acceleration noise of standard deviation sigma_a enters as
// process noise; the discretisation is exact for a constant acceleration over the step.
#pragma once

#include <Eigen/Core>

namespace locopush::estimation {

struct AxisFilter {
  Eigen::Vector2d x = Eigen::Vector2d::Zero();  ///< (position, velocity)
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity();

  void reset(double position, double velocity, double var_position, double var_velocity) {
    x << position, velocity;
    P << var_position, 0.0, 0.0, var_velocity;
  }

  /// x <- F x + G a, P <- F P F' + G G' sigma_a^2 with F = [1 dt; 0 1], G = [dt^2/2; dt].
  void predict(double dt, double accel, double sigma_a) {
    const double g0 = 0.5 * dt * dt;
    const double g1 = dt;
    x(0) += dt * x(1) + g0 * accel;
    x(1) += g1 * accel;
    const double p00 = P(0, 0) + dt * (P(1, 0) + P(0, 1)) + dt * dt * P(1, 1);
    const double p01 = P(0, 1) + dt * P(1, 1);
    const double p11 = P(1, 1);
    const double q = sigma_a * sigma_a;
    P << p00 + g0 * g0 * q, p01 + g0 * g1 * q, p01 + g0 * g1 * q, p11 + g1 * g1 * q;
  }

  /// Position measurement z with variance r. `innovation` is z - position (already wrapped
  /// by the caller for angles).
  void correct(double innovation, double r) {
    const double s = P(0, 0) + r;  // > 0: r > 0 and P stays positive semi-definite
    const Eigen::Vector2d k(P(0, 0) / s, P(1, 0) / s);
    x += k * innovation;
    // Joseph form keeps P symmetric and positive semi-definite.
    Eigen::Matrix2d ikh = Eigen::Matrix2d::Identity();
    ikh(0, 0) -= k(0);
    ikh(1, 0) -= k(1);
    P = ikh * P * ikh.transpose();
    P(0, 0) += k(0) * k(0) * r;
    P(0, 1) += k(0) * k(1) * r;
    P(1, 0) += k(1) * k(0) * r;
    P(1, 1) += k(1) * k(1) * r;
  }
};

}  // namespace locopush::estimation
