#include "hal/mocap/mavlink.hpp"

#include <cmath>
#include <cstring>

namespace locopush::hal {

namespace {

constexpr std::size_t kCrcLength = 2;
constexpr std::size_t kAttPosMocapBaseLength = 36;  // without the covariance extension

void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(std::uint8_t* p, float f) {
  std::uint32_t v;
  std::memcpy(&v, &f, sizeof(v));
  put_u32(p, v);
}
std::uint32_t get_u32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}
std::uint64_t get_u64(const std::uint8_t* p) {
  return std::uint64_t{get_u32(p)} | std::uint64_t{get_u32(p + 4)} << 32;
}
float get_f32(const std::uint8_t* p) {
  const std::uint32_t v = get_u32(p);
  float f;
  std::memcpy(&f, &v, sizeof(f));
  return f;
}

bool all_finite(const AttPosMocap& m) {
  return std::isfinite(m.q[0]) && std::isfinite(m.q[1]) && std::isfinite(m.q[2]) &&
         std::isfinite(m.q[3]) && std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.z);
}

}  // namespace

std::uint16_t crc_x25(std::uint16_t crc, std::uint8_t byte) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ (crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

std::uint16_t crc_x25(std::uint16_t crc, const std::uint8_t* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) crc = crc_x25(crc, data[i]);
  return crc;
}

std::size_t encode_mavlink_v2(const MavlinkFrameHeader& h, std::uint32_t msgid,
                              std::uint8_t crc_extra, const std::uint8_t* payload, std::size_t len,
                              const std::uint8_t* signature, std::uint8_t* out,
                              std::size_t out_size) {
  if (len > 255) return 0;
  while (len > 1 && payload[len - 1] == 0) --len;  // v2 trims trailing zeros, keeps one byte
  const std::size_t total = kMavlinkHeaderLength + len + kCrcLength +
                            (signature != nullptr ? kMavlinkSignatureLength : 0);
  if (total > out_size) return 0;
  out[0] = kMavlinkV2Magic;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = signature != nullptr ? kMavlinkSignedFlag : 0;
  out[3] = 0;  // compat flags
  out[4] = h.seq;
  out[5] = h.sysid;
  out[6] = h.compid;
  out[7] = static_cast<std::uint8_t>(msgid);
  out[8] = static_cast<std::uint8_t>(msgid >> 8);
  out[9] = static_cast<std::uint8_t>(msgid >> 16);
  if (len > 0) std::memcpy(out + kMavlinkHeaderLength, payload, len);
  std::uint16_t crc = crc_x25(0xFFFF, out + 1, kMavlinkHeaderLength - 1 + len);
  crc = crc_x25(crc, crc_extra);
  out[10 + len] = static_cast<std::uint8_t>(crc);
  out[11 + len] = static_cast<std::uint8_t>(crc >> 8);
  if (signature != nullptr) std::memcpy(out + 12 + len, signature, kMavlinkSignatureLength);
  return total;
}

std::size_t encode_att_pos_mocap(const AttPosMocap& m, std::uint8_t* out, std::size_t out_size,
                                 const std::uint8_t* signature) {
  std::uint8_t p[kAttPosMocapBaseLength];
  put_u64(p, m.time_usec);
  for (int i = 0; i < 4; ++i) put_f32(p + 8 + 4 * i, m.q[i]);
  put_f32(p + 24, m.x);
  put_f32(p + 28, m.y);
  put_f32(p + 32, m.z);
  const MavlinkFrameHeader h{m.seq, m.sysid, m.compid};
  return encode_mavlink_v2(h, kAttPosMocapId, kAttPosMocapCrcExtra, p, sizeof(p), signature, out,
                           out_size);
}

std::size_t MavlinkParser::write(const std::uint8_t* data, std::size_t n) {
  if (end_ + n > kBufferSize && start_ > 0) {  // move the unread bytes to the front
    std::memmove(buf_, buf_ + start_, end_ - start_);
    pos_ -= start_;
    end_ -= start_;
    start_ = 0;
  }
  const std::size_t take = n < kBufferSize - end_ ? n : kBufferSize - end_;
  if (take > 0) std::memcpy(buf_ + end_, data, take);
  end_ += take;
  counters_.overflow_bytes += static_cast<std::uint32_t>(n - take);
  return take;
}

Status MavlinkParser::next(AttPosMocap& out) {
  // Every pass consumes a byte or, on a rejected frame, moves start_ forward by at least one
  // byte and rewinds at most one frame: the loop is bounded by buffer size x frame size.
  while (pos_ < end_) {
    if (state_ == State::Body) {
      if (end_ - start_ < frame_length_) {
        pos_ = end_;  // the rest of the frame has not arrived yet
        break;
      }
      pos_ = start_ + frame_length_;
      state_ = State::Magic;
      if (frame_complete(out)) return Status::Ok;
      continue;
    }
    const std::uint8_t b = buf_[pos_++];
    if (state_ == State::Magic) {
      if (b == kMavlinkV2Magic) {
        start_ = pos_ - 1;
        state_ = State::Header;
      } else {
        ++counters_.garbage_bytes;
        start_ = pos_;
      }
    } else if (pos_ - start_ == kMavlinkHeaderLength && !header_complete()) {
      rescan();
    }
  }
  return Status::NoData;
}

bool MavlinkParser::header_complete() {
  const std::uint8_t* h = buf_ + start_ + 1;
  payload_length_ = h[0];
  const std::uint8_t incompat = h[1];
  msgid_ = std::uint32_t{h[6]} | std::uint32_t{h[7]} << 8 | std::uint32_t{h[8]} << 16;
  if (incompat & ~kMavlinkSignedFlag) {
    ++counters_.bad_header;
    return false;
  }
  if (msgid_ == kAttPosMocapId && payload_length_ > kAttPosMocapMaxLength) {
    ++counters_.bad_length;
    return false;
  }
  frame_length_ = kMavlinkHeaderLength + payload_length_ + kCrcLength +
                  ((incompat & kMavlinkSignedFlag) ? kMavlinkSignatureLength : 0);
  state_ = State::Body;
  return true;
}

bool MavlinkParser::frame_complete(AttPosMocap& out) {
  const std::uint8_t* f = buf_ + start_;
  if (msgid_ != kAttPosMocapId) {  // its CRC_EXTRA is unknown: skip it by its length
    ++counters_.unknown_id;
    start_ = pos_;
    return false;
  }
  const std::size_t len = payload_length_;
  std::uint16_t crc = crc_x25(0xFFFF, f + 1, kMavlinkHeaderLength - 1 + len);
  crc = crc_x25(crc, kAttPosMocapCrcExtra);
  const std::uint16_t sent = static_cast<std::uint16_t>(f[10 + len] | f[11 + len] << 8);
  if (crc != sent) {
    ++counters_.bad_crc;
    rescan();
    return false;
  }
  if (f[2] & kMavlinkSignedFlag) ++counters_.signed_frames;

  std::uint8_t p[kAttPosMocapMaxLength] = {};  // trimmed trailing bytes read as zero
  std::memcpy(p, f + kMavlinkHeaderLength, len);
  AttPosMocap m;
  m.seq = f[4];
  m.sysid = f[5];
  m.compid = f[6];
  m.time_usec = get_u64(p);
  for (int i = 0; i < 4; ++i) m.q[i] = get_f32(p + 8 + 4 * i);
  m.x = get_f32(p + 24);
  m.y = get_f32(p + 28);
  m.z = get_f32(p + 32);
  start_ = pos_;  // the frame is consumed whatever follows

  if (!all_finite(m)) {
    ++counters_.non_finite;
    return false;
  }
  if (!in_order(m)) return false;
  ++counters_.accepted;
  out = m;
  return true;
}

void MavlinkParser::rescan() {
  ++counters_.garbage_bytes;  // the false magic byte
  pos_ = start_ + 1;
  start_ = pos_;
  state_ = State::Magic;
}

MavlinkParser::Stream& MavlinkParser::stream_of(std::uint8_t sysid, std::uint8_t compid) {
  Stream* oldest = &streams_[0];
  for (Stream& s : streams_) {
    if (s.used && s.sysid == sysid && s.compid == compid) return s;
  }
  for (Stream& s : streams_) {
    if (!s.used) return s;
    if (s.touched < oldest->touched) oldest = &s;
  }
  *oldest = Stream{};  // table full: forget the stream heard from least recently
  return *oldest;
}

bool MavlinkParser::in_order(const AttPosMocap& m) {
  Stream& s = stream_of(m.sysid, m.compid);
  s.touched = ++clock_;
  if (s.used) {
    const auto ahead = static_cast<std::uint8_t>(m.seq - s.last_seq);
    bool ok = false;
    if (ahead == 0) {
      ++counters_.duplicates;
    } else if (ahead >= 128) {
      ++counters_.out_of_order;
    } else if (m.time_usec <= s.last_time_usec) {
      ++counters_.stale_time;
    } else {
      ok = true;
    }
    if (!ok) {
      if (++s.rejects_in_row < kRestartAfterRejects) return false;
      ++counters_.stream_restarts;
    }
  }
  s.used = true;
  s.sysid = m.sysid;
  s.compid = m.compid;
  s.last_seq = m.seq;
  s.last_time_usec = m.time_usec;
  s.rejects_in_row = 0;
  return true;
}

}  // namespace locopush::hal
