// a1_stand: prints the Unitree A1's standing pose and the joint torques that hold it up.
//
//   a1_stand [stand_height_m]     (default: the model's nominal stand height)
//
// Each foot stands straight below its thigh joint, its sphere touching flat ground, the trunk
// origin stand_height_m above the ground. The feet share the robot's weight equally
// (total mass * g / 4 upward on each). Exit code: 0 when every leg's inverse kinematics
// succeeds and every torque is within the actuator limit, 1 otherwise, 2 on a bad argument.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <Eigen/Core>

#include "firmware/model/a1_params.hpp"
#include "firmware/model/leg_kinematics.hpp"

namespace {

using Eigen::Vector3d;
using namespace locopush::model;

bool parse_height(const char* text, double& height_m) {
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value) || value <= 0.0 || value >= 1.0) {
    return false;
  }
  height_m = value;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  double height_m = a1::kStandHeightNominal_m;
  if (argc > 2 || (argc == 2 && !parse_height(argv[1], height_m))) {
    std::fprintf(stderr, "usage: %s [stand_height_m]   (0 < height < 1, default %.3f)\n", argv[0],
                 a1::kStandHeightNominal_m);
    return 2;
  }

  const double foot_load_N = a1::kTotalMass_kg * kGravity_mps2 / kNumLegs;
  const Vector3d f_grf_N(0.0, 0.0, foot_load_N);

  std::printf(
      "Unitree A1 standing: trunk origin %.3f m above flat ground (spec range %.2f-%.2f m)\n",
      height_m, a1::kStandHeightMin_m, a1::kStandHeightMax_m);
  std::printf("Total mass %.2f kg, g = %.2f m/s^2: %.2f N upward on each foot\n", a1::kTotalMass_kg,
              kGravity_mps2, foot_load_N);
  std::printf("Body frame x forward, y left, z up; foot = centre of the %.3f m foot sphere\n\n",
              a1::kFootRadius_m);

  std::printf("%-4s %-27s %-19s %-26s %-24s\n", "leg", "foot position [m]", "IK status",
              "joint angles [rad]", "joint torques [N m]");
  std::printf("%-4s %8s %8s %8s  %-19s %8s %8s %8s  %7s %7s %7s\n", "", "x", "y", "z", "", "hip",
              "thigh", "calf", "hip", "thigh", "calf");

  bool all_ok = true;
  double peak_torque_Nm = 0.0;
  for (const Leg leg : kAllLegs) {
    const Vector3d foot_m = stand_foot_position_body(leg, height_m);
    Vector3d q_rad = Vector3d::Zero();
    const IkStatus status = inverse_kinematics(leg, foot_m, q_rad);
    std::printf("%-4s %+8.4f %+8.4f %+8.4f  %-19s ", to_string(leg), foot_m.x(), foot_m.y(),
                foot_m.z(), to_string(status));
    if (status != IkStatus::Ok) {
      all_ok = false;
      std::printf("%8s %8s %8s  %7s %7s %7s\n", "-", "-", "-", "-", "-", "-");
      continue;
    }
    const Vector3d tau_Nm = stance_torque_from_grf(leg, q_rad, f_grf_N);
    peak_torque_Nm = std::fmax(peak_torque_Nm, tau_Nm.cwiseAbs().maxCoeff());
    std::printf("%+8.4f %+8.4f %+8.4f  %+7.3f %+7.3f %+7.3f\n", q_rad(0), q_rad(1), q_rad(2),
                tau_Nm(0), tau_Nm(1), tau_Nm(2));
  }

  const bool torques_ok = peak_torque_Nm <= a1::kMaxJointTorque_Nm;
  std::printf("\nPeak joint torque %.3f N m of %.1f N m allowed (%s)\n", peak_torque_Nm,
              a1::kMaxJointTorque_Nm,
              !all_ok ? "legs without IK not counted" : torques_ok ? "within limit" : "OVER LIMIT");
  std::printf(
      "Torque convention: tau = J^T (-f_grf); positive calf torque resists knee folding.\n");
  if (!all_ok) std::printf("Inverse kinematics FAILED for at least one leg.\n");
  return (all_ok && torques_ok) ? 0 : 1;
}
