// The MuJoCo plant on its own (no firmware): the model file and its contract, kinematics
// against the SRBD plant's own leg kinematics, the motor law, standing, sensors and their
// timing, faults, determinism, the heap; and the two plants against each other and against
// analytic values on the same open-loop inputs (free fall, the box's friction).
#include "test/sim/mujoco/mujoco_plant.hpp"

#include "alloc_counter.hpp"
#include "firmware/model/leg_kinematics.hpp"
#include "test/sim/mujoco/mujoco_model.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace locopush;
using namespace locopush::sim;

namespace {

constexpr double kG = 9.81;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A copy of the project's A1 model with one text replacement, in a temporary directory.
std::string model_variant(const std::string& name, const std::string& from, const std::string& to) {
  std::string text = read_file(default_a1_model_file());
  const std::size_t at = text.find(from);
  CHECK_TRUE_TEXT(at != std::string::npos, from.c_str());
  text.replace(at, from.size(), to);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("locopush_mujoco_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / name).string();
  std::ofstream(file) << text;
  return file;
}

std::string refusal(const std::string& model_file) {
  MujocoSettings s;
  s.model_file = model_file;
  try {
    MujocoPlant p(PlantConfig{}, s);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

hal::MotorCommands limp() { return hal::MotorCommands{}; }

}  // namespace

// ---- the model file and its contract ---------------------------------------------------------

TEST_GROUP(MujocoModel){};

TEST(MujocoModel, TheProjectsA1MeetsTheContractWithTheUrdfMasses) {
  char err[1024] = "";
  mjModel* m = mj_loadXML(default_a1_model_file().c_str(), nullptr, err, sizeof(err));
  CHECK_TRUE_TEXT(m != nullptr, err);
  CHECK_TRUE(mj::contract_violations(m).empty());
  mj_deleteModel(m);
  MujocoPlant p(PlantConfig{}, MujocoSettings{});
  // unitree_ros a1.urdf: trunk 6.0 + 4 x (hip 0.696 + thigh 1.013 + calf 0.166 + foot 0.06).
  DOUBLES_EQUAL(13.74, p.stats().robot_mass_kg, 1e-9);
}

TEST(MujocoModel, TheSrbdLumpsVariantMeetsTheContractAndWeighsTwelveKilograms) {
  MujocoSettings s;
  s.model_file = std::filesystem::path(default_a1_model_file()).replace_filename("a1_srbd_lumps.xml").string();
  MujocoPlant p(PlantConfig{}, s);
  DOUBLES_EQUAL(12.0, p.stats().robot_mass_kg, 1e-9);
}

TEST(MujocoModel, AFileMissingAJointIsRefusedWithItsNameOnOneLine) {
  const std::string why = refusal(model_variant("no_joint.xml", "name=\"RL_calf_joint\"", "name=\"RL_knee\""));
  CHECK_TRUE_TEXT(contains(why, "no hinge joint 'RL_calf_joint'"), why.c_str());
  CHECK_TRUE_TEXT(contains(why, "no_joint.xml: breaks the model contract"), why.c_str());
  CHECK_FALSE(contains(why, "\n"));
  CHECK_FALSE(contains(why, "FR_calf_joint"));  // only what is missing
}

TEST(MujocoModel, MissingHeadFootOrFreeTrunkAreEachNamed) {
  std::string why = refusal(model_variant("no_head.xml", "name=\"head\"", "name=\"nose\""));
  CHECK_TRUE_TEXT(contains(why, "no geom 'head'"), why.c_str());
  why = refusal(model_variant("no_foot.xml", "name=\"FL_foot\" class", "name=\"FL_toe\" class"));
  CHECK_TRUE_TEXT(contains(why, "no geom 'FL_foot'"), why.c_str());
  why = refusal(model_variant("fixed_trunk.xml", "<freejoint name=\"trunk_free\"/>", ""));
  CHECK_TRUE_TEXT(contains(why, "body 'trunk' is not free-floating"), why.c_str());
  why = refusal(model_variant("floor.xml", "<worldbody>", "<worldbody><geom name=\"floor\" type=\"plane\" size=\"1 1 1\"/>"));
  CHECK_TRUE_TEXT(contains(why, "on the world body"), why.c_str());
}

TEST(MujocoModel, AJointTurningTheWrongWayIsRefused) {
  // The FR thigh about -y: a positive angle would swing the foot forward.
  const std::string file = model_variant(
      "wrong_sign.xml", "<joint name=\"FR_thigh_joint\" class=\"thigh\"/>",
      "<joint name=\"FR_thigh_joint\" class=\"thigh\" axis=\"0 -1 0\"/>");
  const std::string why = refusal(file);
  CHECK_TRUE_TEXT(contains(why, "'FR_thigh_joint' angle does not move the foot toward -x"), why.c_str());
  CHECK_FALSE(contains(why, "FL_thigh_joint"));
}

TEST(MujocoModel, AFileThatDoesNotLoadIsRefusedWithMujocosReason) {
  const std::string why = refusal(model_variant("broken.xml", "</mujoco>", ""));
  CHECK_TRUE_TEXT(contains(why, "broken.xml: MuJoCo cannot load it"), why.c_str());
  CHECK_FALSE(contains(why, "\n"));
  CHECK_TRUE(contains(refusal("/nonexistent/a1.xml"), "cannot open the file"));
}

TEST(MujocoModel, ActuatorsInTheFileAreDisabled) {
  // A position servo pulling every hip to +0.5 rad: with it disabled the robot stands exactly
  // as without it.
  std::string actuators = "<actuator>";
  for (const char* leg : {"FR", "FL", "RR", "RL"}) {
    actuators += std::string("<position joint=\"") + leg + "_hip_joint\" kp=\"200\"/>";
  }
  actuators += "</actuator></mujoco>";
  MujocoSettings with;
  with.model_file = model_variant("actuated.xml", "</mujoco>", actuators);
  MujocoPlant a(PlantConfig{}, with), b(PlantConfig{}, MujocoSettings{});
  for (MujocoPlant* p : {&a, &b}) {
    for (int k = 0; k < 200; ++k) p->step();
  }
  for (int j = 0; j < hal::kNumJoints; ++j) DOUBLES_EQUAL(b.truth().q_rad[j], a.truth().q_rad[j], 1e-12);
}

TEST(MujocoModel, TheSceneIncludesTheRobotFileAndPairsTheHeadWithTheBoxAtTheHeadsFriction) {
  PlantConfig c;
  c.head.mu = 0.1;
  c.box.mu = 0.37;
  MujocoPlant p(c, MujocoSettings{});
  const std::string& x = p.scene_xml();
  CHECK_TRUE(contains(x, "<include file=\"a1.xml\"/>"));
  CHECK_TRUE(contains(x, "<pair geom1=\"head\" geom2=\"locopush_box_shell\" condim=\"3\" friction=\"0.1 0.1"));
  CHECK_TRUE(contains(x, "geom2=\"locopush_floor\" condim=\"3\" friction=\"0.37 0.37"));
}

// ---- kinematics: MuJoCo's model of the file against the SRBD plant's own leg kinematics -------

TEST_GROUP(MujocoKinematics){};

TEST(MujocoKinematics, FootPositionsForTheSameJointAnglesAgreeWithThePlantsLegKinematics) {
  MujocoPlant p(PlantConfig{}, MujocoSettings{});
  const LegGeometry g;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> hip(-0.8, 0.8), thigh(-1.0, 4.1), calf(-2.69, -0.92);
  for (int i = 0; i < 50; ++i) {
    for (int leg = 0; leg < kLegs; ++leg) {
      const Eigen::Vector3d q(hip(rng), thigh(rng), calf(rng));
      const Eigen::Vector3d mj = p.foot_position_body(leg, q);
      const Eigen::Vector3d own = sim::foot_position_body(g, leg, q);
      CHECK_TRUE((mj - own).norm() < 1e-9);
    }
  }
}

// The firmware's gravity torques of a leg's links (its force balance takes them off the motors'
// torques) against MuJoCo's, which computes them from the same masses in its own way: for a
// robot at rest, qfrc_bias is minus the generalised gravity. Random joint angles and a trunk
// tilted up to 0.5 rad about each axis, so that gravity has a component along every joint axis.
TEST(MujocoKinematics, TheLegsGravityTorquesAgreeWithMujocosAtAnyPoseAndTilt) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(default_a1_model_file().c_str(), nullptr, error, sizeof error);
  CHECK_TRUE_TEXT(m != nullptr, error);
  mjData* d = mj_makeData(m);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> hip(-0.8, 0.8), thigh(-1.0, 4.1), calf(-2.69, -0.92), tilt(-0.5, 0.5);
  const int trunk_joint = mj_name2id(m, mjOBJ_JOINT, "trunk_free");
  CHECK_TRUE(trunk_joint >= 0);
  double largest = 0.0;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Quaterniond orientation = Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                                           Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()) *
                                           Eigen::AngleAxisd(3.0 * tilt(rng), Eigen::Vector3d::UnitZ());
    mjtNum* qt = d->qpos + m->jnt_qposadr[trunk_joint];
    qt[0] = 0.0, qt[1] = 0.0, qt[2] = 1.0;
    qt[3] = orientation.w(), qt[4] = orientation.x(), qt[5] = orientation.y(), qt[6] = orientation.z();
    Eigen::Vector3d q[kLegs];
    for (int leg = 0; leg < kLegs; ++leg) {
      q[leg] = Eigen::Vector3d(hip(rng), thigh(rng), calf(rng));
      for (int j = 0; j < 3; ++j) d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, mj::kJointNames[3 * leg + j])]] = q[leg](j);
    }
    mju_zero(d->qvel, m->nv);
    mj_forward(m, d);
    const Eigen::Vector3d g_body =
        orientation.toRotationMatrix().transpose() * Eigen::Vector3d(0.0, 0.0, m->opt.gravity[2]);
    for (int leg = 0; leg < kLegs; ++leg) {
      const Eigen::Vector3d own = model::leg_gravity_torque(static_cast<model::Leg>(leg), q[leg], g_body);
      for (int j = 0; j < 3; ++j) {
        const double theirs = -d->qfrc_bias[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, mj::kJointNames[3 * leg + j])]];
        largest = std::max(largest, std::abs(theirs));
        DOUBLES_EQUAL(theirs, own(j), 1e-9);
      }
    }
  }
  CHECK_TRUE(largest > 1.0);  // the poses load the joints: a thigh holds more than 1 N m
  mj_deleteData(d);
  mj_deleteModel(m);
}

// The firmware's joint-space inertia of a leg (links and rotors; model::leg_motion's momentum
// of a unit rate of each joint) against MuJoCo's: the leg's block of the full mass matrix,
// for random joint angles.
TEST(MujocoKinematics, TheLegsInertiaAgreesWithMujocosMassMatrix) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(default_a1_model_file().c_str(), nullptr, error, sizeof error);
  CHECK_TRUE_TEXT(m != nullptr, error);
  mjData* d = mj_makeData(m);
  std::vector<mjtNum> full(static_cast<std::size_t>(m->nv) * m->nv);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> hip(-0.8, 0.8), thigh(-1.0, 4.1), calf(-2.69, -0.92);
  double largest = 0.0;
  for (int i = 0; i < 20; ++i) {
    Eigen::Vector3d q[kLegs];
    for (int leg = 0; leg < kLegs; ++leg) {
      q[leg] = Eigen::Vector3d(hip(rng), thigh(rng), calf(rng));
      for (int j = 0; j < 3; ++j) d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, mj::kJointNames[3 * leg + j])]] = q[leg](j);
    }
    mj_forward(m, d);
    mj_fullM(m, full.data(), d->qM);
    for (int leg = 0; leg < kLegs; ++leg) {
      const model::Leg l = static_cast<model::Leg>(leg);
      Eigen::Matrix3d own;  // column b: the momentum of a unit rate of joint b
      for (int b = 0; b < 3; ++b) own.col(b) = model::leg_motion(l, model::leg_links(l, q[leg]), Eigen::Vector3d::Unit(b)).momentum;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          const int da = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, mj::kJointNames[3 * leg + a])];
          const int db = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, mj::kJointNames[3 * leg + b])];
          const double theirs = full[static_cast<std::size_t>(da) * m->nv + db];
          largest = std::max(largest, std::abs(theirs));
          DOUBLES_EQUAL(theirs, own(a, b), 1e-9);
        }
      }
    }
  }
  CHECK_TRUE(largest > 0.02);
  mj_deleteData(d);
  mj_deleteModel(m);
}

// ---- the motors ---------------------------------------------------------------------------------

TEST_GROUP(MujocoMotors) {
  std::unique_ptr<MujocoPlant> plant;
  void setup() override { plant = std::make_unique<MujocoPlant>(PlantConfig{}, MujocoSettings{}); }
};

TEST(MujocoMotors, EachStepAppliesTheMitLawOfTheLatestCommandClampedAt33Nm) {
  hal::MotorCommands c = plant->stand_hold_commands(40.0, 2.0);
  c.joint[1].tau_ff = 1.5;     // FR thigh
  c.joint[2].dq = 0.7;         // FR calf
  c.joint[4].q += 5.0;         // FL thigh: far off, saturates
  c.joint[7].q -= 5.0;         // RR thigh: saturates the other way
  plant->set_motor_commands(c);
  for (int k = 0; k < 5; ++k) {
    double q[hal::kNumJoints], dq[hal::kNumJoints];
    for (int j = 0; j < hal::kNumJoints; ++j) {
      q[j] = plant->truth().q_rad[j];
      dq[j] = plant->truth().dq_radps[j];
    }
    const std::uint32_t saturated = plant->truth().torque_saturations;
    plant->step();
    for (int j = 0; j < hal::kNumJoints; ++j) {
      const hal::JointCommand& cj = c.joint[j];
      const double law = cj.kp * (cj.q - q[j]) + cj.kd * (cj.dq - dq[j]) + cj.tau_ff;
      DOUBLES_EQUAL(std::fmax(-33.5, std::fmin(33.5, law)), plant->truth().tau_Nm[j], 1e-12);
    }
    DOUBLES_EQUAL(33.5, plant->truth().tau_Nm[4], 0.0);
    DOUBLES_EQUAL(-33.5, plant->truth().tau_Nm[7], 0.0);
    UNSIGNED_LONGS_EQUAL(saturated + 2, plant->truth().torque_saturations);
  }
}

TEST(MujocoMotors, ANonFiniteCommandGoesLimpAndIsCounted) {
  hal::MotorCommands c = plant->stand_hold_commands(40.0, 2.0);
  c.joint[3].kp = std::nan("");
  c.joint[3].tau_ff = 2.0;
  c.joint[1].tau_ff = 2.0;
  plant->set_motor_commands(c);
  plant->step();
  UNSIGNED_LONGS_EQUAL(1, plant->truth().rejected_commands);
  DOUBLES_EQUAL(0.0, plant->truth().tau_Nm[3], 0.0);  // limp: not even its feed-forward
  DOUBLES_EQUAL(2.0, plant->truth().tau_Nm[1], 1e-12);
}

// ---- standing, sensors -----------------------------------------------------------------------------

TEST_GROUP(MujocoStanding) {
  std::unique_ptr<MujocoPlant> plant;
  void setup() override { plant = std::make_unique<MujocoPlant>(PlantConfig{}, MujocoSettings{}); }
};

TEST(MujocoStanding, JointPdHoldsTheStandHeightWithinTwoCentimetres) {
  // reset() holds the stand pose at kp 70, kd 3 (as the SRBD plant). The 13.74 kg robot sags
  // on that PD by about 1.3 cm and then stays.
  plant->run_until(2000000);
  const PlantTruth& t = plant->truth();
  DOUBLES_EQUAL(0.30, t.trunk.position_w.z(), 0.02);
  CHECK_TRUE(t.trunk.position_w.z() < 0.299);  // it does carry the weight on the PD
  CHECK_FALSE(t.fell);
  CHECK_TRUE(t.trunk.orientation.toRotationMatrix()(2, 2) > std::cos(0.02));
  double fz = 0.0;
  for (const FootTruth& f : t.feet) {
    CHECK(f.mode == FootMode::Stick);
    fz += f.force_w.z();
  }
  DOUBLES_EQUAL(plant->stats().robot_mass_kg * kG, fz, 0.01 * plant->stats().robot_mass_kg * kG);
  // At rest the accelerometer reads +g along body z, the gyro nothing.
  hal::ImuSample s;
  CHECK_TRUE(plant->imu(s));
  DOUBLES_EQUAL(kG, s.accel[2], 0.05);
  DOUBLES_EQUAL(0.0, s.gyro[0], 1e-3);
  CHECK_EQUAL(0u, plant->stats().warnings);
}

TEST(MujocoStanding, JointsAndImuReportEveryMillisecondStampedAtTheSampleTime) {
  hal::MotorStates js;
  hal::ImuSample imu;
  CHECK_TRUE(plant->joint_states(js));  // the samples of t = 0
  CHECK_TRUE(plant->imu(imu));
  CHECK_FALSE(plant->joint_states(js));
  plant->step();  // 0.5 ms: nothing new
  CHECK_FALSE(plant->joint_states(js));
  CHECK_FALSE(plant->imu(imu));
  plant->step();  // 1 ms
  CHECK_TRUE(plant->joint_states(js));
  CHECK_TRUE(plant->imu(imu));
  LONGS_EQUAL(1000, js.joint[5].stamp_us);
  LONGS_EQUAL(1000, imu.stamp_us);
  DOUBLES_EQUAL(plant->truth().q_rad[5], js.joint[5].q, 0.0);
  DOUBLES_EQUAL(plant->truth().trunk.orientation.w(), imu.quat_wxyz[0], 0.0);
}

TEST(MujocoStanding, TheAccelerometerReadsTheMeanAccelerationSinceItsPreviousSample) {
  // A push on the trunk that acts in the first half of every millisecond only: an
  // accelerometer that took the last 0.5 ms step alone would never see it (the plant's IMU
  // did that until December 2026, and the force balance read every touch-down's impulse
  // at random). Summed over the samples, the specific force rotated to the world, less
  // gravity, times the 1 ms period is the trunk's velocity change.
  plant->run_until(500000);
  hal::ImuSample s;
  plant->imu(s);
  const Eigen::Vector3d v0 = plant->truth().trunk.velocity_w;
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();
  int samples = 0;
  for (int k = 0; k < 200; ++k) {  // 100 ms
    plant->set_trunk_external_wrench(k % 2 == 0 ? Eigen::Vector3d(40.0, 0.0, 0.0) : Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d::Zero());
    plant->step();
    if (!plant->imu(s)) continue;
    const Eigen::Quaterniond q(s.quat_wxyz[0], s.quat_wxyz[1], s.quat_wxyz[2], s.quat_wxyz[3]);
    integral += (q * Eigen::Vector3d(s.accel[0], s.accel[1], s.accel[2]) - Eigen::Vector3d(0.0, 0.0, kG)) * 1e-3;
    ++samples;
  }
  LONGS_EQUAL(100, samples);
  const Eigen::Vector3d dv = plant->truth().trunk.velocity_w - v0;
  CHECK_TRUE(dv.x() > 0.05);  // the push moved the trunk (40 N for 50 ms on 13.74 kg: 0.15 m/s at most)
  for (int i = 0; i < 3; ++i) DOUBLES_EQUAL(dv(i), integral(i), 1e-9);
}

TEST(MujocoStanding, MocapArrivesAt100HzWithExactlyTheConfiguredLatency) {
  PlantConfig c;
  c.mocap.latency_us = 15000;
  MujocoPlant p(c, MujocoSettings{});
  p.set_trunk_external_wrench(Eigen::Vector3d(20.0, 0.0, 0.0), Eigen::Vector3d::Zero());  // it moves
  double x_at_20ms = 0.0;
  hal::MocapPose poses[8];
  int seen = 0;
  while (p.now_us() < 60000) {
    p.step();
    if (p.now_us() == 20000) x_at_20ms = p.truth().trunk.position_w.x();
    const int n = p.mocap(poses, 8);
    for (int i = 0; i < n; ++i) {
      LONGS_EQUAL(poses[i].sample_time_us + 15000, p.now_us());  // handed out when it arrives
      CHECK_EQUAL(0, poses[i].sample_time_us % 10000);
      if (poses[i].sample_time_us == 20000 && poses[i].body == hal::MocapBody::Robot) {
        DOUBLES_EQUAL(x_at_20ms, poses[i].position[0], 0.0);
      }
      ++seen;
    }
  }
  LONGS_EQUAL(2 * 5, seen);  // samples of 0, 10, 20, 30, 40 ms have arrived by 60 ms (55 ms)
}

TEST(MujocoStanding, TheSensorFaultsOfTheSrbdPlantWorkHereToo) {
  PlantConfig c;
  c.imu.nan_at_us = 3000;
  c.imu.stall_from_us = 10000;
  c.imu.stall_until_us = 15000;
  c.mocap.blackout_from_us = 20000;
  c.mocap.blackout_until_us = 40000;
  MujocoPlant p(c, MujocoSettings{});
  int nans = 0, imu_samples = 0, poses = 0;
  hal::ImuSample s;
  hal::MocapPose mp[8];
  while (p.now_us() < 60000) {
    p.step();
    if (p.imu(s)) {
      ++imu_samples;
      if (std::isnan(s.gyro[0])) ++nans;
    }
    poses += p.mocap(mp, 8);
  }
  LONGS_EQUAL(1, nans);
  LONGS_EQUAL(61 - 5, imu_samples);  // stamped 0..60 ms, less the stall's 10..14 ms
  UNSIGNED_LONGS_EQUAL(5, p.truth().imu_samples_stalled);
  UNSIGNED_LONGS_EQUAL(4, p.truth().mocap_samples_lost);  // 20 and 30 ms, both bodies
  LONGS_EQUAL(2 * 4, poses);                              // taken at 0, 10, 40, 50 ms
}

TEST(MujocoStanding, TheSameSettingsGiveTheSameRunBitForBit) {
  PlantConfig c;
  c.imu.gyro_noise_std_radps = 0.01;
  c.mocap.position_noise_std_m = 0.001;
  MujocoPlant a(c, MujocoSettings{}), b(c, MujocoSettings{});
  hal::MotorCommands cmd = a.stand_hold_commands(50.0, 1.0);
  cmd.joint[1].tau_ff = 3.0;
  for (MujocoPlant* p : {&a, &b}) {
    p->set_motor_commands(cmd);
    p->run_until(300000);
  }
  CHECK_TRUE(a.truth().trunk.position_w == b.truth().trunk.position_w);
  for (int j = 0; j < hal::kNumJoints; ++j) DOUBLES_EQUAL(a.truth().q_rad[j], b.truth().q_rad[j], 0.0);
  hal::ImuSample sa, sb;
  a.imu(sa);
  b.imu(sb);
  DOUBLES_EQUAL(sa.gyro[1], sb.gyro[1], 0.0);
}

TEST(MujocoStanding, SteppingAllocatesNothing) {
  PlantConfig c;
  c.obstacles.push_back(Obstacle{3.0, 0.0, 0.2, 0.2});
  MujocoPlant p(c, MujocoSettings{});
  const hal::MotorCommands hold = p.stand_hold_commands(70.0, 3.0);
  hal::MotorStates js;
  hal::ImuSample imu;
  hal::MocapPose poses[8];
  testing::HeapCounts counts;
  {
    testing::HeapWindow window;
    for (int i = 0; i < 2000; ++i) {
      if (i % 2 == 0) p.set_motor_commands(hold);
      p.step();
      p.joint_states(js);
      p.imu(imu);
      p.mocap(poses, 8);
    }
    counts = window.counts();
  }
  CHECK_TRUE(testing::heap_counter_is_live());
  UNSIGNED_LONGS_EQUAL(0, counts.allocations());
}

TEST(MujocoStanding, TheHeadPushedIntoTheBoxTouchesItsRearFaceAndMovesIt) {
  MujocoPlant p(PlantConfig{}, MujocoSettings{});  // head touching the box (gap 0)
  const double box_x0 = p.truth().box.x_m;
  p.set_trunk_external_wrench(Eigen::Vector3d(70.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  bool touched = false;
  double most = 0.0;
  while (p.now_us() < 500000) {
    p.step();
    const HeadContactTruth& h = p.truth().head;
    if (h.active) {
      touched = true;
      CHECK(h.face == BoxFace::Rear);
      CHECK_TRUE(std::abs(h.d_m) < 0.01);
      CHECK_TRUE(h.force_on_robot_w.x() < 0.0);  // the box pushes back on the head
      most = std::max(most, h.normal_force_N);
    }
  }
  CHECK_TRUE(touched);
  CHECK_TRUE(most > 0.5 * 0.5 * 5.0 * kG);
  CHECK_TRUE(p.truth().box.x_m > box_x0 + 0.002);
}

// ---- both plants on the same open-loop inputs, and analytic values --------------------------------

TEST_GROUP(PlantsAgree){};

TEST(PlantsAgree, ALimpRobotFallsFreelyAtGOnBothPlantsAndItsImuReadsNothing) {
  PlantConfig c;
  c.initial.box_gap_m = 1.0;
  Plant srbd(c);
  MujocoPlant mj(c, MujocoSettings{});
  TrunkState lifted;
  lifted.position_w = Eigen::Vector3d(0.0, 0.0, 1.5);
  srbd.set_trunk_state(lifted);
  mj.set_trunk_state(lifted);
  srbd.set_motor_commands(limp());
  mj.set_motor_commands(limp());
  srbd.run_until(300000);
  mj.run_until(300000);
  const double expect = 1.5 - 0.5 * kG * 0.3 * 0.3;
  DOUBLES_EQUAL(expect, srbd.truth().trunk.position_w.z(), 2e-3);
  DOUBLES_EQUAL(expect, mj.truth().trunk.position_w.z(), 2e-3);
  hal::ImuSample a, b;
  CHECK_TRUE(srbd.imu(a));
  CHECK_TRUE(mj.imu(b));
  for (int i = 0; i < 3; ++i) {
    DOUBLES_EQUAL(0.0, a.accel[i], 1e-6);
    DOUBLES_EQUAL(0.0, b.accel[i], 0.05);  // the limp legs swing a little (joint friction)
  }
}

namespace {

// The box pushed through its centre by F from rest for 0.5 s (after it settled): its speed
// gain over the last 0.3 s / 0.3 s.
template <class P>
double box_acceleration(P& p, double force_N) {
  p.run_until(p.now_us() + 100000);
  p.set_box_external_wrench(Eigen::Vector2d(force_N, 0.0), 0.0);
  p.run_until(p.now_us() + 200000);
  const double v1 = p.truth().box.vx_mps;
  p.run_until(p.now_us() + 300000);
  return (p.truth().box.vx_mps - v1) / 0.3;
}

}  // namespace

TEST(PlantsAgree, ABoxPushedAboveMuMgAcceleratesAtTheCoulombRateOnBothPlants) {
  for (double mu : {0.5, 0.2}) {
    PlantConfig c;
    c.initial.box_gap_m = 1.0;  // the robot stays clear of the box
    c.box.mu = mu;
    const double m = c.box.mass_kg, F = 1.3 * mu * m * kG, expect = (F - mu * m * kG) / m;
    Plant srbd(c);
    MujocoPlant mj(c, MujocoSettings{});
    DOUBLES_EQUAL(expect, box_acceleration(srbd, F), 0.01 * expect);
    DOUBLES_EQUAL(expect, box_acceleration(mj, F), 0.10 * expect);
  }
}

TEST(PlantsAgree, ABoxPushedBelowMuMgStaysOnBothPlants) {
  PlantConfig c;
  c.initial.box_gap_m = 1.0;
  const double F = 0.8 * c.box.mu * c.box.mass_kg * kG;
  Plant srbd(c);
  MujocoPlant mj(c, MujocoSettings{});
  for (PlantInterface* p : {static_cast<PlantInterface*>(&srbd), static_cast<PlantInterface*>(&mj)}) {
    const double x0 = p->truth().box.x_m;
    p->set_box_external_wrench(Eigen::Vector2d(F, 0.0), 0.0);
    p->run_until(1000000);
    CHECK_TRUE(std::abs(p->truth().box.x_m - x0) < 1e-3);
  }
}

TEST(PlantsAgree, ASlidingBoxStopsAfterVSquaredOverTwoMuGOnBothPlants) {
  PlantConfig c;
  c.initial.box_gap_m = 1.0;
  const double v0 = 0.4, expect = v0 * v0 / (2.0 * c.box.mu * kG);  // 1.6 cm
  Plant srbd(c);
  MujocoPlant mj(c, MujocoSettings{});
  BoxState b = srbd.truth().box;
  b.vx_mps = v0;
  b.sticking = false;
  srbd.set_box_state(b);
  mj.set_box_state(b);
  srbd.run_until(500000);
  mj.run_until(500000);
  DOUBLES_EQUAL(expect, srbd.truth().box.x_m - b.x_m, 0.02 * expect);
  DOUBLES_EQUAL(expect, mj.truth().box.x_m - b.x_m, 0.10 * expect);
  CHECK_TRUE(std::abs(mj.truth().box.vx_mps) < 1e-3);
}

namespace {

// The standing box (friction high enough that it cannot slide) pushed horizontally at the
// height z, the force ramped up over 1 s and held for 0.5 s: its largest tilt.
double tilt_when_pushed_at(double force_N, double z_m, const MujocoSettings& s) {
  PlantConfig c;
  c.initial.box_gap_m = 1.0;
  c.box.mu = 1.0;
  MujocoPlant mj(c, s);
  mj.run_until(100000);
  mj.set_box_push_height(z_m);
  double tilt = 0.0;
  for (int ms = 0; ms < 1500; ++ms) {  // ramped over 1 s (no impact), then held
    mj.set_box_external_wrench(Eigen::Vector2d(force_N * std::min(1.0, ms / 1000.0), 0.0), 0.0);
    mj.run_until(mj.now_us() + 1000);
    tilt = std::max(tilt, mj.stats().box_tilt_rad);
  }
  return tilt;
}

}  // namespace

TEST(PlantsAgree, ABoxPushedAtHeightTipsAboutItsFrontEdgeAtMgaOverTwoZ) {
  // A rigid box of depth a pushed at height z turns about its front edge once F z exceeds
  // m g a / 2 (the SRBD plant has no tipping; this is the analytic value). 10 % either side.
  const PlantConfig c;
  const double z = 0.35, f_tip = c.box.mass_kg * kG * c.box.depth_a_m / (2.0 * z);
  const MujocoSettings with_edges;
  CHECK_TRUE(tilt_when_pushed_at(0.9 * f_tip, z, with_edges) < 0.03);
  CHECK_TRUE(tilt_when_pushed_at(1.1 * f_tip, z, with_edges) > 0.3);
  // On its pads alone the box turns about the outer pad row, at 3/4 of the half depth: it
  // tips at 0.75 f_tip, which is why the edges are there.
  MujocoSettings pads_only;
  pads_only.box_edge_gap_m = -1.0;
  CHECK_TRUE(tilt_when_pushed_at(0.9 * f_tip, z, pads_only) > 0.3);
}

TEST(PlantsAgree, TheEllipsoidBoxTurnsAsTheSrbdBoxWhileSliding) {
  // The box_ellipsoid setting (one contact with torsional friction mu c) against the SRBD
  // plant's box: sliding at 0.3 m/s held by F = mu m g, a yaw torque of 0.4 N m.
  PlantConfig c;
  c.initial.box_gap_m = 1.0;
  MujocoSettings s;
  s.box_ellipsoid = true;
  Plant srbd(c);
  MujocoPlant mj(c, s);
  BoxState b = srbd.truth().box;
  b.vx_mps = 0.3;
  b.sticking = false;
  for (PlantInterface* p : {static_cast<PlantInterface*>(&srbd), static_cast<PlantInterface*>(&mj)}) {
    p->set_box_external_wrench(Eigen::Vector2d(c.box.mu * c.box.mass_kg * kG, 0.0), 0.4);
  }
  srbd.set_box_state(b);
  mj.set_box_state(b);
  srbd.run_until(600000);
  mj.run_until(600000);
  DOUBLES_EQUAL(srbd.truth().box.yaw_rate_radps, mj.truth().box.yaw_rate_radps,
                0.1 * srbd.truth().box.yaw_rate_radps);
}

TEST(PlantsAgree, AStandingRobotHoldsBelowItsFootFrictionAndSlidesAbove) {
  PlantConfig c;
  c.initial.box_gap_m = 1.0;
  c.ground.mu = 0.2;  // low, so that the push slides the feet before it tips the robot
  for (double share : {0.5, 1.5}) {
    MujocoPlant p(c, MujocoSettings{});
    p.run_until(300000);
    const double x0 = p.truth().trunk.position_w.x();
    const double F = share * c.ground.mu * p.stats().robot_mass_kg * kG;
    p.set_trunk_external_wrench(Eigen::Vector3d(0.0, F, 0.0), Eigen::Vector3d::Zero());
    std::uint32_t slipping = 0;
    const double y0 = p.truth().trunk.position_w.y();
    while (p.now_us() < 800000) {
      p.step();
      for (const FootTruth& f : p.truth().feet) slipping += f.mode == FootMode::Slip ? 1u : 0u;
    }
    const double moved = std::hypot(p.truth().trunk.position_w.x() - x0, p.truth().trunk.position_w.y() - y0);
    double slid = 0.0;
    for (const FootTruth& f : p.truth().feet) slid += f.slip_distance_m;
    if (share < 1.0) {
      // The legs' PD gives a little; the feet hold, bar a few millimetres of partial slip of the
      // unloaded feet (the push moves load from one side to the other).
      CHECK_TRUE(moved < 0.01);
      CHECK_TRUE(slid < 0.01);
    } else {
      CHECK_TRUE(moved > 0.05);
      CHECK_TRUE(slipping > 1000);
      CHECK_TRUE(slid > 0.1);
    }
    CHECK_FALSE(p.truth().fell);
  }
}
