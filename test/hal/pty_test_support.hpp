// A pseudo-terminal for the serial backend's tests (CppUTest checks inside).
#pragma once

#include <CppUTest/TestHarness.h>

#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

namespace locopush::testing {

/// A pseudo-terminal reached through a symlink, the way /dev/serial/by-id names a USB adapter:
/// after a hang-up a new pty can take the old name.
struct Pty {
  int master = -1;
  int slave = -1;
  std::string link;

  explicit Pty(const std::string& link_path) : link(link_path) { make(); }
  ~Pty() {
    close_pair();
    ::unlink(link.c_str());
  }
  void make() {
    char name[128];
    CHECK(::openpty(&master, &slave, name, nullptr, nullptr) == 0);
    struct termios tio;
    ::tcgetattr(slave, &tio);
    ::cfmakeraw(&tio);
    ::tcsetattr(slave, TCSANOW, &tio);
    ::unlink(link.c_str());
    CHECK(::symlink(name, link.c_str()) == 0);
  }
  void close_pair() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
    master = slave = -1;
  }
  void send(const std::vector<std::uint8_t>& bytes) {
    CHECK_EQUAL(static_cast<ssize_t>(bytes.size()), ::write(master, bytes.data(), bytes.size()));
  }
};

}  // namespace locopush::testing
