#include "test/sim/closed_loop.hpp"

#include <cstring>
#include <exception>

#include "firmware/loop/fp_env.hpp"

namespace locopush::sim {

ClosedLoop::ClosedLoop(const ClosedLoopConfig& config)
    : bus_(hal::a1_joint_limits()), limits_(hal::a1_joint_limits()) {
  if (const char* e = sim::config_error(config.plant)) {
    error_ = e;
    return;
  }
  if (config.make_plant) {
    try {
      plant_ = config.make_plant(config.plant);
    } catch (const std::exception& e) {
      error_ = e.what();
      return;
    }
    if (!plant_) {
      error_ = "the plant factory built no plant";
      return;
    }
  } else {
    plant_ = std::make_unique<Plant>(config.plant);
  }
  plant_->reset();
  firmware_ = std::make_unique<loop::DefaultFirmware>(bus_, imu_, mocap_, clock_);
  const loop::ConfigStatus s = firmware_->configure(config.firmware, config.path);
  if (s != loop::ConfigStatus::Ok) error_ = loop::to_string(s);
  clock_.set(plant_->now_us());
  if (config.mocap_byte_stream) {
    hal::sim::SimMocapStreamConfig stream;
    stream.transport_latency_us = config.plant.mocap.latency_us;
    mocap_.use_byte_stream(clock_, stream);
  }
}

void ClosedLoop::tick() {
  const TimeUs t = clock_.now_us();
  plant_->run_until(t);
  hal::MotorStates states;
  if (plant_->joint_states(states)) bus_.deliver(states, t);
  hal::ImuSample sample;
  if (plant_->imu(sample)) imu_.deliver(sample);
  hal::MocapPose poses[8];
  const int n = plant_->mocap(poses, 8);
  for (int i = 0; i < n; ++i) mocap_.deliver(poses[i]);

  {
    loop::FlushToZeroScope ftz;  // as the robot's control thread runs (firmware/loop/fp_env.hpp)
    firmware_->tick();
  }

  // A tick counts once when the commands sent or the ones the firmware holds are out of the
  // A1's ranges. The held ones are checked only where their bits differ from those sent
  // (in most ticks they are the same).
  bool invalid = false;
  hal::MotorCommands commands;
  const bool sent = bus_.latest_commands(commands);
  if (sent) {
    invalid = !hal::commands_are_valid(commands, limits_);
    plant_->set_motor_commands(commands);
  }
  const hal::MotorCommands& held = firmware_->commands();
  static_assert(sizeof(hal::MotorCommands) == sizeof(double) * 5 * hal::kNumJoints, "no padding");
  if (!invalid && !(sent && std::memcmp(&held, &commands, sizeof held) == 0)) {
    invalid = !hal::commands_are_valid(held, limits_);
  }
  if (invalid) ++invalid_command_ticks_;
  clock_.set(t + static_cast<TimeUs>(loop::kTickUs));
}

void ClosedLoop::run_until(TimeUs t_us) {
  while (clock_.now_us() < t_us) tick();
}

}  // namespace locopush::sim
