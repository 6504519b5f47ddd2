// A corruption injector for byte streams of frames (the simulated mocap link's MAVLink frames):
// bit flips, lost and inserted bytes, garbage bursts, truncated frames, a bad CRC and frames
// repeated out of sequence, each active over a window of time. Pure and deterministic: its
// random numbers come from a seeded xorshift generator, so a run can be repeated exactly.
#pragma once

#include "hal/mocap/mavlink.hpp"
#include "hal/status.hpp"
#include "hal/types.hpp"

#include <cstddef>
#include <cstdint>

namespace locopush::hal::sim {

enum class ByteFault : std::uint8_t {
  BitFlips,       ///< `amount` random bits of the frame inverted
  DropBytes,      ///< `amount` random bytes of the frame lost
  InsertBytes,    ///< `amount` random bytes inserted at random places in the frame
  GarbageBurst,   ///< `amount` random bytes, one of them a false 0xFD magic, before the frame
  Truncate,       ///< the frame's last `amount` bytes lost (at least its magic stays)
  BadCrc,         ///< the frame's CRC inverted (MAVLink v2 framing)
  WrongSequence,  ///< the frame sent `amount` frames earlier repeated before this one
};
inline constexpr int kByteFaultKinds = 7;
const char* to_string(ByteFault f);

/// One fault over the frames sent in [from_us, until_us).
struct ByteFaultWindow {
  ByteFault kind = ByteFault::BitFlips;
  TimeUs from_us = 0;
  TimeUs until_us = 0;
  int amount = 1;  ///< bits, bytes or frames back, by kind (1 .. FrameCorruptor::kMaxAmount)
  int every = 1;   ///< one frame in `every` within the window (1: every frame)
};

struct ByteFaultCounters {
  std::uint32_t frames = 0;                     ///< frames passed in
  std::uint32_t frames_hit = 0;                 ///< frames at least one window changed
  std::uint32_t hits[kByteFaultKinds] = {};     ///< per kind, frames it changed
  std::uint32_t bytes_out = 0;                  ///< bytes put on the wire
};

class FrameCorruptor {
 public:
  static constexpr int kMaxWindows = 16;
  static constexpr int kHistory = 8;  ///< frames kept for WrongSequence
  static constexpr int kMaxAmount = 64;
  static constexpr std::size_t kMaxFrame = kMavlinkMaxFrame;
  /// Room `pass` needs for its output: a repeated frame, the frame, a burst, inserted bytes.
  static constexpr std::size_t kMaxOutput = 2 * kMaxFrame + 2 * kMaxAmount;

  explicit FrameCorruptor(std::uint32_t seed = 1) { reseed(seed); }
  void reseed(std::uint32_t seed) { state_ = seed != 0 ? seed : 0x9E3779B9u; }

  /// Ok, or BadConfig (nothing added) when all kMaxWindows are taken or the window is
  /// malformed (until_us < from_us, amount outside 1..kMaxAmount, every < 1).
  Status add(const ByteFaultWindow& w);
  void clear() { n_windows_ = 0; }
  /// True when a window covers `now_us`.
  bool active(TimeUs now_us) const;

  /// One frame of `n` bytes (n <= kMaxFrame) sent at `now_us`: writes the bytes that reach
  /// the wire to `out` (kMaxOutput bytes of room) and returns how many. A longer frame
  /// passes untouched up to kMaxFrame bytes.
  std::size_t pass(TimeUs now_us, const std::uint8_t* frame, std::size_t n, std::uint8_t* out);

  const ByteFaultCounters& counters() const { return counters_; }

 private:
  struct Window {
    ByteFaultWindow spec;
    std::uint32_t seen = 0;  ///< frames inside the window so far
  };
  struct Frame {
    std::uint8_t bytes[kMaxFrame] = {};
    std::size_t n = 0;
  };

  std::uint32_t next_random();
  std::uint32_t below(std::uint32_t n) { return n == 0 ? 0 : next_random() % n; }
  bool insert(std::uint8_t* buf, std::size_t& len, std::size_t at, const std::uint8_t* bytes,
              std::size_t k);
  bool apply(const ByteFaultWindow& w, std::uint8_t* buf, std::size_t& len);

  Window windows_[kMaxWindows];
  int n_windows_ = 0;
  Frame history_[kHistory];
  int history_head_ = 0;  ///< where the next frame goes
  int history_count_ = 0;
  std::uint32_t state_ = 1;
  ByteFaultCounters counters_;
};

}  // namespace locopush::hal::sim
