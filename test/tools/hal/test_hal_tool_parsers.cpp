// The host tools' parsers: candump -l lines and the mocap CSV.
#include "candump_log.hpp"
#include "mocap_csv.hpp"

#include <CppUTest/TestHarness.h>

using namespace locopush;
using tools::CandumpRecord;
using tools::parse_candump_line;

TEST_GROUP(CandumpLog) { CandumpRecord r; };

TEST(CandumpLog, ReadsAStandardFrame) {
  CHECK_TRUE(parse_candump_line("(1700000000.123456) can0 123#DEADBEEF\n", r));
  CHECK(r.time_us == 1700000000123456LL);
  STRCMP_EQUAL("can0", r.bus.c_str());
  UNSIGNED_LONGS_EQUAL(0x123, r.frame.id);
  UNSIGNED_LONGS_EQUAL(4, r.frame.dlc);
  UNSIGNED_LONGS_EQUAL(0xEF, r.frame.data[3]);
}

TEST(CandumpLog, ReadsEmptyRemoteExtendedAndErrorFrames) {
  CHECK_TRUE(parse_candump_line("(0.000001) vcan3 001#", r));
  UNSIGNED_LONGS_EQUAL(0, r.frame.dlc);
  CHECK_TRUE(parse_candump_line("(0.000001) can0 7FF#R", r));
  UNSIGNED_LONGS_EQUAL(0x7FF | hal::kCanRtrFlag, r.frame.id);
  CHECK_TRUE(parse_candump_line("(0.000001) can0 1ABCDEF0#11", r));
  UNSIGNED_LONGS_EQUAL(0x1ABCDEF0 | hal::kCanEffFlag, r.frame.id);
  CHECK_TRUE(parse_candump_line("(0.000001) can0 20000040#0000000000000000", r));
  UNSIGNED_LONGS_EQUAL(hal::kCanErrFlag | 0x40, r.frame.id);
}

TEST(CandumpLog, RefusesMalformedLines) {
  const char* bad[] = {"",
                       "hello",
                       "(1.5) can0 123#00",  // microseconds need six digits
                       "(1.000000)can0 123#00",
                       "(1.000000) can0 1234#00",  // neither 3 nor 8 digits
                       "(1.000000) can0 800#00",   // beyond 11 bits
                       "(1.000000) can0 123#0",    // half a byte
                       "(1.000000) can0 123#001122334455667788",
                       "(1.000000) can0 123##1DEAD",  // CAN FD
                       "(1.000000) can0 123#G0",
                       "(1.000000) can0 123",
                       "(1.000000) a_name_of_17_chars 123#00",  // longer than any interface name
                       "(1.000000) ca\tn 123#00"};
  for (const char* line : bad) CHECK_FALSE_TEXT(parse_candump_line(line, r), line);
}

TEST_GROUP(MocapCsv){};

TEST(MocapCsv, RoundTripsAPoseExactly) {
  hal::AttPosMocap m;
  m.sysid = 1;
  m.compid = 2;
  m.seq = 250;
  m.time_usec = 123456789012ULL;
  m.q[0] = 0.1f;
  m.q[1] = -0.7f;
  m.q[2] = 0.3f;
  m.q[3] = 1e-7f;
  m.x = 3.14159f;
  m.y = -2.5f;
  m.z = -0.3f;
  hal::AttPosMocap back;
  CHECK_TRUE(tools::parse_mocap_csv(tools::format_mocap_csv(m), back));
  CHECK(back.seq == 250 && back.compid == 2 && back.time_usec == m.time_usec);
  for (int i = 0; i < 4; ++i) CHECK(back.q[i] == m.q[i]);
  CHECK(back.x == m.x && back.y == m.y && back.z == m.z);
}

TEST(MocapCsv, SkipsHeaderCommentsAndMalformedRows) {
  hal::AttPosMocap m;
  CHECK_FALSE(tools::parse_mocap_csv(tools::kMocapCsvHeader, m));
  CHECK_FALSE(tools::parse_mocap_csv("# comment", m));
  CHECK_FALSE(tools::parse_mocap_csv("", m));
  CHECK_FALSE(tools::parse_mocap_csv("1,2,3,4,1,0,0,0,1,2", m));      // a value short
  CHECK_FALSE(tools::parse_mocap_csv("1,300,3,4,1,0,0,0,1,2,3", m));  // compid > 255
  CHECK_FALSE(tools::parse_mocap_csv("1,2,3,4,1,0,0,0,1,2,3,9", m));  // one too many
  CHECK_TRUE(tools::parse_mocap_csv("1,2,3,4,1,0,0,0,1,2,3\r\n", m));
}
