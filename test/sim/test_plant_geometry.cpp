// Obstacle overlap (separating axes) and the head-disc contact with the box rectangle.
#include "test/sim/plant_geometry.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using namespace locopush::sim;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kQuarterTurn = kPi / 4;  // 45 degrees
}

TEST_GROUP(ObstacleOverlap) {
  // The 0.4 x 0.4 box at the origin.
  OrientedRect box{0.0, 0.0, 0.0, 0.2, 0.2};
};

TEST(ObstacleOverlap, AnAlignedBoxClearOfTheObstacleDoesNotCollide) {
  CHECK_FALSE(rectangles_overlap(box, Obstacle{0.35, 0.0, 0.1, 0.1}));
}

TEST(ObstacleOverlap, TheSameBoxTurnedFortyFiveDegreesReachesItWithACorner) {
  box.yaw_rad = kQuarterTurn;  // corner at x = 0.2 sqrt(2) = 0.283 > 0.25
  CHECK_TRUE(rectangles_overlap(box, Obstacle{0.35, 0.0, 0.1, 0.1}));
}

TEST(ObstacleOverlap, ATurnedBoxWhoseBoundingBoxOverlapsButItselfDoesNotIsClear) {
  box.yaw_rad = kQuarterTurn;  // diamond |x| + |y| <= 0.283; obstacle's nearest corner sums to 0.4
  CHECK_FALSE(rectangles_overlap(box, Obstacle{0.25, 0.25, 0.05, 0.05}));
}

TEST(ObstacleOverlap, TouchingEdgesDoNotCountAndAnyPenetrationDoes) {
  box.half_a_m = 0.25;  // binary-exact sizes: the gap below is exactly zero
  CHECK_FALSE(rectangles_overlap(box, Obstacle{0.5, 0.0, 0.25, 0.25}));
  CHECK_TRUE(rectangles_overlap(box, Obstacle{0.499, 0.0, 0.25, 0.25}));
}

TEST(ObstacleOverlap, ABoxInsideALargeObstacleCollides) {
  box.cx_m = 1.0;
  box.yaw_rad = 0.3;
  CHECK_TRUE(rectangles_overlap(box, Obstacle{1.0, 0.0, 2.0, 2.0}));
}

TEST_GROUP(DiscContact) {
  OrientedRect box{1.0, 0.0, 0.0, 0.2, 0.2};
};

TEST(DiscContact, ADiscBehindTheRearFaceTouchesItAtItsOffset) {
  const DiscContact c = disc_rectangle_contact(box, Eigen::Vector2d(0.8 - 0.025, 0.1), 0.03);
  CHECK_TRUE(c.touching);
  CHECK_TRUE(c.face == BoxFace::Rear);
  DOUBLES_EQUAL(0.005, c.penetration_m, 1e-12);
  DOUBLES_EQUAL(-0.2, c.point_local.x(), 1e-12);
  DOUBLES_EQUAL(0.1, c.point_local.y(), 1e-12);
  DOUBLES_EQUAL(-1.0, c.normal_w.x(), 1e-12);
}

TEST(DiscContact, ATurnedBoxGivesTheSameLocalOffset) {
  box.yaw_rad = 0.6;
  const Eigen::Vector2d e1(std::cos(0.6), std::sin(0.6)), e2(-e1.y(), e1.x());
  const Eigen::Vector2d centre = Eigen::Vector2d(1.0, 0.0) + (-0.2 - 0.02) * e1 - 0.07 * e2;
  const DiscContact c = disc_rectangle_contact(box, centre, 0.03);
  CHECK_TRUE(c.touching && c.face == BoxFace::Rear);
  DOUBLES_EQUAL(-0.07, c.point_local.y(), 1e-12);
  DOUBLES_EQUAL(0.01, c.penetration_m, 1e-12);
  DOUBLES_EQUAL(-e1.x(), c.normal_w.x(), 1e-12);
  DOUBLES_EQUAL(-e1.y(), c.normal_w.y(), 1e-12);
}

TEST(DiscContact, ADiscAwayFromTheBoxDoesNotTouch) {
  const DiscContact c = disc_rectangle_contact(box, Eigen::Vector2d(0.5, 0.0), 0.03);
  CHECK_FALSE(c.touching);
  CHECK_TRUE(c.penetration_m < 0.0);
}

TEST(DiscContact, ADiscCentreInsideTheBoxIsPushedOutThroughTheNearestFace) {
  const DiscContact c = disc_rectangle_contact(box, Eigen::Vector2d(0.81, 0.0), 0.03);
  CHECK_TRUE(c.touching && c.face == BoxFace::Rear);
  DOUBLES_EQUAL(0.04, c.penetration_m, 1e-12);
  DOUBLES_EQUAL(-1.0, c.normal_w.x(), 1e-12);
}

TEST(DiscContact, NearACornerTheNormalPointsFromTheCorner) {
  const DiscContact c = disc_rectangle_contact(box, Eigen::Vector2d(0.79, 0.21), 0.03);
  CHECK_TRUE(c.touching);
  DOUBLES_EQUAL(-std::sqrt(0.5), c.normal_w.x(), 1e-12);
  DOUBLES_EQUAL(std::sqrt(0.5), c.normal_w.y(), 1e-12);
}
