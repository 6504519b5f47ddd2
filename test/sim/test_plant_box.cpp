// The box on its own: Coulomb stick and slip, stopping distance, rotational friction.
#include "test/sim/plant_box.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using namespace locopush::sim;

namespace {
constexpr double kG = 9.81;
constexpr double kDt = 0.00025;
constexpr int kStepsPerSecond = 4000;
}  // namespace

TEST_GROUP(BoxFriction) {
  BoxParams box;  // 5 kg, 0.4 x 0.4 m, mu 0.5
  BoxState s;

  double friction_force() const { return box.mu * box.mass_kg * kG; }
  void run(double seconds, const Eigen::Vector2d& force, double torque) {
    const int n = static_cast<int>(seconds * kStepsPerSecond);
    for (int i = 0; i < n; ++i) step_box(box, kG, force, torque, kDt, s);
  }
};

TEST(BoxFriction, APushAboveMuMgAcceleratesAtTheCoulombRate) {
  const double push = 1.2 * friction_force();
  run(1.0, Eigen::Vector2d(push, 0.0), 0.0);
  const double expected = (push - friction_force()) / box.mass_kg;
  DOUBLES_EQUAL(expected, s.vx_mps, 0.01 * expected);
  DOUBLES_EQUAL(0.5 * expected, s.x_m, 0.01 * 0.5 * expected);
  DOUBLES_EQUAL(0.0, s.vy_mps, 1e-15);
  CHECK_FALSE(s.sticking);
}

TEST(BoxFriction, TheSameHoldsOnTheLowFrictionVariantAndAlongAnyDirection) {
  box.mu = 0.2;
  const double push = 2.0 * friction_force();
  const Eigen::Vector2d dir(std::cos(2.0), std::sin(2.0));
  run(1.0, push * dir, 0.0);
  const double expected = (push - friction_force()) / box.mass_kg;
  DOUBLES_EQUAL(expected * dir.x(), s.vx_mps, 0.01 * expected);
  DOUBLES_EQUAL(expected * dir.y(), s.vy_mps, 0.01 * expected);
}

TEST(BoxFriction, APushBelowMuMgLeavesTheBoxExactlyWhereItWas) {
  run(2.0, Eigen::Vector2d(0.95 * friction_force(), 0.0), 0.0);
  DOUBLES_EQUAL(0.0, s.x_m, 0.0);
  DOUBLES_EQUAL(0.0, s.vx_mps, 0.0);
  CHECK_TRUE(s.sticking);
}

TEST(BoxFriction, ASlidingBoxStopsAtTheCoulombStoppingDistance) {
  const double v0 = 1.0;
  s.vx_mps = v0;
  s.sticking = false;
  run(1.0, Eigen::Vector2d::Zero(), 0.0);
  DOUBLES_EQUAL(v0 * v0 / (2.0 * box.mu * kG), s.x_m, 0.005 * s.x_m);
  DOUBLES_EQUAL(0.0, s.vx_mps, 0.0);
  CHECK_TRUE(s.sticking);
}

TEST(BoxFriction, RotationalFrictionArmIsTheMeanDistanceOfTheFootprintFromItsCentre) {
  // Midpoint rule over a 0.4 x 0.25 rectangle.
  const double a = 0.4, b = 0.25;
  const int n = 400;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = -a / 2 + a * (i + 0.5) / n, y = -b / 2 + b * (j + 0.5) / n;
      sum += std::sqrt(x * x + y * y);
    }
  }
  DOUBLES_EQUAL(sum / (n * n), rotational_friction_arm(a, b), 1e-6);
  DOUBLES_EQUAL(0.38260 * 0.4, rotational_friction_arm(0.4, 0.4), 1e-5);
}

TEST(BoxFriction, ASpinningBoxDeceleratesAtTheFrictionTorqueAndStops) {
  const double w0 = 3.0;
  s.yaw_rate_radps = w0;
  s.sticking = false;
  const double torque = box.mu * box.mass_kg * kG * rotational_friction_arm(0.4, 0.4);
  const double decel = torque / box_yaw_inertia(box);
  run(0.5 * w0 / decel, Eigen::Vector2d::Zero(), 0.0);  // half-way to the stop
  DOUBLES_EQUAL(0.5 * w0, s.yaw_rate_radps, 0.01 * w0);
  run(w0 / decel, Eigen::Vector2d::Zero(), 0.0);
  DOUBLES_EQUAL(0.0, s.yaw_rate_radps, 0.0);
  DOUBLES_EQUAL(w0 * w0 / (2.0 * decel), s.yaw_rad, 0.01 * s.yaw_rad);
  DOUBLES_EQUAL(0.0, s.x_m, 1e-15);
  CHECK_TRUE(s.sticking);
}

TEST(BoxFriction, ATorqueInsideTheLimitSurfaceDoesNotTurnTheBox) {
  const double max_torque = box.mu * box.mass_kg * kG * rotational_friction_arm(0.4, 0.4);
  run(1.0, Eigen::Vector2d::Zero(), 0.9 * max_torque);
  DOUBLES_EQUAL(0.0, s.yaw_rad, 0.0);
}

TEST(BoxFriction, APushThroughTheCentreWithATorqueStartsBothMotionsWhenTheirSumLeavesTheLimitSurface) {
  // Each alone is inside the limit surface; together (0.8^2 + 0.8^2 > 1) they are not.
  const double c = rotational_friction_arm(0.4, 0.4);
  const Eigen::Vector2d push(0.8 * friction_force(), 0.0);
  run(0.5, push, 0.8 * friction_force() * c);
  CHECK_TRUE(s.x_m > 0.0);
  CHECK_TRUE(s.yaw_rad > 0.0);
  // and the friction wrench stays on the limit surface while it slides
  const BoxFriction f = step_box(box, kG, push, 0.8 * friction_force() * c, kDt, s);
  const double on_surface = std::hypot(std::hypot(f.fx_N, f.fy_N), f.torque_Nm / c);
  DOUBLES_EQUAL(friction_force(), on_surface, 1e-9 * friction_force());
}
