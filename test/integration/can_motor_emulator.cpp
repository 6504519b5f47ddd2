// can_motor_emulator IF0 IF1 IF2 IF3: the twelve emulated actuators (test/hal/can_emulator.hpp)
// answering on four real PF_CAN interfaces, as a process of its own, until SIGTERM.
#include "can_emulator.hpp"
#include "hal/can/socketcan.hpp"

#include <poll.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>

using namespace locopush;

namespace {
volatile std::sig_atomic_t stop = 0;
void on_signal(int) { stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 1 + hal::kNumLegs) {
    std::fprintf(stderr, "usage: can_motor_emulator IF0 IF1 IF2 IF3\n");
    return 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  hal::RawCanSocketOpener opener;
  const hal::CanIdFilter commands[] = {hal::exact_standard_id(1), hal::exact_standard_id(2),
                                       hal::exact_standard_id(3)};
  std::array<int, hal::kNumLegs> fds{};
  struct pollfd polls[hal::kNumLegs];
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    fds[leg] = opener.open(leg, argv[1 + leg], commands, 3);
    if (fds[leg] < 0) {
      std::perror(argv[1 + leg]);
      return 1;
    }
    polls[leg] = {fds[leg], POLLIN, 0};
  }
  testing::MotorEmulator motors(fds);
  long frames = 0;
  while (!stop) {
    if (::poll(polls, hal::kNumLegs, 100) > 0) frames += motors.serve();
  }
  std::printf("can_motor_emulator: %ld frames read, %d replies, %d foreign\n", frames,
              motors.replies_sent, motors.foreign_frames);
  return 0;
}
