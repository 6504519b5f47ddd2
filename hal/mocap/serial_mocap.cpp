#include "hal/mocap/serial_mocap.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>
#include <cerrno>

namespace locopush::hal {

namespace {

constexpr std::size_t kChunk = 256;  // bytes per read()
constexpr int kMaxReadsPerCall = 4;  // at most 1 KiB taken from the tty per read() call

bool baud_constant(int baud, speed_t& speed) {
  struct Rate {
    int baud;
    speed_t speed;
  };
  constexpr Rate kRates[] = {
      {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
      {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
      {921600, B921600},   {1000000, B1000000}, {1500000, B1500000}, {2000000, B2000000},
      {3000000, B3000000}, {4000000, B4000000},
  };
  for (const Rate& r : kRates) {
    if (r.baud == baud) {
      speed = r.speed;
      return true;
    }
  }
  return false;
}

MocapDecoderConfig decoder_config(const SerialMocapConfig& c) {
  MocapDecoderConfig d;
  d.bodies = c.bodies;
  d.stale_after_us = c.stale_after_us;
  d.transport_latency_us = c.transport_latency_us;
  return d;
}

}  // namespace

SerialMocap::SerialMocap(const SerialMocapConfig& config, const Clock& clock)
    : config_(config), clock_(clock), decoder_(decoder_config(config)) {}

Status SerialMocap::open() {
  const TimeUs now = clock_.now_us();
  decoder_.start(now);
  return open_device(now);
}

Status SerialMocap::open_device(TimeUs now) {
  last_open_attempt_us_ = now;
  speed_t speed;
  if (config_.path == nullptr || !baud_constant(config_.baud, speed)) return Status::BadConfig;
  const int fd = ::open(config_.path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Status::Closed;
  struct termios tio;
  bool ok = ::tcgetattr(fd, &tio) == 0;
  if (ok) {
    ::cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cc[VMIN] = 1;
    tio.c_cc[VTIME] = 0;
    ok = ::cfsetispeed(&tio, speed) == 0 && ::cfsetospeed(&tio, speed) == 0 &&
         ::tcsetattr(fd, TCSANOW, &tio) == 0;
  }
  if (!ok) {
    ::close(fd);
    return Status::Closed;
  }
  ::tcflush(fd, TCIFLUSH);  // bytes from before we listened are of no use
  fd_ = fd;
  return Status::Ok;
}

void SerialMocap::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SerialMocap::hang_up(TimeUs now) {
  close();
  ++hangups_;
  ++stats_.device_errors;
  last_open_attempt_us_ = now;  // the first reopen waits one interval
  decoder_.drop_buffered();
}

Status SerialMocap::fill(TimeUs now) {
  struct pollfd p = {fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, 0);
  if (ready == 0 || (ready < 0 && errno == EINTR)) return Status::NoData;
  if (ready < 0) {
    ++stats_.device_errors;
    return Status::NoData;
  }
  if (p.revents & POLLIN) {
    std::uint8_t buf[kChunk];
    const std::size_t room = decoder_.space() < kChunk ? decoder_.space() : kChunk;
    if (room == 0) return Status::NoData;  // the parser is full; it drains on the next call
    const ssize_t n = ::read(fd_, buf, room);
    if (n > 0) {
      decoder_.write(buf, static_cast<std::size_t>(n));
      return Status::Ok;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      return Status::NoData;
    }
    hang_up(now);  // 0 is end of file; EIO is what a tty returns after hang-up
    return Status::Closed;
  }
  if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
    hang_up(now);
    return Status::Closed;
  }
  return Status::NoData;
}

bool SerialMocap::reopen(TimeUs now) {
  if (now - last_open_attempt_us_ < config_.reopen_interval_us) return false;
  if (open_device(now) != Status::Ok) return false;
  ++reopens_;
  return true;
}

Status SerialMocap::read_pose(TimeUs now, MocapPose& pose) {
  if (fd_ < 0 && !reopen(now)) return Status::Closed;
  // Parse what is buffered first; read more from the tty only when it holds no further pose.
  for (int reads = 0; reads < kMaxReadsPerCall; ++reads) {
    if (decoder_.next_pose(now, pose)) return Status::Ok;
    const Status s = fill(now);
    if (s != Status::Ok) return s;
  }
  return decoder_.next_pose(now, pose) ? Status::Ok : Status::NoData;
}

Status SerialMocap::read(MocapPose& pose) {
  const TimeUs now = clock_.now_us();
  const Status result = read_pose(now, pose);
  decoder_.end_read(now, result == Status::Ok, stats_);
  return result;
}

}  // namespace locopush::hal
