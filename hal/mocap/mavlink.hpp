// MAVLink v2 framing for the motion-capture link, and the one message the firmware reads,
// ATT_POS_MOCAP (id 138). Pure: bytes in, messages out (and back, for tests and tools).
//
// Frame: 0xFD, len, incompat_flags, compat_flags, seq, sysid, compid, msgid (24 bit LE),
// payload[len] (trailing zero bytes trimmed by the sender), crc (16 bit LE), and, if
// incompat_flags & 0x01, a 13-byte signature (link id, 48-bit timestamp, 48-bit signature)
// which is skipped, not checked. The CRC is X.25 (MCRF4XX, seed 0xFFFF) over everything
// after the magic up to the payload's end, then over the message's CRC_EXTRA byte.
//
// ATT_POS_MOCAP payload (little endian): uint64 time_usec @0, float q[4] (w, x, y, z) @8,
// float x @24, y @28, z @32 (NED, metres), float covariance[21] @36 (extension, ignored).
#pragma once

#include "hal/status.hpp"

#include <cstddef>
#include <cstdint>

namespace locopush::hal {

constexpr std::uint8_t kMavlinkV2Magic = 0xFD;
constexpr std::uint8_t kMavlinkSignedFlag = 0x01;
constexpr std::size_t kMavlinkHeaderLength = 10;  ///< magic byte included; payload starts here
constexpr std::size_t kMavlinkSignatureLength = 13;
constexpr std::size_t kMavlinkMaxFrame = kMavlinkHeaderLength + 255 + 2 + kMavlinkSignatureLength;

constexpr std::uint32_t kAttPosMocapId = 138;
constexpr std::uint8_t kAttPosMocapCrcExtra = 109;
constexpr std::uint8_t kAttPosMocapMaxLength = 120;  ///< with the covariance extension

/// X.25 / MCRF4XX CRC, one byte at a time. Start from 0xFFFF.
std::uint16_t crc_x25(std::uint16_t crc, std::uint8_t byte);
std::uint16_t crc_x25(std::uint16_t crc, const std::uint8_t* data, std::size_t n);

/// ATT_POS_MOCAP as received: sender's ids, NED, the sender's float precision.
struct AttPosMocap {
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint8_t seq = 0;
  std::uint64_t time_usec = 0;            ///< sender's clock
  float q[4] = {1.0f, 0.0f, 0.0f, 0.0f};  ///< w, x, y, z; body (FRD) to NED
  float x = 0.0f, y = 0.0f, z = 0.0f;     ///< NED [m]
};

struct MavlinkFrameHeader {
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
};

/// Writes one MAVLink v2 frame (payload's trailing zeros trimmed, at least one byte kept)
/// and returns its length, or 0 if `out_size` is too small or `len` > 255. With
/// `signature` (13 bytes) the signed flag is set and the bytes are appended as they are.
std::size_t encode_mavlink_v2(const MavlinkFrameHeader& h, std::uint32_t msgid,
                              std::uint8_t crc_extra, const std::uint8_t* payload, std::size_t len,
                              const std::uint8_t* signature, std::uint8_t* out,
                              std::size_t out_size);

/// ATT_POS_MOCAP as a frame (ids and seq from `m`); length as encode_mavlink_v2.
std::size_t encode_att_pos_mocap(const AttPosMocap& m, std::uint8_t* out, std::size_t out_size,
                                 const std::uint8_t* signature = nullptr);

/// What the parser has seen. Monotonic.
struct MavlinkCounters {
  std::uint32_t accepted = 0;
  std::uint32_t bad_crc = 0;
  std::uint32_t bad_length = 0;       ///< ATT_POS_MOCAP longer than 120 bytes
  std::uint32_t bad_header = 0;       ///< unknown incompat_flags
  std::uint32_t unknown_id = 0;       ///< other messages, skipped by their length
  std::uint32_t duplicates = 0;       ///< same seq as the last frame of that (sysid, compid)
  std::uint32_t out_of_order = 0;     ///< seq behind the last one of that (sysid, compid)
  std::uint32_t stale_time = 0;       ///< time_usec not after the last one of that stream
  std::uint32_t non_finite = 0;       ///< NaN or Inf in q or x, y, z
  std::uint32_t stream_restarts = 0;  ///< a stream re-adopted after kRestartAfterRejects
  std::uint32_t signed_frames = 0;    ///< signature present (skipped)
  std::uint32_t garbage_bytes = 0;    ///< bytes skipped while looking for a frame
  std::uint32_t overflow_bytes = 0;   ///< bytes refused by write() (buffer full)
};

/// Byte stream to ATT_POS_MOCAP messages. write() the bytes as they come, then call next()
/// until NoData. Bytes of a rejected frame are scanned again for a magic byte, so a frame
/// hidden behind a false start (garbage that contains 0xFD) is still found.
class MavlinkParser {
 public:
  /// A stream that rejected this many frames in a row starts afresh (sender restarted).
  static constexpr std::uint32_t kRestartAfterRejects = 10;
  static constexpr std::size_t kBufferSize = 1024;
  static constexpr int kMaxStreams = 8;

  /// Copies up to space() bytes; returns how many (the rest are counted in overflow_bytes).
  std::size_t write(const std::uint8_t* data, std::size_t n);
  std::size_t space() const { return kBufferSize - (end_ - start_); }

  /// Forgets the buffered bytes (after a hang-up); counters and streams stay.
  void drop_buffered() {
    start_ = pos_ = end_ = 0;
    state_ = State::Magic;
  }

  /// Ok and one accepted message, or NoData when the buffered bytes hold no further one.
  Status next(AttPosMocap& out);

  const MavlinkCounters& counters() const { return counters_; }

 private:
  enum class State : std::uint8_t { Magic, Header, Body };
  struct Stream {
    bool used = false;
    std::uint8_t sysid = 0, compid = 0, last_seq = 0;
    std::uint64_t last_time_usec = 0;
    std::uint32_t rejects_in_row = 0;
    std::uint32_t touched = 0;
  };

  bool header_complete();                 // false: not a frame, rescan
  bool frame_complete(AttPosMocap& out);  // true: accepted
  void rescan();
  bool in_order(const AttPosMocap& m);
  Stream& stream_of(std::uint8_t sysid, std::uint8_t compid);

  std::uint8_t buf_[kBufferSize] = {};
  std::size_t start_ = 0;  ///< first byte of the frame being read (or of unread bytes)
  std::size_t pos_ = 0;    ///< next byte to look at
  std::size_t end_ = 0;    ///< one past the last buffered byte
  State state_ = State::Magic;
  std::size_t frame_length_ = 0;
  std::uint8_t payload_length_ = 0;
  std::uint32_t msgid_ = 0;
  Stream streams_[kMaxStreams];
  std::uint32_t clock_ = 0;  ///< counts accepted frames, for the streams' LRU
  MavlinkCounters counters_;
};

}  // namespace locopush::hal
