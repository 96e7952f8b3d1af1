#pragma once
// Pipe I/O shared by the batch runner and the service's worker pool.

#include <unistd.h>

#include <cerrno>
#include <string>

namespace ph {

// Writes all of `data`, retrying short writes and EINTR; false when the other end is gone.
inline bool writeAll(int fd, const std::string& data) {
  size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::write(fd, data.data() + off, data.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    off += size_t(n);
  }
  return true;
}

}  // namespace ph
