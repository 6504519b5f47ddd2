#include "candump_log.hpp"

#include <cctype>

namespace locopush::tools {

namespace {

constexpr std::size_t kMaxBusName = 15;  // IFNAMSIZ - 1

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool parse_hex(std::string_view s, std::uint32_t& out) {
  if (s.empty() || s.size() > 8) return false;
  std::uint32_t v = 0;
  for (char c : s) {
    const int d = hex_digit(c);
    if (d < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(d);
  }
  out = v;
  return true;
}

bool parse_decimal(std::string_view s, std::int64_t& out) {
  if (s.empty() || s.size() > 12) return false;
  std::int64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  out = v;
  return true;
}

}  // namespace

bool parse_candump_line(std::string_view line, CandumpRecord& out) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  // "(" seconds "." microseconds ")"
  if (line.size() < 4 || line[0] != '(') return false;
  const std::size_t close = line.find(')');
  const std::size_t dot = line.find('.');
  if (close == std::string_view::npos || dot == std::string_view::npos || dot > close) return false;
  std::int64_t sec = 0, usec = 0;
  const std::string_view frac = line.substr(dot + 1, close - dot - 1);
  if (!parse_decimal(line.substr(1, dot - 1), sec) || frac.size() != 6 ||
      !parse_decimal(frac, usec)) {
    return false;
  }
  // " " bus " " id "#" data
  std::string_view rest = line.substr(close + 1);
  if (rest.empty() || rest[0] != ' ') return false;
  rest.remove_prefix(1);
  const std::size_t space = rest.find(' ');
  if (space == 0 || space == std::string_view::npos) return false;
  const std::string_view bus = rest.substr(0, space);
  if (bus.size() > kMaxBusName) return false;
  for (char c : bus) {
    if (!std::isgraph(static_cast<unsigned char>(c))) return false;
  }
  rest.remove_prefix(space + 1);
  const std::size_t hash = rest.find('#');
  if (hash == std::string_view::npos) return false;
  const std::string_view id_text = rest.substr(0, hash);
  std::string_view data = rest.substr(hash + 1);

  hal::CanFrame f;
  std::uint32_t id = 0;
  if (!parse_hex(id_text, id)) return false;
  if (id_text.size() == 3) {
    if (id > hal::kCanSffMask) return false;
    f.id = id;
  } else if (id_text.size() == 8) {
    f.id = (id & hal::kCanErrFlag) ? (id & (hal::kCanErrFlag | hal::kCanEffMask))
                                   : ((id & hal::kCanEffMask) | hal::kCanEffFlag);
  } else {
    return false;
  }
  if (!data.empty() && data[0] == 'R') {  // remote frame, optionally with its length digit
    f.id |= hal::kCanRtrFlag;
    if (data.size() > 2 || (data.size() == 2 && (data[1] < '0' || data[1] > '8'))) return false;
    f.dlc = data.size() == 2 ? static_cast<std::uint8_t>(data[1] - '0') : 0;
  } else {
    if (data.size() % 2 != 0 || data.size() > 16) return false;  // "##" (CAN FD) lands here too
    for (std::size_t i = 0; i < data.size(); i += 2) {
      const int hi = hex_digit(data[i]), lo = hex_digit(data[i + 1]);
      if (hi < 0 || lo < 0) return false;
      f.data[f.dlc++] = static_cast<std::uint8_t>(hi << 4 | lo);
    }
  }
  out.time_us = sec * 1000000 + usec;
  out.bus.assign(bus.data(), bus.size());
  out.frame = f;
  return true;
}

}  // namespace locopush::tools
