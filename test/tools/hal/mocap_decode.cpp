// mocap_decode FILE: parses a captured serial byte stream (MAVLink v2) and prints one CSV line
// per accepted ATT_POS_MOCAP, values as received (NED, sender's clock), after a header line.
// The parser's counters go to stderr. FILE "-" reads standard input.
//
//   e.g. capture with `cat /dev/ttyUSB0 > capture.bin` (after `stty -F /dev/ttyUSB0 raw 921600`)
#include "hal/mocap/mavlink.hpp"
#include "mocap_csv.hpp"

#include <cstdio>
#include <cstring>

using namespace locopush;

int main(int argc, char** argv) {
  if (argc != 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr, "usage: mocap_decode FILE   (FILE '-' = stdin)\n");
    return 2;
  }
  std::FILE* in = std::strcmp(argv[1], "-") == 0 ? stdin : std::fopen(argv[1], "rb");
  if (in == nullptr) {
    std::perror(argv[1]);
    return 1;
  }
  hal::MavlinkParser parser;
  hal::AttPosMocap m;
  std::printf("%s\n", tools::kMocapCsvHeader);
  unsigned char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), in)) > 0) {
    for (std::size_t done = 0; done < n;) {
      done += parser.write(buf + done, n - done);
      while (parser.next(m) == hal::Status::Ok)
        std::printf("%s\n", tools::format_mocap_csv(m).c_str());
    }
  }
  if (in != stdin) std::fclose(in);
  const hal::MavlinkCounters& c = parser.counters();
  std::fprintf(stderr,
               "accepted %u, bad crc %u, bad length %u, bad header %u, unknown id %u, "
               "duplicates %u, out of order %u, stale time %u, non-finite %u, stream restarts %u, "
               "signed %u, garbage bytes %u\n",
               c.accepted, c.bad_crc, c.bad_length, c.bad_header, c.unknown_id, c.duplicates,
               c.out_of_order, c.stale_time, c.non_finite, c.stream_restarts, c.signed_frames,
               c.garbage_bytes);
  return 0;
}
