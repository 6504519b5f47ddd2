// Angle unwrapping: a heading that crosses +-pi stays continuous next to its previous value.
#include "firmware/model/angles.hpp"

#include <cmath>

#include <CppUTest/TestHarness.h>

using locopush::model::kPi;
using locopush::model::unwrap_near;
using locopush::model::wrap_pi;

TEST_GROUP(Angles){};

TEST(Angles, UnwrapNearLandsWithinHalfATurnOfTheNeighbour) {
  for (double near = -20.0; near <= 20.0; near += 0.37) {
    for (double a = -10.0; a <= 10.0; a += 0.29) {
      const double u = unwrap_near(a, near);
      CHECK_TRUE(u >= near - kPi - 1e-12 && u < near + kPi + 1e-12);
      const double turns = (u - a) / (2.0 * kPi);  // a whole number of turns apart
      DOUBLES_EQUAL(std::round(turns), turns, 1e-9);
    }
  }
}

TEST(Angles, AHeadingCrossingPiStaysContinuous) {
  // atan2 readings of a box turning through 180 deg at 0.01 rad per sample.
  double prev = 3.0;
  for (int i = 1; i < 50; ++i) {
    const double truth = 3.0 + 0.01 * i;
    const double reading = std::atan2(std::sin(truth), std::cos(truth));
    const double u = unwrap_near(reading, prev);
    DOUBLES_EQUAL(truth, u, 1e-9);
    prev = u;
  }
}

TEST(Angles, WrapPiIsTheUnwrapNextToZero) {
  DOUBLES_EQUAL(0.5, wrap_pi(0.5 + 4.0 * kPi), 1e-12);
  DOUBLES_EQUAL(-3.0, wrap_pi(-3.0 - 2.0 * kPi), 1e-12);
  DOUBLES_EQUAL(kPi - 0.1, wrap_pi(-kPi - 0.1), 1e-12);
}
