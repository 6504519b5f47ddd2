// plant_bench [simulated_seconds]: the plant's real-time factor on this machine, standing on
// joint PD (four stance legs, the box in front of the head), sensors read every millisecond.
// Not a test: it prints numbers and asserts nothing.
#include "test/sim/plant.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  using namespace locopush;
  constexpr double kDefaultSeconds = 20.0;
  constexpr double kStandKp = 70.0, kStandKd = 3.0;
  constexpr hal::TimeUs kControlPeriodUs = 1000;
  const double seconds = argc > 1 ? std::atof(argv[1]) : kDefaultSeconds;
  if (!(seconds > 0.0)) {
    std::fprintf(stderr, "usage: plant_bench [simulated_seconds > 0]\n");
    return 2;
  }

  sim::PlantConfig config;
  sim::Plant plant(config);
  const hal::MotorCommands hold = plant.stand_hold_commands(kStandKp, kStandKd);
  hal::MotorStates joints;
  hal::ImuSample imu;
  hal::MocapPose poses[8];
  const auto end_us = static_cast<hal::TimeUs>(seconds * 1e6);

  const auto start = std::chrono::steady_clock::now();
  long steps = 0;
  while (plant.now_us() < end_us) {
    if (plant.now_us() % kControlPeriodUs == 0) {
      plant.joint_states(joints);
      plant.imu(imu);
      plant.mocap(poses, 8);
      plant.set_motor_commands(hold);
    }
    plant.step();
    ++steps;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double sim_s = static_cast<double>(plant.now_us()) * 1e-6;
  std::printf("plant_bench: %.1f s simulated in %.3f s wall, %ld steps of %lld us, "
              "%.3f us/step, real-time factor %.0fx\n",
              sim_s, wall_s, steps, static_cast<long long>(plant.step_us()),
              1e6 * wall_s / static_cast<double>(steps), sim_s / wall_s);
  std::printf("plant_bench: trunk height %.4f m, head force %.2f N\n",
              plant.truth().trunk.position_w.z(), plant.truth().head.normal_force_N);
  return 0;
}
