#include "firmware/control/path.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>

using namespace locopush::control;

TEST_GROUP(Path) {
  Path path;
  // An L: 2 m along +x at 0.5 m/s, then 1 m along +y at 0.1 m/s.
  const Waypoint ell[3] = {{0.0, 0.0, 0.5}, {2.0, 0.0, 0.1}, {2.0, 1.0, 0.0}};
};

TEST(Path, MeasuresArcLengthAndInterpolatesPositions) {
  CHECK(path.set(ell, 3) == PathStatus::Ok);
  DOUBLES_EQUAL(3.0, path.length(), 1e-12);
  const PathPoint p = path.at(2.5);
  DOUBLES_EQUAL(2.0, p.x_m, 1e-12);
  DOUBLES_EQUAL(0.5, p.y_m, 1e-12);
  DOUBLES_EQUAL(0.1, p.speed_mps, 1e-12);
  DOUBLES_EQUAL(0.5, path.at(1.0).speed_mps, 1e-12);
}

TEST(Path, HeadingIsTheTangentAwayFromCorners) {
  CHECK(path.set(ell, 3, 0.1) == PathStatus::Ok);
  DOUBLES_EQUAL(0.0, path.at(1.0).heading_rad, 1e-12);
  DOUBLES_EQUAL(M_PI / 2, path.at(2.5).heading_rad, 1e-12);
}

TEST(Path, HeadingTurnsContinuouslyThroughACorner) {
  CHECK(path.set(ell, 3, 0.1) == PathStatus::Ok);
  DOUBLES_EQUAL(M_PI / 4, path.at(2.0).heading_rad, 1e-9);
  double largest_step = 0.0;
  for (double s = 1.8; s < 2.2; s += 1e-4) {
    largest_step = std::max(largest_step, std::fabs(path.at(s + 1e-4).heading_rad - path.at(s).heading_rad));
  }
  // 90 degrees over 0.2 m of arc: about 7.9e-4 rad per 1e-4 m.
  CHECK_TRUE(largest_step < 1e-3);
}

TEST(Path, ProjectsPointsOntoTheNearestSegment) {
  CHECK(path.set(ell, 3) == PathStatus::Ok);
  DOUBLES_EQUAL(1.2, path.project(1.2, -0.3), 1e-12);
  DOUBLES_EQUAL(2.6, path.project(2.4, 0.6), 1e-12);
  DOUBLES_EQUAL(0.0, path.project(-1.0, 0.0), 1e-12);
  DOUBLES_EQUAL(3.0, path.project(2.0, 5.0), 1e-12);
}

// project() keeps its last answer: asked again for the same point it must still be the answer
// of the path it now holds, after a new set() and after a refused one.
TEST(Path, AProjectionAskedAgainIsThatOfThePathItNowHolds) {
  CHECK(path.set(ell, 3) == PathStatus::Ok);
  DOUBLES_EQUAL(1.2, path.project(1.2, -0.3), 1e-12);
  DOUBLES_EQUAL(1.2, path.project(1.2, -0.3), 1e-12);
  DOUBLES_EQUAL(2.6, path.project(2.4, 0.6), 1e-12);
  // Along +y from the origin: the same point now projects to its y, which is 0 (clamped).
  const Waypoint up[2] = {{0.0, 0.0, 0.5}, {0.0, 2.0, 0.0}};
  CHECK(path.set(up, 2) == PathStatus::Ok);
  DOUBLES_EQUAL(0.0, path.project(1.2, -0.3), 1e-12);
  DOUBLES_EQUAL(0.6, path.project(2.4, 0.6), 1e-12);
  // A refused set() keeps the path, and so the answer.
  const Waypoint bad[2] = {{0.0, 0.0, 0.5}, {0.0, 0.0, 0.0}};
  CHECK(path.set(bad, 2) == PathStatus::RepeatedPoint);
  DOUBLES_EQUAL(0.6, path.project(2.4, 0.6), 1e-12);
  // A copy answers for its own path once it is set anew.
  Path copy = path;
  CHECK(copy.set(ell, 3) == PathStatus::Ok);
  DOUBLES_EQUAL(2.6, copy.project(2.4, 0.6), 1e-12);
  DOUBLES_EQUAL(0.6, path.project(2.4, 0.6), 1e-12);
}

TEST(Path, ReferenceAdvancesAtThePathSpeedButWaitsForAStalledBox) {
  CHECK(path.set(ell, 3) == PathStatus::Ok);
  double s = 0.0;
  for (int i = 0; i < 100; ++i) s = advance_reference(path, s, s, 0.01, 0.3);  // box keeps up
  DOUBLES_EQUAL(0.5, s, 1e-9);
  for (int i = 0; i < 200; ++i) s = advance_reference(path, s, 0.5, 0.01, 0.3);  // box stalls at 0.5
  DOUBLES_EQUAL(0.8, s, 1e-9);
  for (int i = 0; i < 10000; ++i) s = advance_reference(path, s, path.length(), 0.01, 0.3);
  DOUBLES_EQUAL(path.length(), s, 1e-9);
}

TEST(Path, TargetModePointsTheHeadingAtTheTarget) {
  CHECK(path.set_target(1.0, 1.0, 2.0, 2.0, 0.3) == PathStatus::Ok);
  DOUBLES_EQUAL(M_PI / 4, path.at(0.3).heading_rad, 1e-12);
  DOUBLES_EQUAL(std::sqrt(2.0), path.length(), 1e-12);
}

TEST(Path, RejectsBadWaypointsAndKeepsTheOldPath) {
  CHECK(path.set(ell, 3) == PathStatus::Ok);
  const Waypoint one[1] = {{0, 0, 0.1}};
  CHECK(path.set(one, 1) == PathStatus::TooFewPoints);
  Waypoint bad[2] = {{0, 0, 0.1}, {1, 0, 0.1}};
  bad[1].x_m = std::numeric_limits<double>::quiet_NaN();
  CHECK(path.set(bad, 2) == PathStatus::NonFinite);
  bad[1].x_m = 0.0;
  CHECK(path.set(bad, 2) == PathStatus::RepeatedPoint);
  bad[1].x_m = 1.0;
  bad[0].speed_mps = -0.1;
  CHECK(path.set(bad, 2) == PathStatus::BadSpeed);
  CHECK(path.set(ell, Path::kMaxWaypoints + 1) == PathStatus::TooManyPoints);
  DOUBLES_EQUAL(3.0, path.length(), 1e-12);
}

// ---- arcs ---------------------------------------------------------------------------------------

TEST_GROUP(PathArcs) {
  Path path;
  // From (0, 0) heading +x, a quarter circle of radius 1 to the left to (1, 1), then 1 m along +y.
  const Waypoint quarter[3] = {{0.0, 0.0, 0.2}, {1.0, 1.0, 0.3}, {1.0, 2.0, 0.0}};
  const double turns[2] = {M_PI / 2, 0.0};
};

TEST(PathArcs, AnArcSegmentIsOnItsCircleAndItsLengthIsRadiusTimesTurn) {
  CHECK(path.set(quarter, turns, 3, 0.1) == PathStatus::Ok);
  DOUBLES_EQUAL(M_PI / 2 + 1.0, path.length(), 1e-12);
  for (double s = 0.0; s <= M_PI / 2; s += 0.05) {
    const PathPoint p = path.at(s);
    // The circle about (0, 1) of radius 1, reached at angle s from the start.
    DOUBLES_EQUAL(std::sin(s), p.x_m, 1e-12);
    DOUBLES_EQUAL(1.0 - std::cos(s), p.y_m, 1e-12);
    DOUBLES_EQUAL(s, p.heading_rad, 1e-12);
    DOUBLES_EQUAL(1.0, p.curvature_1pm, 1e-12);
    DOUBLES_EQUAL(0.2, p.speed_mps, 0.0);
  }
  const PathPoint after = path.at(M_PI / 2 + 0.5);
  DOUBLES_EQUAL(1.0, after.x_m, 1e-12);
  DOUBLES_EQUAL(1.5, after.y_m, 1e-12);
  DOUBLES_EQUAL(0.0, after.curvature_1pm, 0.0);
  DOUBLES_EQUAL(0.3, after.speed_mps, 0.0);
}

TEST(PathArcs, TheTangentIsContinuousWhereAnArcMeetsALine) {
  CHECK(path.set(quarter, turns, 3, 0.1) == PathStatus::Ok);
  DOUBLES_EQUAL(path.segment_end_heading(0), path.segment_start_heading(1), 1e-12);
  double largest = 0.0;
  for (double s = 1.0; s < 2.0; s += 1e-4) {
    largest = std::max(largest, std::fabs(path.at(s + 1e-4).heading_rad - path.at(s).heading_rad));
  }
  // Curvature 1 on the arc: 1e-4 rad per 1e-4 m, no step at the tangent point.
  CHECK_TRUE(largest < 1.01e-4);
}

TEST(PathArcs, AnArcToTheRightTurnsTheOtherWay) {
  const Waypoint w[2] = {{0.0, 0.0, 0.2}, {1.0, -1.0, 0.0}};
  const double t[1] = {-M_PI / 2};
  CHECK(path.set(w, t, 2, 0.1) == PathStatus::Ok);
  const PathPoint p = path.at(M_PI / 4);
  DOUBLES_EQUAL(std::sqrt(0.5), p.x_m, 1e-12);
  DOUBLES_EQUAL(-(1.0 - std::sqrt(0.5)), p.y_m, 1e-12);
  DOUBLES_EQUAL(-M_PI / 4, p.heading_rad, 1e-12);
  DOUBLES_EQUAL(-1.0, p.curvature_1pm, 1e-12);
}

TEST(PathArcs, ProjectsOntoTheArc) {
  CHECK(path.set(quarter, turns, 3, 0.1) == PathStatus::Ok);
  // Inside and outside the circle, on the ray from its centre (0, 1) at 45 degrees.
  DOUBLES_EQUAL(M_PI / 4, path.project(0.5 * std::sqrt(0.5), 1.0 - 0.5 * std::sqrt(0.5)), 1e-9);
  DOUBLES_EQUAL(M_PI / 4, path.project(2.0 * std::sqrt(0.5), 1.0 - 2.0 * std::sqrt(0.5)), 1e-9);
  // Beyond the arc's ends the nearest point is an end, or the line after it.
  DOUBLES_EQUAL(0.0, path.project(-0.5, -0.2), 1e-9);
  DOUBLES_EQUAL(M_PI / 2 + 0.7, path.project(1.2, 1.7), 1e-9);
  // The centre is as near to every point of the arc: any of them, on the arc.
  const double s = path.project(0.0, 1.0);
  CHECK_TRUE(s >= 0.0 && s <= M_PI / 2 + 1e-9);
}

TEST(PathArcs, BadTurnsAreRefusedAndKeepTheOldPath) {
  CHECK(path.set(quarter, turns, 3, 0.1) == PathStatus::Ok);
  const double half_circle[2] = {M_PI, 0.0};
  CHECK(path.set(quarter, half_circle, 3, 0.1) == PathStatus::BadTurn);
  const double nan_turn[2] = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  CHECK(path.set(quarter, nan_turn, 3, 0.1) == PathStatus::BadTurn);
  DOUBLES_EQUAL(M_PI / 2 + 1.0, path.length(), 1e-12);
  // No turns at all: the polyline, as set() without them.
  CHECK(path.set(quarter, nullptr, 3, 0.1) == PathStatus::Ok);
  DOUBLES_EQUAL(std::sqrt(2.0) + 1.0, path.length(), 1e-12);
}
