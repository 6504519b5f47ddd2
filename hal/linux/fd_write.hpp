#pragma once
// Writing a whole buffer to a file descriptor from a log drain (never from the control path).
#include <unistd.h>

#include <cerrno>
#include <cstddef>

namespace locopush::hal {

/// Writes all `n` bytes of `p` to `fd`, retrying short writes and EINTR a bounded number of
/// times (64). False if any byte was not written; the caller counts what it lost.
inline bool write_all(int fd, const char* p, std::size_t n) {
  std::size_t done = 0;
  for (int tries = 0; done < n && tries < 64; ++tries) {
    const ssize_t w = ::write(fd, p + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
    } else if (w < 0 && errno != EINTR) {
      return false;
    }
  }
  return done == n;
}

}  // namespace locopush::hal
