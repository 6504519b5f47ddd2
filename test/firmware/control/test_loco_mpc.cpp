#include "firmware/control/loco_mpc.hpp"
#include "firmware/model/leg_kinematics.hpp"

#include "alloc_counter.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <limits>

using namespace locopush::control;
using Eigen::Vector3d;
namespace model = locopush::model;

namespace {

constexpr int N = Stage2Qp::N;

// The robot pushing a box straight along +x at `speed` with a constant push `f_c`, on its
// reference: trunk behind the box's rear face, feet under the hips, trotting.
struct SteadyPush {
  LocoMpcInput<N> in;
  RobotParams robot;
  BoxParams box;
  SteadyPush(double speed, double f_c, double d, GaitType gait_type = GaitType::Trot, double phase_s = 0.0) {
    GaitScheduler gait;
    gait.request(gait_type);
    if (phase_s > 0.0) gait.advance(phase_s);
    gait.horizon_contacts(Stage2Qp::kDt, in.contact);
    for (int k = 0; k <= N; ++k) {
      BoxPlanarState& b = in.plan.box[k];
      b.x_m = 1.0 + speed * k * Stage2Qp::kDt;
      b.vx_mps = speed;
    }
    for (int k = 0; k < N; ++k) {
      in.plan.f_c_N[k] = f_c;
      in.plan.d_m[k] = d;
    }
    in.x0.position_m = trunk_reference_position(in.plan.box[0], d, box.depth_m, robot);
    in.x0.velocity_mps = Vector3d(speed, 0.0, 0.0);
    for (int i = 0; i < 4; ++i) {
      const model::Leg l = static_cast<model::Leg>(i);
      in.hip_offset_body_m[i] = model::hip_position_body(l);
      in.foot_world_m[i] = in.x0.position_m + model::stand_foot_position_body(l, robot.stand_height_m);
    }
  }
};

Vector3d force_sum(const LocoMpcOutput<N>& out, int k) {
  Vector3d s = Vector3d::Zero();
  for (int i = 0; i < 4; ++i) s += out.grf_world_N[k][i];
  return s;
}

}  // namespace

TEST_GROUP(LocoMpc) {
  LocoMpc<Stage2Qp> mpc;
  LocoMpcOutput<N> out;
  LocoMpcParams params;
  void setup() override {
    SteadyPush s(0.0, 0.0, 0.0);
    mpc.configure(s.robot, s.box, params);
  }
};

TEST(LocoMpc, StanceForcesLeanAgainstTheBoxReactionOnFourFeet) {
  SteadyPush s(0.3, 20.0, 0.0, GaitType::Stand);
  CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
  const Vector3d sum = force_sum(out, 0);
  // Steady speed: the feet push forward as hard as the box pushes back (sum f_x = f_c + m a,
  // a = 0) and carry the weight.
  DOUBLES_EQUAL(20.0, sum.x(), 1.0);
  DOUBLES_EQUAL(0.0, sum.y(), 0.5);
  DOUBLES_EQUAL(s.robot.mass_kg * params.gravity_mps2, sum.z(), 2.0);
}

TEST(LocoMpc, TheFeetCarryTheWeightUnderACentreOfMassOffTheTrunkOrigin) {
  // Standing still, the feet's normal forces centre under the centre of mass: with it 1 cm to
  // the left of the trunk origin and 2 cm ahead, the force-weighted mean foot is there too.
  // (About the origin instead, the left feet carry too little and the trunk rolls left.)
  for (const Vector3d& offset : {Vector3d(0.0, 0.0, 0.0), Vector3d(0.02, 0.01, 0.0)}) {
    SteadyPush s(0.0, 0.0, 0.0, GaitType::Stand);
    s.robot.com_offset_body_m = offset;
    mpc.configure(s.robot, s.box, params);
    CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
    double fz = 0.0;
    Vector3d moment = Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      fz += out.grf_world_N[0][i].z();
      moment += out.grf_world_N[0][i].z() * (s.in.foot_world_m[i] - s.in.x0.position_m);
    }
    const Vector3d centre = moment / fz;
    std::printf("\n  centre of mass at (%.3f, %.3f): feet's centre (%.4f, %.4f)", offset.x(), offset.y(), centre.x(),
                centre.y());
    DOUBLES_EQUAL(offset.x(), centre.x(), 1e-3);
    DOUBLES_EQUAL(offset.y(), centre.y(), 1e-3);
  }
}

TEST(LocoMpc, TheA1sCentreOfMassIsItsTrunksOffsetByItsShareOfTheMass) {
  const Vector3d c = RobotParams::a1_com_offset();
  DOUBLES_EQUAL(6.0 * 0.0041 / 13.74, c.y(), 1e-5);  // a1.urdf's trunk: 6 kg at 4.1 mm left
  DOUBLES_EQUAL(0.0, c.x(), 1e-12);
  DOUBLES_EQUAL(0.0, c.z(), 1e-12);
  CHECK_TRUE(RobotParams{}.com_offset_body_m.isZero());  // the SRBD plant's body
}

TEST(LocoMpc, TrottingForcesBalanceThePushOverTheGaitCycle) {
  // On one diagonal pair a forward push below the centre of mass also needs a sideways force
  // (its roll moment), so the balance holds over the horizon (one gait cycle), not per step.
  SteadyPush s(0.3, 20.0, 0.0, GaitType::Trot);
  CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
  Vector3d mean = Vector3d::Zero();
  for (int k = 0; k < N; ++k) mean += force_sum(out, k) / N;
  std::printf("\n  trot, 20 N push: mean sum f over the cycle = (%.2f, %.2f, %.2f) N\n", mean.x(),
              mean.y(), mean.z());
  DOUBLES_EQUAL(20.0, mean.x(), 3.0);
  DOUBLES_EQUAL(0.0, mean.y(), 2.0);
  DOUBLES_EQUAL(s.robot.mass_kg * params.gravity_mps2, mean.z(), 0.05 * s.robot.mass_kg * params.gravity_mps2);
}

TEST(LocoMpc, NoPushNoHorizontalForce) {
  SteadyPush s(0.0, 0.0, 0.0, GaitType::Stand);
  CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
  const Vector3d sum = force_sum(out, 0);
  DOUBLES_EQUAL(0.0, sum.x(), 0.5);
  DOUBLES_EQUAL(0.0, sum.y(), 0.5);
  DOUBLES_EQUAL(s.robot.mass_kg * params.gravity_mps2, sum.z(), 1.0);
}

TEST(LocoMpc, SwingFeetGetNoForceAtAnyStep) {
  SteadyPush s(0.3, 20.0, 0.05, GaitType::Trot, 0.07);
  CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
  int swing_steps = 0;
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < 4; ++i) {
      if (s.in.contact[k][i]) continue;
      ++swing_steps;
      DOUBLES_EQUAL(0.0, out.grf_world_N[k][i].norm(), 0.0);
    }
  }
  CHECK_TRUE(swing_steps >= 15);
}

TEST(LocoMpc, FrictionPyramidsAndNormalForceBoundsHold) {
  SteadyPush s(0.4, 45.0, 0.08, GaitType::Trot, 0.11);
  s.in.x0.velocity_mps.x() = 0.1;  // lagging: needs a hard shove
  s.in.x0.rpy_rad.z() = 0.2;
  CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < 4; ++i) {
      if (!s.in.contact[k][i]) continue;
      const Vector3d& f = out.grf_world_N[k][i];
      CHECK_TRUE(std::fabs(f.x()) <= params.mu_foot * f.z() + 1e-7);
      CHECK_TRUE(std::fabs(f.y()) <= params.mu_foot * f.z() + 1e-7);
      CHECK_TRUE(f.z() >= params.fz_min_N - 1e-7 && f.z() <= params.fz_max_N + 1e-7);
    }
  }
}

TEST(LocoMpc, ReferencePutsTheHeadOnTheRearFaceAtTheOffset) {
  RobotParams robot;
  BoxParams box;
  BoxPlanarState b;
  b.x_m = 2.0;
  b.y_m = -1.0;
  b.yaw_rad = 0.6;
  const double d = 0.07;
  const Vector3d p = trunk_reference_position(b, d, box.depth_m, robot);
  const Vector3d e1(std::cos(b.yaw_rad), std::sin(b.yaw_rad), 0.0);
  const Vector3d e2(-std::sin(b.yaw_rad), std::cos(b.yaw_rad), 0.0);
  const Vector3d head = p + robot.head_reach_m * e1;  // the trunk faces the box
  const Vector3d rel = head - Vector3d(b.x_m, b.y_m, head.z());
  DOUBLES_EQUAL(-0.5 * box.depth_m, rel.dot(e1), 1e-12);
  DOUBLES_EQUAL(d, rel.dot(e2), 1e-12);
  DOUBLES_EQUAL(robot.stand_height_m, p.z(), 0.0);
}

TEST(LocoMpc, ReferenceYawFollowsTheBoxHeading) {
  // A trunk square to the box: the reference is the box's heading (it turns at 0.02 rad per
  // step, within the reference's rate limit).
  SteadyPush s(0.3, 20.0, 0.0);
  s.in.x0.rpy_rad.z() = 0.3;
  for (int k = 0; k <= N; ++k) s.in.plan.box[k].yaw_rad = 0.3 + 0.02 * k;
  CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
  for (int k = 0; k <= N; ++k) DOUBLES_EQUAL(0.3 + 0.02 * k, out.reference[k](2), 1e-12);
}

TEST(LocoMpc, ReferenceYawTurnsATrunkTowardsTheBoxNoFasterThanItsRateLimit) {
  // A trunk 0.6 rad off the box's heading: the reference leaves the trunk's yaw at the rate
  // limit and meets the box's heading once the limit allows, and the trunk turns towards it.
  SteadyPush s(0.3, 20.0, 0.0);
  for (int k = 0; k <= N; ++k) s.in.plan.box[k].yaw_rad = 0.6;
  const double rate = LocoMpcParams{}.max_yaw_ref_rate_radps;
  CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
  bool met = false;
  for (int k = 0; k <= N; ++k) {
    const double reach = rate * (k + 1) * Stage2Qp::kDt;
    CHECK_TRUE(out.reference[k](2) <= reach + 1e-12);
    CHECK_TRUE(out.reference[k](2) <= 0.6 + 1e-12);
    CHECK_TRUE(out.reference[k](2) >= std::min(reach, 0.6) - 1e-12);
    met = met || std::fabs(out.reference[k](2) - 0.6) < 1e-12;
  }
  CHECK_EQUAL(rate * (N + 1) * Stage2Qp::kDt >= 0.6, met);
  CHECK_TRUE(out.predicted[N](2) > 0.05);
}

TEST(LocoMpc, NonFiniteInputIsBadInput) {
  SteadyPush s(0.3, 20.0, 0.0);
  s.in.foot_world_m[2].x() = std::numeric_limits<double>::quiet_NaN();
  CHECK(mpc.solve(s.in, out) == LocoStatus::BadInput);
  CHECK_FALSE(out.valid);
  SteadyPush t(0.3, 20.0, 0.0);
  t.in.plan.f_c_N[5] = std::numeric_limits<double>::infinity();
  CHECK(mpc.solve(t.in, out) == LocoStatus::BadInput);
}

TEST(LocoMpc, ReSolvingAllocatesNothing) {
  SteadyPush s(0.3, 20.0, 0.0);
  CHECK(mpc.solve(s.in, out) == LocoStatus::Ok);
  locopush::testing::HeapWindow window;
  for (int i = 0; i < 200; ++i) {
    SteadyPush t(0.3, 20.0 + 0.01 * i, 0.0, GaitType::Trot, 0.003 * i);
    CHECK(mpc.solve(t.in, out) == LocoStatus::Ok);
  }
  UNSIGNED_LONGS_EQUAL(0, window.counts().allocations());
}

TEST(LocoMpc, LiteralThreeMillisecondStepSolves) {
  static LocoMpc<Stage2Qp> fast;  // static: keeps the large workspace off the stack
  static LocoMpcOutput<Stage2Qp::N> o;
  SteadyPush s(0.3, 20.0, 0.0);
  LocoMpcParams fast_params = params;
  fast_params.dt_s = 0.003;
  fast.configure(s.robot, s.box, fast_params);
  LocoMpcInput<Stage2Qp::N> in3;
  in3 = s.in;
  GaitScheduler gait;
  gait.request(GaitType::Trot);
  gait.horizon_contacts(0.003, in3.contact);
  CHECK(fast.solve(in3, o) == LocoStatus::Ok);
  // The step enters the dynamics: over one step gravity (the affine term; the push is level)
  // takes g dt from v_z and g dt^2 / 2 from p_z.
  DOUBLES_EQUAL(-0.003 * params.gravity_mps2, fast.problem().c[0](11), 1e-15);
  DOUBLES_EQUAL(-0.5 * 0.003 * 0.003 * params.gravity_mps2, fast.problem().c[0](5), 1e-15);
  // A 30 ms horizon sees little of a sag, so it carries less of the weight than the 0.3 s one;
  // it must still push up and forward.
  CHECK_TRUE(force_sum(o, 0).z() > 0.5 * s.robot.mass_kg * params.gravity_mps2);
  CHECK_TRUE(force_sum(o, 0).x() > 0.0);
}

TEST(LocoMpc, TheReactionAtAHeadBelowTheCentreOfMassPitchesTheTrunkDown) {
  // Level trunk: the head is at the centre of mass's height, the push has no pitching moment.
  SteadyPush level(0.3, 40.0, 0.0, GaitType::Stand);
  CHECK(mpc.solve(level.in, out) == LocoStatus::Ok);
  const double dt = Stage2Qp::kDt;
  DOUBLES_EQUAL(0.0, mpc.problem().c[0](7), 1e-12);
  // Nose down by 0.2 rad: the head sits 0.28 sin(0.2) m below it, and 40 N pushing back there
  // is a nose-down moment 0.28 * 40 * sin(0.2) N m about y (omega_y grows by that / I_yy).
  SteadyPush pitched(0.3, 40.0, 0.0, GaitType::Stand);
  pitched.in.x0.rpy_rad.y() = 0.2;
  CHECK(mpc.solve(pitched.in, out) == LocoStatus::Ok);
  const double expected = dt * 0.28 * 40.0 * std::sin(0.2) / 0.0565;
  DOUBLES_EQUAL(expected, mpc.problem().c[0](7), 1e-9);
  // No push, no moment, whatever the attitude.
  SteadyPush idle(0.0, 0.0, 0.0, GaitType::Stand);
  idle.in.x0.rpy_rad.y() = 0.2;
  CHECK(mpc.solve(idle.in, out) == LocoStatus::Ok);
  DOUBLES_EQUAL(0.0, mpc.problem().c[0](7), 1e-12);
}
