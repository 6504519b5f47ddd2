// What the robot program and the dry run print: the real-time preparation, the loop's
// timing, the firmware's task times and counters, the links' counters. Plain stdio, used
// before the loop starts and after it ends, never inside it.
#pragma once

#include <cstdio>

#include "firmware/loop/firmware.hpp"
#include "firmware/robot/alloc_guard.hpp"
#include "firmware/robot/cyclic_runner.hpp"
#include "firmware/robot/log_drain.hpp"
#include "firmware/robot/realtime.hpp"
#include "hal/interfaces.hpp"

namespace locopush::robot {

void print_prepare_report(std::FILE* out, const PrepareReport& r);
void print_loop_stats(std::FILE* out, const LoopStats& s, RunStatus status, hal::TimeUs period_us);
void print_link_stats(std::FILE* out, const char* name, const hal::LinkStats& s);
void print_alloc_counts(std::FILE* out, const AllocCounts& c);
void print_task_stats(std::FILE* out, const loop::TaskStats* stats);  ///< kTaskCount entries
void print_firmware_counters(std::FILE* out, const loop::FirmwareCounters& c);
void print_supervisor(std::FILE* out, const loop::Supervisor& s);
/// The drain's figures after stop(): rows and frames written, what the rings dropped, the
/// thread's CPU share. `csv` / `can` name the files ("" or nullptr: that log was off).
void print_log_drain(std::FILE* out, const LogDrainStats& s, const char* csv, std::uint32_t ring_dropped,
                     const char* can, std::uint32_t can_dropped);

template <class Fw>
void print_firmware_report(std::FILE* out, const Fw& fw) {
  loop::TaskStats stats[loop::kTaskCount];
  for (int i = 0; i < loop::kTaskCount; ++i) stats[i] = fw.stats(static_cast<loop::TaskId>(i));
  print_task_stats(out, stats);
  print_firmware_counters(out, fw.counters());
  print_supervisor(out, fw.supervisor());
}

}  // namespace locopush::robot
