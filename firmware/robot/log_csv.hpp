// The firmware's log rows as CSV lines, in the columns of the simulator's log.csv
// (test/sim/app/scenario.cpp, write_log_csv), so the same scripts read the robot's log and
// the simulator's. Allocation-free: snprintf into a buffer the caller owns.
//
// The simulator's file ends each row with the plant's ground truth (true_box_x ... fell). The
// robot has no ground truth, so those columns are present in the header and left empty in
// every row (a CSV reader sees empty strings; plot_run.py reads them as NaN).
#pragma once

#include <cstddef>

#include "firmware/loop/log_ring.hpp"

namespace locopush::robot {

/// Columns in a row: the firmware's own and the (empty) ground-truth ones.
inline constexpr int kLogCsvFirmwareColumns = 55;
inline constexpr int kLogCsvTruthColumns = 16;
inline constexpr int kLogCsvColumns = kLogCsvFirmwareColumns + kLogCsvTruthColumns;

/// A buffer this long holds the header or any row, whatever the values (NaN, +-FLT_MAX).
inline constexpr std::size_t kLogCsvLineMax = 1024;

/// Writes the header line (with '\n' and a terminating NUL); returns its length, 0 if `size`
/// is too small.
std::size_t format_log_csv_header(char* out, std::size_t size);

/// Writes one row (with '\n' and a terminating NUL); returns its length, 0 if `size` is too
/// small. Unknown mode or fault codes print as "unknown".
std::size_t format_log_csv_row(const loop::LogRow& row, char* out, std::size_t size);

}  // namespace locopush::robot
