// The closed loop in simulation: the firmware, unchanged, on the simulated HAL backends, with
// the plant on the other side. Per 1 ms tick: the plant runs up to the tick, its sensor frames
// go into the backends' mailboxes, the firmware ticks once, and its motor commands go back to
// the plant. Host code.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "firmware/loop/firmware.hpp"
#include "hal/sim/sim_backends.hpp"
#include "test/sim/plant.hpp"

namespace locopush::sim {

struct ClosedLoopConfig {
  /// The run's settings, for either plant (box, obstacles, sensors, initial state, ...).
  PlantConfig plant{};
  /// Which plant: empty builds the SRBD plant (sim::Plant); the MuJoCo plant's factory is
  /// sim::mujoco_plant_factory() (test/sim/mujoco/mujoco_plant.hpp). Chosen where the loop is
  /// composed; the firmware does not know which one it runs against.
  PlantFactory make_plant{};
  loop::FirmwareConfig firmware{};
  control::Path path{};
  /// The mocap link as MAVLink bytes through the real parser (SimMocap's byte-stream mode);
  /// the decoder subtracts the plant's mocap latency as SerialMocap's transport latency.
  bool mocap_byte_stream = false;
};

class ClosedLoop {
 public:
  /// Builds everything (all allocation happens here). `config_error()` says whether it worked.
  explicit ClosedLoop(const ClosedLoopConfig& config);

  /// One 1 ms tick of the whole loop.
  void tick();
  /// Ticks until simulated time reaches t_us.
  void run_until(TimeUs t_us);

  TimeUs now_us() const { return clock_.now_us(); }
  PlantInterface& plant() { return *plant_; }
  loop::DefaultFirmware& firmware() { return *firmware_; }
  hal::sim::SimMotorBus& bus() { return bus_; }
  hal::sim::SimImu& imu() { return imu_; }
  hal::sim::SimMocap& mocap() { return mocap_; }
  const char* config_error() const { return error_.empty() ? nullptr : error_.c_str(); }

  /// Every command set the firmware sent was finite and within the A1's ranges.
  bool all_commands_valid() const { return invalid_command_ticks_ == 0; }
  /// Ticks in which a command set sent, or the one the firmware held, was not.
  std::uint32_t invalid_command_ticks() const { return invalid_command_ticks_; }

 private:
  hal::sim::ManualClock clock_;
  hal::sim::SimMotorBus bus_;
  hal::sim::SimImu imu_;
  hal::sim::SimMocap mocap_;
  std::unique_ptr<PlantInterface> plant_;
  std::unique_ptr<loop::DefaultFirmware> firmware_;
  std::string error_;
  hal::JointLimits limits_;
  std::uint32_t invalid_command_ticks_ = 0;
};

}  // namespace locopush::sim
