// The file and clock environment of store/ (LevelDB's Env): every file the store reads or
// writes itself goes through this interface, so tests can swap in FaultInjectionEnv.
// (SQLite and the in-place HDF5 results file do their own I/O; see store/README.md.)
//
// Thread safety: implementations must be safe to call from several threads at once.
// PosixEnv holds no state at all.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lfdem/store/status.hpp"

namespace lfdem::store {

// Room on the filesystem holding a directory, bytes (what an unprivileged writer may use).
struct DiskSpace {
  std::uint64_t free_bytes = 0;
  std::uint64_t total_bytes = 0;
  // Full: less free than the reserve a run needs to record its end (1/50 of the filesystem,
  // at most 16 MiB), so new work is refused before SQLite and HDF5 meet ENOSPC mid-write.
  bool full() const;
};

// A file opened for reads at offsets (LevelDB's RandomAccessFile): what a reader of a few parts
// of a large file uses instead of Env::read_file (the frame index of snapshots.log). Safe to
// share between threads (pread).
class RandomAccessFile {
 public:
  virtual ~RandomAccessFile() = default;
  // Up to `n` bytes from `offset`; fewer at the end of the file, none past it.
  virtual Result<std::string> read(std::uint64_t offset, std::size_t n) = 0;
};

class Env {
 public:
  virtual ~Env() = default;

  // Durably replaces `path` with `data`: write_file(path + ".tmp"), then rename_file over
  // `path` (which fsyncs the directory). Readers see either the old or the new content.
  // Built from the primitives below, so a fault injected into any of them shows here.
  Status write_file_atomic(const std::string& path, std::string_view data);

  // Creates or truncates `path`, writes `data` and fsyncs it. Not atomic by itself.
  virtual Status write_file(const std::string& path, std::string_view data) = 0;
  // Appends to `path` (created if absent); with `sync`, fsyncs before returning.
  virtual Status append_file(const std::string& path, std::string_view data, bool sync) = 0;
  // Cuts `path` to `size` bytes and fsyncs it.
  virtual Status truncate_file(const std::string& path, std::uint64_t size) = 0;

  virtual Result<std::string> read_file(const std::string& path) = 0;
  // A regular file opened read-only (kCorruption for anything else, as read_file).
  virtual Result<std::unique_ptr<RandomAccessFile>> open_random_access(const std::string& path) = 0;
  virtual Result<std::uint64_t> file_size(const std::string& path) = 0;
  virtual bool file_exists(const std::string& path) = 0;
  // Names (not paths) of the entries of `dir`, sorted, without "." and "..".
  virtual Result<std::vector<std::string>> list_dir(const std::string& dir) = 0;

  // Renames and fsyncs the destination's directory, so the rename survives a crash.
  virtual Status rename_file(const std::string& from, const std::string& to) = 0;
  virtual Status remove_file(const std::string& path) = 0;  // ok if already absent
  // mkdir -p; fsyncs the parent of every directory it creates, so they survive power loss.
  virtual Status create_dirs(const std::string& dir) = 0;
  virtual Status sync_file(const std::string& path) = 0;    // fsync a file written elsewhere
  virtual Status sync_dir(const std::string& dir) = 0;

  // statvfs of the filesystem holding `dir`.
  virtual Result<DiskSpace> disk_space(const std::string& dir) = 0;

  virtual std::chrono::system_clock::time_point now() = 0;
};

// The real thing: POSIX open/write/fsync/rename. Stateless.
std::shared_ptr<Env> make_posix_env();

// "2024-05-01T12:34:56.789Z"
std::string format_utc(std::chrono::system_clock::time_point t);

// "<dir>/<name>" without doubling the slash.
std::string join_path(std::string_view dir, std::string_view name);
std::string parent_dir(std::string_view path);

}  // namespace lfdem::store
