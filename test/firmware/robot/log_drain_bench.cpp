// log_drain_bench [FILE]: how many rows per second the log's drain formats and writes, and
// CAN frames per second into candump lines. Rows as the firmware writes them while pushing;
// FILE (default /dev/null) is truncated and written. Prints figures; asserts nothing.
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "firmware/robot/log_drain.hpp"

using namespace locopush;

namespace {

loop::LogRow push_row(int i) {
  loop::LogRow r;
  const float s = 0.001f * static_cast<float>(i);
  r.t_us = 1000 * static_cast<std::int64_t>(i);
  r.mode = 4;
  r.contacts = 9;
  r.head_on_face = 1;
  r.stage1_status = i % 3 == 0 ? 0 : 255;
  r.stage2_status = 0;
  r.stage1_iterations = 7;
  r.stage2_iterations = 11;
  r.stage1_us = 412.5f;
  r.stage2_us = 233.1f;
  for (int k = 0; k < 3; ++k) {
    r.robot_p[k] = 0.3f * s + 0.01f * static_cast<float>(k);
    r.robot_rpy[k] = 0.0123f * static_cast<float>(k + 1);
    r.robot_v[k] = 0.29f - 0.001f * static_cast<float>(k);
    r.robot_ref_p[k] = 0.3f * s + 0.02f;
  }
  r.box_x = 0.48f + 0.3f * s;
  r.box_y = 0.00123f;
  r.box_yaw = -0.0021f;
  r.box_vx = 0.301f;
  r.ref_x = r.box_x + 0.003f;
  r.ref_speed = 0.3f;
  r.f_c = 14.72f;
  r.d = -0.0123f;
  for (int k = 0; k < 12; ++k) r.grf[k] = k % 3 == 2 ? 31.5f + static_cast<float>(k) : -1.234f;
  return r;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const char* file = argc > 1 ? argv[1] : "/dev/null";
  const int fd = ::open(file, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    std::perror(file);
    return 1;
  }
  static loop::LogRing<4096> ring;
  static robot::LogDrain drain;
  drain.attach(ring);
  robot::LogDrainConfig c;
  c.csv_fd = fd;
  drain.configure(c);
  constexpr int kRounds = 50;
  int n = 0;
  double busy = 0.0;
  for (int round = 0; round < kRounds; ++round) {
    for (int i = 0; i < 4096; ++i) ring.push(push_row(n++));
    const auto t0 = std::chrono::steady_clock::now();
    drain.drain_now();
    busy += seconds_since(t0);
  }
  const robot::LogDrainStats& s = drain.stats();
  std::printf("csv rows: %llu to %s in %.3f s: %.0f rows/s (%.1f MB/s, %.0f bytes a row); at 1 kHz the drain is "
              "busy %.2f %% of the time\n",
              static_cast<unsigned long long>(s.rows), file, busy, static_cast<double>(s.rows) / busy,
              static_cast<double>(s.bytes) / busy * 1e-6, static_cast<double>(s.bytes) / static_cast<double>(s.rows),
              100.0 * 1000.0 * busy / static_cast<double>(s.rows));

  static hal::CanLogRecord storage[16384];
  static hal::CanLog can(storage, 16384);
  static const char* names[5] = {"can0", "can1", "can2", "can3", "can4"};
  long frames = 0;
  busy = 0.0;
  for (int round = 0; round < 20; ++round) {
    for (int i = 0; i < 16384; ++i) {
      hal::CanFrame f;
      f.id = 0x141u + static_cast<std::uint32_t>(i % 3);
      f.dlc = 8;
      for (int b = 0; b < 8; ++b) f.data[b] = static_cast<std::uint8_t>(i * 7 + b);
      can.record(1000 * (i / 25), static_cast<std::uint8_t>(i % 5), f);
    }
    const auto t0 = std::chrono::steady_clock::now();
    frames += can.drain(fd, names, 5, 1700000000LL * 1000000, 1 << 20);
    busy += seconds_since(t0);
  }
  std::printf("candump lines: %ld in %.3f s: %.0f frames/s; at 25 frames a tick the drain is busy %.2f %% of the "
              "time\n",
              frames, busy, static_cast<double>(frames) / busy, 100.0 * 25000.0 * busy / static_cast<double>(frames));
  ::close(fd);
  return 0;
}
