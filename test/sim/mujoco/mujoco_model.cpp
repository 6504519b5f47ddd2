#include "test/sim/mujoco/mujoco_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace locopush::sim::mj {

const char* const kJointNames[12] = {
    "FR_hip_joint", "FR_thigh_joint", "FR_calf_joint", "FL_hip_joint", "FL_thigh_joint", "FL_calf_joint",
    "RR_hip_joint", "RR_thigh_joint", "RR_calf_joint", "RL_hip_joint", "RL_thigh_joint", "RL_calf_joint"};
const char* const kFootNames[4] = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};

namespace {

std::string quoted(const char* s) { return std::string("'") + s + "'"; }

std::string fmt(const char* f, double a, double b, double c) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), f, a, b, c);
  return buf;
}

// p (world) in the trunk's frame.
void to_trunk(const mjData* d, int trunk, const mjtNum* p_w, double out[3]) {
  const mjtNum* o = d->xpos + 3 * trunk;
  const mjtNum* R = d->xmat + 9 * trunk;  // row-major, body to world
  const double v[3] = {p_w[0] - o[0], p_w[1] - o[1], p_w[2] - o[2]};
  for (int i = 0; i < 3; ++i) out[i] = R[0 + i] * v[0] + R[3 + i] * v[1] + R[6 + i] * v[2];
}

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

}  // namespace

std::vector<std::string> contract_violations(const mjModel* m) {
  std::vector<std::string> bad;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0) {
      bad.push_back("a geom on the world body (a floor?): the plant brings the floor itself");
      break;
    }
  }
  const int trunk = mj_name2id(m, mjOBJ_BODY, kTrunkBody);
  if (trunk < 0) {
    bad.push_back("no body 'trunk'");
  } else if (m->body_parentid[trunk] != 0 || m->body_jntnum[trunk] != 1 ||
             m->jnt_type[m->body_jntadr[trunk]] != mjJNT_FREE) {
    bad.push_back("body 'trunk' is not free-floating (a child of the world with one free joint)");
  }
  int joint[12];
  bool joints_ok = trunk >= 0;
  for (int k = 0; k < 12; ++k) {
    joint[k] = mj_name2id(m, mjOBJ_JOINT, kJointNames[k]);
    if (joint[k] < 0) {
      bad.push_back("no hinge joint " + quoted(kJointNames[k]));
      joints_ok = false;
    } else if (m->jnt_type[joint[k]] != mjJNT_HINGE) {
      bad.push_back("joint " + quoted(kJointNames[k]) + " is not a hinge");
      joints_ok = false;
    } else if (trunk >= 0 && m->body_rootid[m->jnt_bodyid[joint[k]]] != trunk) {
      bad.push_back("joint " + quoted(kJointNames[k]) + " is not on the trunk's legs");
      joints_ok = false;
    }
  }
  int foot[4];
  for (int l = 0; l < 4; ++l) {
    foot[l] = mj_name2id(m, mjOBJ_GEOM, kFootNames[l]);
    if (foot[l] < 0) {
      bad.push_back("no geom " + quoted(kFootNames[l]));
      joints_ok = false;
    } else if (m->geom_type[foot[l]] != mjGEOM_SPHERE) {
      bad.push_back("geom " + quoted(kFootNames[l]) + " is not a sphere");
    }
  }
  const int head = mj_name2id(m, mjOBJ_GEOM, kHeadGeom);
  if (head < 0) {
    bad.push_back("no geom 'head'");
  } else if (trunk >= 0 && m->geom_bodyid[head] != trunk) {
    bad.push_back("geom 'head' is not on the body 'trunk'");
  }
  if (!joints_ok || !bad.empty()) return bad;

  // Geometry and sign convention, at all joint angles zero (trunk at the origin, level).
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m));
  if (!d) {
    bad.push_back("MuJoCo could not allocate its data for the model");
    return bad;
  }
  auto foot_at = [&](int leg, int moved, double angle, double out[3]) {
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i];
    for (int k = 0; k < 12; ++k) d->qpos[m->jnt_qposadr[joint[k]]] = 0.0;
    const int fq = m->jnt_qposadr[m->body_jntadr[trunk]];
    d->qpos[fq + 0] = d->qpos[fq + 1] = d->qpos[fq + 2] = 0.0;
    d->qpos[fq + 3] = 1.0;
    d->qpos[fq + 4] = d->qpos[fq + 5] = d->qpos[fq + 6] = 0.0;
    if (moved >= 0) d->qpos[m->jnt_qposadr[joint[3 * leg + moved]]] = angle;
    mj_kinematics(m, d.get());
    to_trunk(d.get(), trunk, d->geom_xpos + 3 * foot[leg], out);
  };
  constexpr double kProbe = 0.1;  // rad
  for (int l = 0; l < 4; ++l) {
    double f0[3], f[3], hip[3];
    foot_at(l, -1, 0.0, f0);
    to_trunk(d.get(), trunk, d->xanchor + 3 * joint[3 * l], hip);
    const double fore = leg_front_sign(l), side = leg_side_sign(l);
    const std::string leg = std::string(kFootNames[l]).substr(0, 2);
    if (!(hip[0] * fore > 0.0 && hip[1] * side > 0.0)) {
      bad.push_back(quoted(kJointNames[3 * l]) + " sits at " + fmt("(%.3f, %.3f, %.3f)", hip[0], hip[1], hip[2]) +
                    " in the trunk frame: not the " + leg + " quarter");
    }
    if (!(f0[2] < hip[2] - 0.1)) {
      bad.push_back(quoted(kFootNames[l]) + " is not below its hip with all joints at zero");
    }
    foot_at(l, 0, kProbe, f);
    if (!(f[1] - f0[1] > 0.0)) {
      bad.push_back("a positive " + quoted(kJointNames[3 * l]) + " angle does not move the foot toward +y");
    }
    foot_at(l, 1, kProbe, f);
    if (!(f[0] - f0[0] < 0.0)) {
      bad.push_back("a positive " + quoted(kJointNames[3 * l + 1]) + " angle does not move the foot toward -x");
    }
    foot_at(l, 2, kProbe, f);
    if (!(f[0] - f0[0] < 0.0)) {
      bad.push_back("a positive " + quoted(kJointNames[3 * l + 2]) + " angle does not move the foot toward -x");
    }
  }
  return bad;
}

std::string contract_message(const std::string& file, const std::vector<std::string>& problems) {
  std::string s = file + ": breaks the model contract: ";
  for (std::size_t i = 0; i < problems.size(); ++i) s += (i ? "; " : "") + problems[i];
  return s;
}

namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof(b), "%.12g", v);
  return b;
}

std::string friction5(double mu) {
  return num(mu) + " " + num(mu) + " 0.005 0.0001 0.0001";
}

}  // namespace

std::string compose_scene_xml(const SceneSpec& s) {
  const double a = s.box_depth_m, b = s.box_width_m, h = s.box_height_m, m = s.box_mass_kg;
  std::string x;
  x += "<mujoco model=\"locopush_scene\">\n";
  x += "  <include file=\"" + s.robot_include + "\"/>\n";
  x += "  <worldbody>\n";
  // The floor and the box shell: contype 1 / conaffinity 2, so they meet robot geoms of
  // contype 2 (locopush's A1) or 1 (MuJoCo's default) but not each other.
  x += "    <geom name=\"" + std::string(kFloorGeom) +
       "\" type=\"plane\" size=\"0 0 1\" contype=\"1\" conaffinity=\"2\" condim=\"3\" friction=\"" +
       num(s.ground_mu) + " 0.005 0.0001\" rgba=\"0.8 0.8 0.8 1\"/>\n";
  x += "    <body name=\"" + std::string(kBoxBody) + "\" pos=\"0 0 " + num(0.5 * h) + "\">\n";
  if (s.box_upright) {
    x += "      <joint name=\"locopush_box_x\" type=\"slide\" axis=\"1 0 0\" limited=\"false\" damping=\"0\" "
         "armature=\"0\" frictionloss=\"0\"/>\n";
    x += "      <joint name=\"locopush_box_y\" type=\"slide\" axis=\"0 1 0\" limited=\"false\" damping=\"0\" "
         "armature=\"0\" frictionloss=\"0\"/>\n";
    x += "      <joint name=\"locopush_box_z\" type=\"slide\" axis=\"0 0 1\" limited=\"false\" damping=\"0\" "
         "armature=\"0\" frictionloss=\"0\"/>\n";
    x += "      <joint name=\"locopush_box_yaw\" type=\"hinge\" axis=\"0 0 1\" limited=\"false\" damping=\"0\" "
         "armature=\"0\" frictionloss=\"0\"/>\n";
  } else {
    x += "      <freejoint name=\"locopush_box_free\"/>\n";
  }
  x += "      <inertial pos=\"0 0 0\" mass=\"" + num(m) + "\" diaginertia=\"" + num(m * (b * b + h * h) / 12.0) + " " +
       num(m * (a * a + h * h) / 12.0) + " " + num(m * (a * a + b * b) / 12.0) + "\"/>\n";
  x += "      <geom name=\"" + std::string(kBoxShellGeom) + "\" type=\"box\" size=\"" + num(0.5 * a) + " " +
       num(0.5 * b) + " " + num(0.5 * h) +
       "\" contype=\"1\" conaffinity=\"2\" condim=\"3\" friction=\"0.1 0.005 0.0001\" rgba=\"0.6 0.4 0.2 1\"/>\n";
  const int n = s.box_ellipsoid ? 1 : s.pads_per_side;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double px = (-0.5 + (i + 0.5) / n) * a, py = (-0.5 + (j + 0.5) / n) * b;
      x += "      <geom name=\"" + std::string(kBoxPadPrefix) + std::to_string(i * n + j) +
           "\" type=\"sphere\" size=\"" + num(s.pad_radius_m) + "\" pos=\"" + num(px) + " " + num(py) + " " +
           num(-0.5 * h + s.pad_radius_m) + "\" contype=\"0\" conaffinity=\"0\" rgba=\"0.3 0.2 0.1 1\"/>\n";
    }
  }
  const bool edges = !s.box_ellipsoid && s.edge_gap_m >= 0.0;
  if (edges) {
    const double half_t = 0.005;  // the footprint's own half-thickness: any, it only meets the floor
    x += "      <geom name=\"" + std::string(kBoxEdgesGeom) + "\" type=\"box\" size=\"" + num(0.5 * a) + " " +
         num(0.5 * b) + " " + num(half_t) + "\" pos=\"0 0 " + num(-0.5 * h + s.edge_gap_m + half_t) +
         "\" contype=\"0\" conaffinity=\"0\" rgba=\"0.3 0.2 0.1 0\"/>\n";
  }
  x += "    </body>\n";
  for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
    const Obstacle& o = s.obstacles[k];
    x += "    <geom name=\"locopush_obstacle_" + std::to_string(k) + "\" type=\"box\" pos=\"" + num(o.cx_m) + " " +
         num(o.cy_m) + " 0.2\" size=\"" + num(std::max(o.half_x_m, 1e-4)) + " " + num(std::max(o.half_y_m, 1e-4)) +
         " 0.2\" contype=\"0\" conaffinity=\"0\" rgba=\"0.8 0.1 0.1 0.3\"/>\n";
  }
  x += "  </worldbody>\n";
  x += "  <contact>\n";
  auto pair = [&x](const std::string& g1, const std::string& g2, double mu, double tc) {
    x += "    <pair geom1=\"" + g1 + "\" geom2=\"" + g2 + "\" condim=\"3\" friction=\"" + friction5(mu) +
         "\" solref=\"" + num(tc) + " 1\"/>\n";
  };
  for (const char* f : kFootNames) {
    pair(f, kFloorGeom, s.ground_mu, s.foot_timeconst_s);
    pair(f, kBoxShellGeom, s.foot_box_mu, s.foot_timeconst_s);
  }
  pair(kHeadGeom, kBoxShellGeom, s.head_mu, s.head_timeconst_s);
  if (s.box_ellipsoid) {
    x += "    <pair geom1=\"" + std::string(kBoxPadPrefix) + "0\" geom2=\"" + kFloorGeom + "\" condim=\"4\" friction=\"" +
         num(s.box_mu) + " " + num(s.box_mu) + " " + num(s.box_mu * s.torsion_arm_m) + " 0.0001 0.0001\" solref=\"" +
         num(s.box_timeconst_s) + " 1\"/>\n";
  } else {
    for (int k = 0; k < n * n; ++k) pair(kBoxPadPrefix + std::to_string(k), kFloorGeom, s.box_mu, s.box_timeconst_s);
    if (edges) pair(kBoxEdgesGeom, kFloorGeom, s.box_mu, s.box_timeconst_s);
  }
  x += "  </contact>\n";
  x += "</mujoco>\n";
  return x;
}

}  // namespace locopush::sim::mj
