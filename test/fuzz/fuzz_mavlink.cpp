// libFuzzer target: the MAVLink v2 parser on arbitrary byte streams, fed in chunks of varying
// size. Every accepted message must have finite values and survive encode -> parse unchanged.
#include "hal/mocap/mavlink.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace locopush::hal;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

bool same(const AttPosMocap& a, const AttPosMocap& b) {
  return a.sysid == b.sysid && a.compid == b.compid && a.seq == b.seq &&
         a.time_usec == b.time_usec && std::memcmp(a.q, b.q, sizeof(a.q)) == 0 &&
         std::memcmp(&a.x, &b.x, sizeof(float)) == 0 &&
         std::memcmp(&a.y, &b.y, sizeof(float)) == 0 && std::memcmp(&a.z, &b.z, sizeof(float)) == 0;
}

void check_round_trip(const AttPosMocap& m) {
  std::uint8_t frame[kMavlinkMaxFrame];
  const std::size_t n = encode_att_pos_mocap(m, frame, sizeof(frame));
  require(n > 0);
  static MavlinkParser fresh;  // large: keep it off the stack
  fresh = MavlinkParser{};
  require(fresh.write(frame, n) == n);
  AttPosMocap back;
  require(fresh.next(back) == Status::Ok);
  require(same(m, back));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static MavlinkParser parser;
  parser = MavlinkParser{};
  std::size_t chunk = size > 0 ? (data[0] % 64) + 1 : 1;  // the first byte picks the chunk size
  AttPosMocap m;
  std::uint32_t accepted = 0;
  for (std::size_t at = size > 0 ? 1 : 0; at < size;) {
    const std::size_t n = size - at < chunk ? size - at : chunk;
    const std::size_t taken = parser.write(data + at, n);
    at += taken;
    while (parser.next(m) == Status::Ok) {
      ++accepted;
      require(std::isfinite(m.q[0]) && std::isfinite(m.q[1]) && std::isfinite(m.q[2]) &&
              std::isfinite(m.q[3]) && std::isfinite(m.x) && std::isfinite(m.y) &&
              std::isfinite(m.z));
      check_round_trip(m);
    }
    require(parser.space() <= MavlinkParser::kBufferSize);
    if (taken == 0) require(parser.space() == 0);
    chunk = (chunk * 7 + 3) % 97 + 1;
  }
  require(parser.counters().accepted == accepted);
  return 0;
}
