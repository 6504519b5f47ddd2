// Shared by the closed-loop fault tests and the fault table: a loop that is pushing a box by
// the time the faults start, and a way to run it that keeps the log ring drained.
#pragma once

#include "test/sim/closed_loop.hpp"

namespace locopush::sim::faults {

constexpr hal::TimeUs kMs = 1000;
constexpr hal::TimeUs kSecond = 1000000;

/// Head on the box's rear face at the start, a straight path ahead at `speed_mps`: the
/// firmware stands up, balances and is pushing from about 2.0 s on. Real CPU time overruns
/// are ignored (limit 64 in one tick): this machine is shared, and the overrun row of the
/// fault table sets its own limit.
inline ClosedLoopConfig push_config(bool mocap_byte_stream, double speed_mps = 0.2) {
  ClosedLoopConfig c;
  c.plant.initial.box_gap_m = 0.0;
  const double box_x = 0.25 + 0.03 + 0.2;  // head offset + head radius + half the box's depth
  const control::Waypoint w[2] = {{box_x, 0.0, speed_mps}, {box_x + 5.0, 0.0, 0.0}};
  c.path.set(w, 2);
  c.firmware.supervisor.overrun_limit = 64;
  c.firmware.supervisor.overrun_window_ticks = 1;
  c.mocap_byte_stream = mocap_byte_stream;
  return c;
}

/// One tick, with the log ring emptied now and then as a logging thread would.
inline void tick_and_drain(ClosedLoop& loop) {
  loop.tick();
  if (loop.firmware().ticks() % 256 == 0) {
    loop::LogRow row;
    while (loop.firmware().log().pop(row)) {
    }
  }
}

inline void advance(ClosedLoop& loop, hal::TimeUs until_us) {
  while (loop.now_us() < until_us) tick_and_drain(loop);
}

}  // namespace locopush::sim::faults
