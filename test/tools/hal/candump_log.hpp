// Reading can-utils' `candump -l` log lines: "(1700000000.123456) can0 123#DEADBEEF".
#pragma once

#include "hal/can/can_frame.hpp"

#include <cstdint>
#include <string>
#include <string_view>

namespace locopush::tools {

struct CandumpRecord {
  std::int64_t time_us = 0;  ///< Unix time [us]
  std::string bus;
  hal::CanFrame frame;
};

/// Parses one line (without or with its '\n'). Classic frames only: 3-digit ids are standard,
/// 8-digit ids extended (or error frames, with CAN_ERR_FLAG in the id), "#R" is a remote
/// frame. The bus name is 1..15 printable characters (an interface name). False for anything
/// else (CAN FD "##", malformed lines).
bool parse_candump_line(std::string_view line, CandumpRecord& out);

}  // namespace locopush::tools
