#include "mocap_csv.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>

namespace locopush::tools {

std::string format_mocap_csv(const hal::AttPosMocap& m) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%u,%u,%u,%" PRIu64 ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g",
                unsigned{m.sysid}, unsigned{m.compid}, unsigned{m.seq}, m.time_usec,
                static_cast<double>(m.q[0]), static_cast<double>(m.q[1]),
                static_cast<double>(m.q[2]), static_cast<double>(m.q[3]), static_cast<double>(m.x),
                static_cast<double>(m.y), static_cast<double>(m.z));
  return buf;
}

bool parse_mocap_csv(std::string_view line, hal::AttPosMocap& out) {
  std::string s(line);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  if (s.empty() || s[0] == '#' || s.rfind("sysid", 0) == 0) return false;
  const char* p = s.c_str();
  char* end = nullptr;
  unsigned long ids[3];
  for (unsigned long& v : ids) {
    errno = 0;
    v = std::strtoul(p, &end, 10);
    if (end == p || *end != ',' || errno != 0 || v > 255) return false;
    p = end + 1;
  }
  errno = 0;
  const unsigned long long t = std::strtoull(p, &end, 10);
  if (end == p || *end != ',' || errno != 0) return false;
  p = end + 1;
  float values[7];
  for (int i = 0; i < 7; ++i) {
    values[i] = std::strtof(p, &end);
    if (end == p || (i < 6 ? *end != ',' : *end != '\0')) return false;
    p = end + 1;
  }
  out.sysid = static_cast<std::uint8_t>(ids[0]);
  out.compid = static_cast<std::uint8_t>(ids[1]);
  out.seq = static_cast<std::uint8_t>(ids[2]);
  out.time_usec = t;
  for (int i = 0; i < 4; ++i) out.q[i] = values[i];
  out.x = values[4];
  out.y = values[5];
  out.z = values[6];
  return true;
}

}  // namespace locopush::tools
