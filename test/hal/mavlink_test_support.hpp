// Helpers for tests that need MAVLink byte streams.
#pragma once

#include "hal/mocap/mavlink.hpp"

#include <cstdint>
#include <vector>

namespace locopush::testing {

inline hal::AttPosMocap mocap(std::uint8_t compid, std::uint8_t seq, std::uint64_t time_usec,
                              float x = 1.0f, float y = 2.0f, float z = -0.3f) {
  hal::AttPosMocap m;
  m.sysid = 1;
  m.compid = compid;
  m.seq = seq;
  m.time_usec = time_usec;
  m.x = x;
  m.y = y;
  m.z = z;
  return m;
}

inline std::vector<std::uint8_t> frame_bytes(const hal::AttPosMocap& m,
                                             const std::uint8_t* signature = nullptr) {
  std::vector<std::uint8_t> out(hal::kMavlinkMaxFrame);
  out.resize(hal::encode_att_pos_mocap(m, out.data(), out.size(), signature));
  return out;
}

inline void append(std::vector<std::uint8_t>& to, const std::vector<std::uint8_t>& bytes) {
  to.insert(to.end(), bytes.begin(), bytes.end());
}

}  // namespace locopush::testing
