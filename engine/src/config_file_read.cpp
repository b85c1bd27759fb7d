// read_bounded_regular_file: open with O_NONBLOCK so that opening a FIFO returns at once, then
// fstat the descriptor (not the path, which could change in between) and read only a regular
// file of bounded size.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "lfdem/bounded_file.hpp"

namespace lfdem {

BoundedRead read_bounded_regular_file(const std::string& path, std::size_t max_bytes) {
  BoundedRead r;
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int err = errno;
    r.reason = err == ENOENT ? "does not exist" : std::string("cannot be opened: ") + std::strerror(err);
    return r;
  }
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    r.reason = std::string("cannot be read: ") + std::strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    r.reason = "is not a regular file";
  } else if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    r.reason = "is larger than " + std::to_string(max_bytes) + " bytes";
  } else {
    // Read at most max_bytes + 1: a file that grew past the bound since fstat is refused too.
    r.content.resize(static_cast<std::size_t>(st.st_size));
    std::size_t used = 0;
    char extra = 0;
    for (;;) {
      char* dst = used < r.content.size() ? &r.content[used] : &extra;
      const std::size_t want = used < r.content.size() ? r.content.size() - used : 1;
      const ssize_t n = read(fd, dst, want);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        r.reason = std::string("cannot be read: ") + std::strerror(errno);
        break;
      }
      if (n == 0) {
        r.content.resize(used);
        r.ok = true;
        break;
      }
      if (dst == &extra) {
        r.reason = "is larger than " + std::to_string(max_bytes) + " bytes";
        if (used < max_bytes) r.reason = "changed while it was read";
        break;
      }
      used += static_cast<std::size_t>(n);
    }
  }
  close(fd);
  if (!r.ok) r.content.clear();
  return r;
}

}  // namespace lfdem
