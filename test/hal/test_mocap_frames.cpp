// NED to the firmware's world frame, component ids to bodies, and the sender clock mapping.
#include "hal/mocap/mocap_frames.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>

using namespace locopush::hal;

namespace {

/// v' = R(q) v for a unit quaternion (w, x, y, z).
void rotate(const double q[4], const double v[3], double out[3]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  for (int i = 0; i < 3; ++i) out[i] = r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2];
}

AttPosMocap pose(float w, float x, float y, float z) {
  AttPosMocap m;
  m.q[0] = w;
  m.q[1] = x;
  m.q[2] = y;
  m.q[3] = z;
  m.x = 1.0f;
  m.y = 2.0f;
  m.z = -0.25f;
  return m;
}

}  // namespace

TEST_GROUP(MocapFrames) {
  double p[3];
  double q[4];
};

TEST(MocapFrames, MirrorsYAndZOfThePosition) {
  CHECK_TRUE(ned_to_world(pose(1, 0, 0, 0), p, q));
  DOUBLES_EQUAL(1.0, p[0], 0.0);
  DOUBLES_EQUAL(-2.0, p[1], 0.0);  // 2 m east = 2 m to the right
  DOUBLES_EQUAL(0.25, p[2], 0.0);  // 0.25 m above the ground
}

// Yaw +90 deg in NED turns the nose from north to east, i.e. to the right: in the z-up world
// that is yaw -90 deg, and the trunk's forward axis points along -y.
TEST(MocapFrames, TurnsAYawToTheEastIntoANegativeWorldYaw) {
  const float h = static_cast<float>(std::sqrt(0.5));
  CHECK_TRUE(ned_to_world(pose(h, 0, 0, h), p, q));
  const double forward[3] = {1, 0, 0};
  double world[3];
  rotate(q, forward, world);
  DOUBLES_EQUAL(0.0, world[0], 1e-6);
  DOUBLES_EQUAL(-1.0, world[1], 1e-6);
  DOUBLES_EQUAL(-M_PI / 2, 2 * std::atan2(q[3], q[0]), 1e-6);
}

// For any attitude, a body vector given in FRD and rotated into NED must land on the same
// world vector as that body vector given in FLU rotated with the converted quaternion.
TEST(MocapFrames, AgreesWithTheFrameChangeForArbitraryAttitudes) {
  for (int i = 0; i < 50; ++i) {
    const double a = 0.3 * i, b = 0.17 * i + 0.4, c = -0.11 * i;
    double raw[4] = {std::cos(a), std::sin(a) * std::cos(b),
                     std::sin(a) * std::sin(b) * std::cos(c),
                     std::sin(a) * std::sin(b) * std::sin(c)};
    AttPosMocap m = pose(static_cast<float>(raw[0]), static_cast<float>(raw[1]),
                         static_cast<float>(raw[2]), static_cast<float>(raw[3]));
    CHECK_TRUE(ned_to_world(m, p, q));
    const double qn[4] = {m.q[0], m.q[1], m.q[2], m.q[3]};
    const double v_frd[3] = {0.3, -0.7, 0.2};
    const double v_flu[3] = {v_frd[0], -v_frd[1], -v_frd[2]};
    double in_ned[3], in_world[3];
    rotate(qn, v_frd, in_ned);
    rotate(q, v_flu, in_world);
    DOUBLES_EQUAL(in_ned[0], in_world[0], 1e-6);
    DOUBLES_EQUAL(-in_ned[1], in_world[1], 1e-6);
    DOUBLES_EQUAL(-in_ned[2], in_world[2], 1e-6);
  }
}

TEST(MocapFrames, NormalisesAndRefusesQuaternionsFarFromUnitLength) {
  CHECK_TRUE(ned_to_world(pose(1.005f, 0, 0, 0), p, q));
  DOUBLES_EQUAL(1.0, q[0], 1e-12);
  CHECK_FALSE(ned_to_world(pose(0.9f, 0, 0, 0), p, q));
  CHECK_FALSE(ned_to_world(pose(0, 0, 0, 0), p, q));
}

TEST(MocapFrames, TellsTheBodiesByComponentId) {
  MocapBodyIds ids;
  ids.robot_compid = 10;
  ids.box_compid = 20;
  MocapBody body;
  CHECK_TRUE(body_of_component(20, ids, body));
  CHECK(body == MocapBody::Box);
  CHECK_TRUE(body_of_component(10, ids, body));
  CHECK(body == MocapBody::Robot);
  CHECK_FALSE(body_of_component(1, ids, body));
}

TEST(MocapFrames, MapsSenderTimeByTheFastestDelivery) {
  SenderClock clock(1, 0);
  // The sender's clock is 5 s ahead of ours; samples taken at our 10, 11 and 12 ms arrive
  // after 3, 2 and 4 ms. Mapped times are true time plus the fastest delivery seen so far
  // (transport_latency_us removes that part when it is known).
  LONGS_EQUAL(10000 + 3000, clock.map(5010000, 13000));
  LONGS_EQUAL(11000 + 2000, clock.map(5011000, 13000));
  LONGS_EQUAL(12000 + 2000 + 1, clock.map(5012000, 16000));  // +1 us of allowed drift
}

TEST(MocapFrames, FollowsASenderThatRestarts) {
  SenderClock clock(1, 500);
  clock.map(9000000, 1000);
  LONGS_EQUAL(2100 - 500, clock.map(100, 2100));  // time went back: the offset is learnt afresh
}
