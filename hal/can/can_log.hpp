// CAN traffic log: a fixed ring of frames filled on the control path (no I/O, no locks) and
// drained elsewhere into can-utils' `candump -l` format:
//   (1700000000.123456) can0 123#DEADBEEF
// One producer (the loop) and one consumer (the drain) may run on different threads.
#pragma once

#include "hal/can/can_frame.hpp"
#include "hal/types.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace locopush::hal {

struct CanLogRecord {
  TimeUs stamp_us = 0;   ///< HAL clock
  std::uint8_t bus = 0;  ///< index into the bus names given to drain()
  CanFrame frame;
};

/// Longest line drain() writes: "(" 20 "." 6 ") " name " " 8 "#" 16 "\n".
constexpr std::size_t kCandumpLineMax = 96;

/// Formats one record as a candump log line (with '\n'); returns its length, 0 if `out` is
/// too small. `wall_offset_us` turns HAL time into Unix time.
std::size_t format_candump_line(const CanLogRecord& r, const char* bus_name, TimeUs wall_offset_us,
                                char* out, std::size_t out_size);

class CanLog {
 public:
  /// `storage` holds `capacity` records (a power of two) and outlives the log.
  CanLog(CanLogRecord* storage, std::uint32_t capacity);

  /// Control path: appends a record, or counts it as dropped when the ring is full.
  bool record(TimeUs stamp_us, std::uint8_t bus, const CanFrame& frame);

  /// Off the control path: writes up to `max_records` lines to `fd` (blocking write) and
  /// returns how many, or -1 on a write error. Unknown bus indices print as "can?".
  int drain(int fd, const char* const* bus_names, int n_buses, TimeUs wall_offset_us,
            int max_records);

  /// Pops one record (the drain's building block; also for tests). False when empty.
  bool pop(CanLogRecord& out);

  std::uint32_t size() const;
  std::uint32_t capacity() const { return capacity_; }
  std::uint32_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  CanLogRecord* storage_;
  std::uint32_t capacity_;
  std::uint32_t mask_;
  std::atomic<std::uint32_t> head_{0};  ///< written by the producer
  std::atomic<std::uint32_t> tail_{0};  ///< written by the consumer
  std::atomic<std::uint32_t> dropped_{0};
};

}  // namespace locopush::hal
