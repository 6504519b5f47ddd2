// The log's drain: a thread of its own, beside the real-time loop, that empties the firmware's
// LogRing into a CSV file (log_csv.hpp's columns) and a hal::CanLog into a `candump -l` file.
//
// Everything it uses is reserved before it starts: the object (static in the programs) holds
// the thread's stack, touched page by page before the thread is created, and the line buffer.
// The thread runs at a lower priority than the loop (SCHED_OTHER by default, or a SCHED_FIFO
// priority below the loop's) and, when the machine has more than one CPU, on a CPU other than
// the loop's. Every period_ms it wakes, pops every row and record there is, formats them with
// snprintf into its buffer and write()s them. The loop never waits for it: a ring it does not
// keep up with drops new entries and counts them (LogRing::dropped, CanLog::dropped).
//
// stop() (after the loop has returned): the thread makes one last pass that empties both
// rings, syncs the files and ends; stop() joins it. The files stay open; the caller closes them.
//
//   static robot::LogDrain drain;
//   drain.attach(firmware.log());
//   robot::LogDrainConfig c;  c.csv_fd = fd;  ...
//   if (drain.start(c) != robot::DrainStatus::Ok) ...
//   run_cyclic(...);
//   drain.stop();
#pragma once

#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "firmware/loop/log_ring.hpp"
#include "hal/can/can_log.hpp"

namespace locopush::robot {

struct LogDrainConfig {
  int csv_fd = -1;                    ///< rows go here (header first); -1: rows are not drained
  int can_fd = -1;                    ///< candump lines go here; -1 (or no can_log): none
  hal::CanLog* can_log = nullptr;
  const char* const* can_bus_names = nullptr;  ///< by CanLogRecord::bus; outlive the drain
  int can_buses = 0;
  hal::TimeUs can_wall_offset_us = 0;  ///< HAL time to Unix time (PosixClock::wall_offset_us)
  std::uint32_t period_ms = 10;        ///< 1..1000
  int priority = 0;                    ///< 0: SCHED_OTHER; 1..99: SCHED_FIFO at this priority
  int cpu = -1;                        ///< pin to this CPU; -1: any CPU but avoid_cpu
  int avoid_cpu = -1;                  ///< the loop's CPU (-1: none)
};

enum class DrainStatus : std::uint8_t {
  Ok,
  NothingToDrain,  ///< neither a CSV file with an attached ring nor a CAN log file
  BadConfig,       ///< period out of range, or started twice
  WriteFailed,     ///< the CSV header could not be written
  ThreadFailed,    ///< pthread_create refused (the errno is in start_errno())
};
const char* to_string(DrainStatus s);

struct LogDrainStats {
  std::uint64_t rows = 0;          ///< rows written to the CSV file
  std::uint64_t rows_lost = 0;     ///< rows popped whose write failed
  std::uint64_t can_records = 0;   ///< candump lines written
  std::uint64_t bytes = 0;         ///< CSV bytes written
  std::uint64_t passes = 0;        ///< wake-ups that drained
  std::uint32_t write_errors = 0;  ///< failed or short writes (the lines in them are lost)
  std::uint32_t max_pass_rows = 0; ///< most rows one pass found
  std::int64_t thread_cpu_ns = 0;  ///< the thread's CPU time (CLOCK_THREAD_CPUTIME_ID), at its end
  std::int64_t wall_ns = 0;        ///< start() to the thread's end
  bool fifo = false;               ///< the thread runs SCHED_FIFO (else SCHED_OTHER)
  int pinned_cpus = 0;             ///< CPUs in its affinity set (0: the default set)
  double cpu_share() const {
    return wall_ns > 0 ? static_cast<double>(thread_cpu_ns) / static_cast<double>(wall_ns) : 0.0;
  }
};

class LogDrain {
 public:
#if defined(__SANITIZE_THREAD__)
  static constexpr std::size_t kStackBytes = 2048 * 1024;  ///< ThreadSanitizer keeps ~1 MiB of its own on it
#else
  static constexpr std::size_t kStackBytes = 256 * 1024;
#endif
  static constexpr std::size_t kBufferBytes = 64 * 1024;
  /// Rows (or CAN records) one pass takes at most, before it looks at the other ring.
  static constexpr std::uint32_t kMaxPerPass = 1u << 16;

  LogDrain() = default;
  LogDrain(const LogDrain&) = delete;
  LogDrain& operator=(const LogDrain&) = delete;
  ~LogDrain() { stop(); }

  /// The ring whose rows go to the CSV file (before start()).
  template <int N>
  void attach(loop::LogRing<N>& ring) {
    ring_ = &ring;
    pop_ = [](void* r, loop::LogRow& row) { return static_cast<loop::LogRing<N>*>(r)->pop(row); };
  }

  /// Writes the CSV header, reserves and touches the stack, starts the thread.
  DrainStatus start(const LogDrainConfig& config);
  /// Last pass, sync, join. Harmless when not started; stats() are final afterwards.
  void stop();
  bool running() const { return running_; }
  int start_errno() const { return start_errno_; }

  /// One pass on the calling thread (what the thread does each period): every row and record
  /// waiting, written out. Returns rows + records written. Not while the thread runs.
  std::uint64_t drain_now() { return pass(); }
  /// Without start(): the config drain_now() uses (tests, tools).
  void configure(const LogDrainConfig& config) { config_ = config; }

  /// Final after stop(); while running, the thread's figures are not synchronised.
  const LogDrainStats& stats() const { return stats_; }

 private:
  static void* thread_main(void* self);
  void run();
  std::uint64_t pass();
  std::uint64_t drain_rows();
  std::uint64_t drain_can();
  bool write_buffer(std::uint32_t rows);

  LogDrainConfig config_;
  void* ring_ = nullptr;
  bool (*pop_)(void*, loop::LogRow&) = nullptr;
  LogDrainStats stats_;
  std::atomic<bool> stop_{false};
  bool running_ = false;
  int start_errno_ = 0;
  std::int64_t start_ns_ = 0;
  pthread_t thread_{};
  std::size_t used_ = 0;
  char buffer_[kBufferBytes];
  alignas(4096) unsigned char stack_[kStackBytes];
};

}  // namespace locopush::robot
