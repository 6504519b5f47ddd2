#include "hal/sim/byte_faults.hpp"

#include <cstring>

namespace locopush::hal::sim {

const char* to_string(ByteFault f) {
  switch (f) {
    case ByteFault::BitFlips: return "bit_flips";
    case ByteFault::DropBytes: return "drop_bytes";
    case ByteFault::InsertBytes: return "insert_bytes";
    case ByteFault::GarbageBurst: return "garbage_burst";
    case ByteFault::Truncate: return "truncate";
    case ByteFault::BadCrc: return "bad_crc";
    case ByteFault::WrongSequence: return "wrong_sequence";
  }
  return "unknown";
}

Status FrameCorruptor::add(const ByteFaultWindow& w) {
  if (n_windows_ >= kMaxWindows || w.until_us < w.from_us || w.amount < 1 ||
      w.amount > kMaxAmount || w.every < 1) {
    return Status::BadConfig;
  }
  windows_[n_windows_].spec = w;
  windows_[n_windows_].seen = 0;
  ++n_windows_;
  return Status::Ok;
}

bool FrameCorruptor::active(TimeUs now_us) const {
  for (int i = 0; i < n_windows_; ++i) {
    if (now_us >= windows_[i].spec.from_us && now_us < windows_[i].spec.until_us) return true;
  }
  return false;
}

std::uint32_t FrameCorruptor::next_random() {  // xorshift32
  std::uint32_t x = state_;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  state_ = x;
  return x;
}

bool FrameCorruptor::insert(std::uint8_t* buf, std::size_t& len, std::size_t at,
                            const std::uint8_t* bytes, std::size_t k) {
  if (at > len || len + k > kMaxOutput) return false;
  std::memmove(buf + at + k, buf + at, len - at);
  std::memcpy(buf + at, bytes, k);
  len += k;
  return true;
}

bool FrameCorruptor::apply(const ByteFaultWindow& w, std::uint8_t* buf, std::size_t& len) {
  const std::size_t amount = static_cast<std::size_t>(w.amount);
  std::uint8_t random[kMaxAmount];
  switch (w.kind) {
    case ByteFault::BitFlips:
      if (len == 0) return false;
      for (std::size_t i = 0; i < amount; ++i) {
        const std::uint32_t bit = below(static_cast<std::uint32_t>(len * 8));
        buf[bit / 8] = static_cast<std::uint8_t>(buf[bit / 8] ^ (1u << (bit % 8)));
      }
      return true;
    case ByteFault::DropBytes: {
      bool changed = false;
      for (std::size_t i = 0; i < amount && len > 0; ++i) {
        const std::size_t at = below(static_cast<std::uint32_t>(len));
        std::memmove(buf + at, buf + at + 1, len - at - 1);
        --len;
        changed = true;
      }
      return changed;
    }
    case ByteFault::InsertBytes: {
      bool changed = false;
      for (std::size_t i = 0; i < amount; ++i) {
        const std::uint8_t b = static_cast<std::uint8_t>(next_random());
        changed |= insert(buf, len, below(static_cast<std::uint32_t>(len + 1)), &b, 1);
      }
      return changed;
    }
    case ByteFault::GarbageBurst:
      for (std::size_t i = 0; i < amount; ++i) random[i] = static_cast<std::uint8_t>(next_random());
      random[below(static_cast<std::uint32_t>(amount))] = kMavlinkV2Magic;
      return insert(buf, len, 0, random, amount);
    case ByteFault::Truncate: {
      if (len <= 1) return false;
      const std::size_t cut = amount < len ? amount : len - 1;
      len -= cut;
      return true;
    }
    case ByteFault::BadCrc: {
      // The CRC follows the 10-byte header and the payload whose length byte 1 gives.
      if (len < kMavlinkHeaderLength || buf[0] != kMavlinkV2Magic) return false;
      const std::size_t crc_at = kMavlinkHeaderLength + buf[1];
      if (crc_at + 2 > len) return false;
      buf[crc_at] = static_cast<std::uint8_t>(~buf[crc_at]);
      buf[crc_at + 1] = static_cast<std::uint8_t>(~buf[crc_at + 1]);
      return true;
    }
    case ByteFault::WrongSequence: {
      if (static_cast<int>(amount) > history_count_) return false;
      const int at = (history_head_ - static_cast<int>(amount) + kHistory) % kHistory;
      return insert(buf, len, 0, history_[at].bytes, history_[at].n);
    }
  }
  return false;
}

std::size_t FrameCorruptor::pass(TimeUs now_us, const std::uint8_t* frame, std::size_t n,
                                 std::uint8_t* out) {
  if (n > kMaxFrame) n = kMaxFrame;
  ++counters_.frames;
  std::size_t len = n;
  std::memcpy(out, frame, n);
  bool hit = false;
  for (int i = 0; i < n_windows_; ++i) {
    Window& w = windows_[i];
    if (now_us < w.spec.from_us || now_us >= w.spec.until_us) continue;
    const bool due = w.seen % static_cast<std::uint32_t>(w.spec.every) == 0;
    ++w.seen;
    if (due && apply(w.spec, out, len)) {
      ++counters_.hits[static_cast<int>(w.spec.kind)];
      hit = true;
    }
  }
  if (hit) ++counters_.frames_hit;
  // The clean frame is what a later WrongSequence repeats.
  Frame& h = history_[history_head_];
  std::memcpy(h.bytes, frame, n);
  h.n = n;
  history_head_ = (history_head_ + 1) % kHistory;
  if (history_count_ < kHistory) ++history_count_;
  counters_.bytes_out += static_cast<std::uint32_t>(len);
  return len;
}

}  // namespace locopush::hal::sim
