// Reading a file whose path someone else chose, without trusting what is at that path: only a
// regular file, opened without blocking (a FIFO or a device is refused, never read), and at
// most max_bytes of it. Used for configuration files (the spec's configuration.file) and by
// the daemon for its operator files (--token-file). Thread-safe (no shared state).
#pragma once

#include <cstddef>
#include <string>

namespace lfdem {

// The most bytes read from a configuration file or an inline configuration: 10^6 particles at
// about 64 bytes a line.
constexpr std::size_t kMaxConfigurationBytes = 64u << 20;

struct BoundedRead {
  bool ok = false;
  std::string content;  // the file's bytes when ok
  // When !ok, why, without any of the file's content: "does not exist", "is not a regular
  // file", "is larger than N bytes", "cannot be opened: <strerror>", "cannot be read: ...".
  std::string reason;
};

BoundedRead read_bounded_regular_file(const std::string& path, std::size_t max_bytes);

}  // namespace lfdem
