// The MAVLink v2 parser and encoder: independently computed frames, trimming, signatures,
// resynchronisation, and every rejection counter.
#include "hal/mocap/mavlink.hpp"

#include "mavlink_test_support.hpp"

#include <CppUTest/TestHarness.h>

#include <cstring>
#include <limits>
#include <vector>

using namespace locopush::hal;
using locopush::testing::append;
using locopush::testing::frame_bytes;
using locopush::testing::mocap;

namespace {

// Both frames were computed once by a standalone Python 3 script (struct.pack('<Q4f3f', ...),
// its own bitwise X.25 CRC, CRC_EXTRA 109, trailing zeros trimmed), not by this code base:
// seq 7, sys 1, comp 1, time_usec 1234567, q (1, 0, 0, 0), x 1.5, y -2.25, z -0.5.
const std::vector<std::uint8_t> kPythonFrame = {
    0xFD, 0x24, 0x00, 0x00, 0x07, 0x01, 0x01, 0x8A, 0x00, 0x00, 0x87, 0xD6, 0x12, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x10, 0xC0, 0x00, 0x00, 0x00, 0xBF, 0xBB, 0xE3};
// seq 8, sys 1, comp 2, time_usec 20000, q (1, 0, 0, 0), x = y = z = 0: the payload is trimmed
// to 12 bytes (time and qw), everything after qw is zero.
const std::vector<std::uint8_t> kPythonTrimmedFrame = {
    0xFD, 0x0C, 0x00, 0x00, 0x08, 0x01, 0x02, 0x8A, 0x00, 0x00, 0x20, 0x4E,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F, 0x83, 0x96};

}  // namespace

TEST_GROUP(Mavlink) {
  MavlinkParser parser;
  AttPosMocap out;

  void feed(const std::vector<std::uint8_t>& bytes) {
    CHECK_EQUAL(bytes.size(), parser.write(bytes.data(), bytes.size()));
  }
  int count_accepted() {
    int n = 0;
    while (parser.next(out) == Status::Ok) ++n;
    return n;
  }
};

TEST(Mavlink, CrcMatchesTheCatalogueCheckValue) {
  // CRC-16/MCRF4XX of "123456789" is 0x6F91 (Greg Cook's CRC catalogue).
  const char* check = "123456789";
  UNSIGNED_LONGS_EQUAL(0x6F91, crc_x25(0xFFFF, reinterpret_cast<const std::uint8_t*>(check), 9));
}

TEST(Mavlink, ParsesAFrameComputedIndependently) {
  feed(kPythonFrame);
  CHECK(parser.next(out) == Status::Ok);
  UNSIGNED_LONGS_EQUAL(7, out.seq);
  UNSIGNED_LONGS_EQUAL(1, out.sysid);
  UNSIGNED_LONGS_EQUAL(1, out.compid);
  CHECK(out.time_usec == 1234567u);
  CHECK(out.q[0] == 1.0f && out.q[1] == 0.0f && out.q[2] == 0.0f && out.q[3] == 0.0f);
  CHECK(out.x == 1.5f && out.y == -2.25f && out.z == -0.5f);
  CHECK(parser.next(out) == Status::NoData);
  UNSIGNED_LONGS_EQUAL(1, parser.counters().accepted);
}

TEST(Mavlink, ZeroFillsATrimmedPayload) {
  feed(kPythonTrimmedFrame);
  CHECK(parser.next(out) == Status::Ok);
  UNSIGNED_LONGS_EQUAL(2, out.compid);
  CHECK(out.time_usec == 20000u);
  CHECK(out.q[0] == 1.0f && out.x == 0.0f && out.y == 0.0f && out.z == 0.0f);
}

TEST(Mavlink, EncoderWritesTheSameBytesAsTheIndependentScript) {
  AttPosMocap m = mocap(1, 7, 1234567, 1.5f, -2.25f, -0.5f);
  CHECK(frame_bytes(m) == kPythonFrame);
  m = mocap(2, 8, 20000, 0.0f, 0.0f, 0.0f);
  CHECK(frame_bytes(m) == kPythonTrimmedFrame);
}

TEST(Mavlink, RoundTripsThroughTheEncoder) {
  AttPosMocap m = mocap(2, 200, 0x0123456789ABCDEFull, -3.5f, 1e-3f, 7.25f);
  m.q[0] = 0.5f;
  m.q[1] = -0.5f;
  m.q[2] = 0.5f;
  m.q[3] = -0.5f;
  feed(frame_bytes(m));
  CHECK(parser.next(out) == Status::Ok);
  CHECK(std::memcmp(&m.q, &out.q, sizeof(m.q)) == 0);
  CHECK(out.time_usec == m.time_usec && out.x == m.x && out.y == m.y && out.z == m.z);
  UNSIGNED_LONGS_EQUAL(200, out.seq);
}

TEST(Mavlink, AcceptsTheFullLengthWithTheCovarianceExtension) {
  std::uint8_t payload[kAttPosMocapMaxLength] = {};
  payload[0] = 1;                             // time_usec = 1
  payload[kAttPosMocapMaxLength - 1] = 0x3F;  // last covariance float non-zero: no trimming
  std::uint8_t frame[kMavlinkMaxFrame];
  const std::size_t n = encode_mavlink_v2({1, 1, 1}, kAttPosMocapId, kAttPosMocapCrcExtra, payload,
                                          sizeof(payload), nullptr, frame, sizeof(frame));
  UNSIGNED_LONGS_EQUAL(kMavlinkHeaderLength + 120 + 2, n);
  parser.write(frame, n);
  CHECK(parser.next(out) == Status::Ok);
}

TEST(Mavlink, SkipsTheSignatureOfSignedFrames) {
  const std::uint8_t signature[kMavlinkSignatureLength] = {0x01, 0xFD, 0xFD, 0xFD, 0, 0,   0,
                                                           0xFD, 0x24, 0,    0,    0, 0xFD};
  std::vector<std::uint8_t> bytes = frame_bytes(mocap(1, 1, 100), signature);
  append(bytes, frame_bytes(mocap(1, 2, 200)));
  feed(bytes);
  CHECK(parser.next(out) == Status::Ok);
  UNSIGNED_LONGS_EQUAL(1, out.seq);
  CHECK(parser.next(out) == Status::Ok);
  UNSIGNED_LONGS_EQUAL(2, out.seq);
  UNSIGNED_LONGS_EQUAL(1, parser.counters().signed_frames);
  UNSIGNED_LONGS_EQUAL(0, parser.counters().garbage_bytes);
}

TEST(Mavlink, TakesFramesSplitIntoSingleBytes) {
  const std::vector<std::uint8_t> bytes = frame_bytes(mocap(1, 1, 100));
  int accepted = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    parser.write(&bytes[i], 1);
    const bool last = i + 1 == bytes.size();
    const Status s = parser.next(out);
    CHECK(s == (last ? Status::Ok : Status::NoData));
    accepted += s == Status::Ok;
  }
  LONGS_EQUAL(1, accepted);
}

TEST(Mavlink, TakesManyConcatenatedFrames) {
  std::vector<std::uint8_t> bytes;
  for (int i = 1; i <= 15; ++i) append(bytes, frame_bytes(mocap(1 + i % 2, i, 1000 * i)));
  feed(bytes);
  LONGS_EQUAL(15, count_accepted());
}

TEST(Mavlink, ResynchronisesAfterGarbage) {
  std::vector<std::uint8_t> bytes = {0x00, 0x13, 0xFD, 0xFE, 0x55, 0xFD, 0x01};
  append(bytes, frame_bytes(mocap(1, 1, 100)));
  feed(bytes);
  LONGS_EQUAL(1, count_accepted());
  CHECK(parser.counters().garbage_bytes >= 5);
}

// A false start whose "header" announces an ATT_POS_MOCAP long enough to swallow the next real
// frame: its CRC fails, the bytes after the false magic are scanned again, and both real
// frames are found.
TEST(Mavlink, FindsAFrameHiddenBehindAFalseStart) {
  std::vector<std::uint8_t> bytes = {0xFD, 40, 0, 0, 0, 0, 0, 0x8A, 0, 0};
  append(bytes, frame_bytes(mocap(1, 1, 100)));
  append(bytes, frame_bytes(mocap(1, 2, 200)));
  feed(bytes);
  LONGS_EQUAL(2, count_accepted());
  UNSIGNED_LONGS_EQUAL(1, parser.counters().bad_crc);
}

TEST(Mavlink, RejectsABadCrcAndKeepsTheNextFrame) {
  std::vector<std::uint8_t> bytes = frame_bytes(mocap(1, 1, 100));
  bytes[20] ^= 0x01;
  append(bytes, frame_bytes(mocap(1, 2, 200)));
  feed(bytes);
  LONGS_EQUAL(1, count_accepted());
  UNSIGNED_LONGS_EQUAL(2, out.seq);
  UNSIGNED_LONGS_EQUAL(1, parser.counters().bad_crc);
}

TEST(Mavlink, RejectsAnAttPosMocapLongerThanItsMaximum) {
  std::uint8_t payload[121] = {};
  payload[120] = 1;
  std::uint8_t frame[kMavlinkMaxFrame];
  const std::size_t n = encode_mavlink_v2({1, 1, 1}, kAttPosMocapId, kAttPosMocapCrcExtra, payload,
                                          sizeof(payload), nullptr, frame, sizeof(frame));
  std::vector<std::uint8_t> bytes(frame, frame + n);
  append(bytes, frame_bytes(mocap(1, 2, 200)));
  feed(bytes);
  LONGS_EQUAL(1, count_accepted());
  UNSIGNED_LONGS_EQUAL(1, parser.counters().bad_length);
}

TEST(Mavlink, SkipsUnknownMessagesByTheirLength) {
  // HEARTBEAT (id 0, CRC_EXTRA 50) whose payload is full of magic bytes.
  const std::uint8_t heartbeat[9] = {0xFD, 0xFD, 0xFD, 0xFD, 0x06, 0x08, 0xFD, 0x03, 0x03};
  std::uint8_t frame[kMavlinkMaxFrame];
  const std::size_t n = encode_mavlink_v2({1, 1, 1}, 0, 50, heartbeat, sizeof(heartbeat), nullptr,
                                          frame, sizeof(frame));
  std::vector<std::uint8_t> bytes(frame, frame + n);
  append(bytes, frame_bytes(mocap(1, 2, 200)));
  feed(bytes);
  LONGS_EQUAL(1, count_accepted());
  UNSIGNED_LONGS_EQUAL(1, parser.counters().unknown_id);
  UNSIGNED_LONGS_EQUAL(0, parser.counters().garbage_bytes);
}

TEST(Mavlink, RejectsUnknownIncompatibilityFlags) {
  std::vector<std::uint8_t> bytes = frame_bytes(mocap(1, 1, 100));
  bytes[2] = 0x02;
  feed(bytes);
  LONGS_EQUAL(0, count_accepted());
  UNSIGNED_LONGS_EQUAL(1, parser.counters().bad_header);
}

TEST(Mavlink, RejectsDuplicateAndOutOfOrderSequencesPerStream) {
  std::vector<std::uint8_t> bytes;
  append(bytes, frame_bytes(mocap(1, 5, 500)));
  append(bytes, frame_bytes(mocap(1, 5, 600)));  // duplicate seq
  append(bytes, frame_bytes(mocap(1, 4, 700)));  // behind
  append(bytes, frame_bytes(mocap(2, 4, 700)));  // the other body: its own stream
  append(bytes, frame_bytes(mocap(1, 6, 800)));
  feed(bytes);
  LONGS_EQUAL(3, count_accepted());
  UNSIGNED_LONGS_EQUAL(1, parser.counters().duplicates);
  UNSIGNED_LONGS_EQUAL(1, parser.counters().out_of_order);
}

TEST(Mavlink, AcceptsTheSequenceWrappingAround) {
  std::vector<std::uint8_t> bytes;
  append(bytes, frame_bytes(mocap(1, 254, 100)));
  append(bytes, frame_bytes(mocap(1, 255, 200)));
  append(bytes, frame_bytes(mocap(1, 0, 300)));
  append(bytes, frame_bytes(mocap(1, 1, 400)));
  feed(bytes);
  LONGS_EQUAL(4, count_accepted());
}

TEST(Mavlink, RejectsStaleTimestamps) {
  std::vector<std::uint8_t> bytes;
  append(bytes, frame_bytes(mocap(1, 1, 1000)));
  append(bytes, frame_bytes(mocap(1, 2, 1000)));  // time did not advance
  append(bytes, frame_bytes(mocap(1, 3, 900)));   // went back
  append(bytes, frame_bytes(mocap(1, 4, 1100)));
  feed(bytes);
  LONGS_EQUAL(2, count_accepted());
  UNSIGNED_LONGS_EQUAL(2, parser.counters().stale_time);
}

TEST(Mavlink, ReadoptsAStreamWhoseSenderRestarted) {
  std::vector<std::uint8_t> bytes;
  append(bytes, frame_bytes(mocap(1, 100, 5000000)));
  for (int i = 0; i < 12; ++i) append(bytes, frame_bytes(mocap(1, i, 1000 * (i + 1))));
  feed(bytes);
  // 100 accepted; seq 0..8 rejected (9 in a row); seq 9 is the 10th: adopted; 10, 11 follow.
  LONGS_EQUAL(4, count_accepted());
  UNSIGNED_LONGS_EQUAL(1, parser.counters().stream_restarts);
  UNSIGNED_LONGS_EQUAL(11, out.seq);
}

TEST(Mavlink, RejectsNonFiniteValues) {
  AttPosMocap m = mocap(1, 1, 100);
  m.y = std::numeric_limits<float>::quiet_NaN();
  std::vector<std::uint8_t> bytes = frame_bytes(m);
  m = mocap(1, 2, 200);
  m.q[2] = std::numeric_limits<float>::infinity();
  append(bytes, frame_bytes(m));
  feed(bytes);
  LONGS_EQUAL(0, count_accepted());
  UNSIGNED_LONGS_EQUAL(2, parser.counters().non_finite);
}

TEST(Mavlink, WaitsForTheRestOfATruncatedFrame) {
  const std::vector<std::uint8_t> bytes = frame_bytes(mocap(1, 1, 100));
  parser.write(bytes.data(), 30);
  CHECK(parser.next(out) == Status::NoData);
  parser.write(bytes.data() + 30, bytes.size() - 30);
  CHECK(parser.next(out) == Status::Ok);
}

TEST(Mavlink, CountsBytesThatDoNotFitTheBuffer) {
  std::vector<std::uint8_t> junk(MavlinkParser::kBufferSize + 10, 0x00);
  UNSIGNED_LONGS_EQUAL(MavlinkParser::kBufferSize, parser.write(junk.data(), junk.size()));
  UNSIGNED_LONGS_EQUAL(10, parser.counters().overflow_bytes);
  CHECK(parser.next(out) == Status::NoData);
  UNSIGNED_LONGS_EQUAL(MavlinkParser::kBufferSize, parser.space());
}
