// mocap_send --tty DEV --csv FILE [--baud B] [--rate HZ] [--restamp]: streams the poses of a
// CSV (mocap_decode's format: sysid,compid,seq,time_usec,qw,qx,qy,qz,x,y,z, NED) as MAVLink v2
// ATT_POS_MOCAP frames to a serial port, to try the link without the mocap system.
//   --baud B    line rate if DEV is a tty (default 921600)
//   --rate HZ   frames per second (default 200: two bodies at 100 Hz); 0 = as fast as possible
//   --restamp   replace time_usec by this machine's monotonic clock at sending
// DEV may also be a plain file (for tests): it is then created and written without termios.
#include "hal/mocap/mavlink.hpp"
#include "mocap_csv.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>

using namespace locopush;

namespace {

struct Options {
  const char* tty = nullptr;
  const char* csv = nullptr;
  int baud = 921600;
  double rate_hz = 200.0;
  bool restamp = false;
};

bool parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--tty" && has_value) {
      o.tty = argv[++i];
    } else if (a == "--csv" && has_value) {
      o.csv = argv[++i];
    } else if (a == "--baud" && has_value) {
      o.baud = std::atoi(argv[++i]);
    } else if (a == "--rate" && has_value) {
      o.rate_hz = std::atof(argv[++i]);
    } else if (a == "--restamp") {
      o.restamp = true;
    } else {
      return false;
    }
  }
  return o.tty != nullptr && o.csv != nullptr && o.rate_hz >= 0.0;
}

bool speed_of(int baud, speed_t& s) {
  switch (baud) {
    case 9600: s = B9600; return true;
    case 19200: s = B19200; return true;
    case 38400: s = B38400; return true;
    case 57600: s = B57600; return true;
    case 115200: s = B115200; return true;
    case 230400: s = B230400; return true;
    case 460800: s = B460800; return true;
    case 500000: s = B500000; return true;
    case 921600: s = B921600; return true;
    case 1000000: s = B1000000; return true;
    case 1500000: s = B1500000; return true;
    case 2000000: s = B2000000; return true;
    case 3000000: s = B3000000; return true;
    case 4000000: s = B4000000; return true;
    default: return false;
  }
}

bool make_raw(int fd, int baud) {
  struct termios tio;
  speed_t s;
  if (!speed_of(baud, s) || ::tcgetattr(fd, &tio) != 0) return false;
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  return ::cfsetispeed(&tio, s) == 0 && ::cfsetospeed(&tio, s) == 0 &&
         ::tcsetattr(fd, TCSANOW, &tio) == 0;
}

std::int64_t monotonic_ns() {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t) {
  struct timespec ts = {static_cast<time_t>(t / 1000000000), static_cast<long>(t % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

bool write_all(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse_args(argc, argv, o)) {
    std::fprintf(stderr,
                 "usage: mocap_send --tty DEV --csv FILE [--baud B] [--rate HZ] [--restamp]\n");
    return 2;
  }
  std::ifstream csv(o.csv);
  if (!csv) {
    std::perror(o.csv);
    return 1;
  }
  // O_TRUNC empties a plain file and is ignored for a tty.
  const int fd = ::open(o.tty, O_WRONLY | O_NOCTTY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    std::perror(o.tty);
    return 1;
  }
  if (::isatty(fd) && !make_raw(fd, o.baud)) {
    std::fprintf(stderr, "mocap_send: cannot set %s to raw mode at %d baud\n", o.tty, o.baud);
    return 1;
  }
  const std::int64_t period_ns = o.rate_hz > 0.0 ? static_cast<std::int64_t>(1e9 / o.rate_hz) : 0;
  const std::int64_t start_ns = monotonic_ns();
  std::int64_t next_ns = start_ns;
  long sent = 0, skipped = 0;
  std::string line;
  hal::AttPosMocap m;
  std::uint8_t frame[hal::kMavlinkMaxFrame];
  while (std::getline(csv, line)) {
    if (!tools::parse_mocap_csv(line, m)) {
      const bool comment = line.empty() || line[0] == '#' || line.rfind("sysid", 0) == 0;
      skipped += comment ? 0 : 1;
      continue;
    }
    if (period_ns > 0) {
      sleep_until_ns(next_ns);
      next_ns += period_ns;
    }
    if (o.restamp) m.time_usec = static_cast<std::uint64_t>((monotonic_ns() - start_ns) / 1000);
    const std::size_t n = hal::encode_att_pos_mocap(m, frame, sizeof(frame));
    if (!write_all(fd, frame, n)) {
      std::perror(o.tty);
      return 1;
    }
    ++sent;
  }
  ::close(fd);
  std::fprintf(stderr, "mocap_send: %ld frames sent, %ld malformed lines skipped\n", sent, skipped);
  return skipped == 0 ? 0 : 1;
}
