#include "firmware/robot/text_file.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

namespace locopush::robot {

const char* to_string(ReadStatus s) {
  switch (s) {
    case ReadStatus::Ok: return "ok";
    case ReadStatus::CannotOpen: return "cannot-open";
    case ReadStatus::TooBig: return "too-big";
    case ReadStatus::ReadError: return "read-error";
  }
  return "unknown";
}

ReadResult read_text_file(const char* path, char* buffer, std::size_t capacity) {
  ReadResult r;
  if (capacity == 0) {
    r.status = ReadStatus::TooBig;
    return r;
  }
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    r.status = ReadStatus::CannotOpen;
    r.error = errno;
    return r;
  }
  std::size_t used = 0;
  // Each pass reads at least one byte or ends the loop; at most `capacity` passes.
  for (std::size_t pass = 0; pass <= capacity; ++pass) {
    const ssize_t n = ::read(fd, buffer + used, capacity - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      r.status = ReadStatus::ReadError;
      r.error = errno;
      break;
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
    if (used >= capacity) {
      r.status = ReadStatus::TooBig;
      break;
    }
  }
  ::close(fd);
  r.size = used < capacity ? used : capacity - 1;
  buffer[r.size] = '\0';
  return r;
}

bool resolve_relative(const char* base_file, const char* name, char* out, std::size_t capacity) {
  const std::size_t name_len = std::strlen(name);
  std::size_t dir_len = 0;
  if (name[0] != '/') {
    const char* slash = std::strrchr(base_file, '/');
    if (slash != nullptr) dir_len = static_cast<std::size_t>(slash - base_file) + 1;  // keeps the '/'
  }
  if (dir_len + name_len + 1 > capacity) return false;
  std::memcpy(out, base_file, dir_len);
  std::memcpy(out + dir_len, name, name_len + 1);
  return true;
}

}  // namespace locopush::robot
