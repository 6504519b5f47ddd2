// libFuzzer target: can_replay's candump -l line parser. A line that parses must format back
// (hal/can/can_log.hpp) into a line that parses to the same frame.
#include "candump_log.hpp"
#include "hal/can/can_log.hpp"

#include <cstdlib>
#include <cstring>
#include <string_view>

using namespace locopush;

namespace {
void require(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  tools::CandumpRecord r;
  if (!tools::parse_candump_line(line, r)) return 0;
  require(r.frame.dlc <= 8 && !r.bus.empty() && r.bus.size() <= 15);

  hal::CanLogRecord rec;
  rec.stamp_us = r.time_us;
  rec.frame = r.frame;
  char text[hal::kCandumpLineMax + 32];
  const std::size_t n = hal::format_candump_line(rec, r.bus.c_str(), 0, text, sizeof(text));
  require(n > 0);
  tools::CandumpRecord again;
  require(tools::parse_candump_line(std::string_view(text, n), again));
  require(again.time_us == r.time_us && again.bus == r.bus && again.frame.id == r.frame.id);
  if ((r.frame.id & hal::kCanRtrFlag) == 0) {
    require(again.frame.dlc == r.frame.dlc);
    require(std::memcmp(again.frame.data, r.frame.data, r.frame.dlc) == 0);
  }
  return 0;
}
