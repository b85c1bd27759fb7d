// An Env for tests that forwards to another Env and injects faults on request: a failed
// rename, a failed or torn write, a failed append, a failed fsync, a full disk (ENOSPC), a
// fixed clock, and power loss. Counts operations so a test can aim at "the second rename".
//
// Power loss (as LevelDB's FaultInjectionTestEnv): the env tracks, for every file written
// through it, how many bytes are durable (fsynced) and whether its directory entry is (the
// parent directory fsynced since it was created, or it was renamed into place, which syncs
// the directory). power_off_after(n) makes every mutating call after the next n fail with
// kIoError, as a machine that stopped; drop_unsynced_data() then truncates each tracked file
// to its durable length and deletes the files whose entry is not durable. Files written by
// SQLite or HDF5 themselves are not tracked (SQLite syncs its own commits).
//
// Thread-safe (one mutex guards the fault settings, counters and the durability model).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "lfdem/store/env.hpp"

namespace lfdem::store {

class FaultInjectionEnv final : public Env {
 public:
  explicit FaultInjectionEnv(std::shared_ptr<Env> base);

  // The next `count` renames whose destination contains `path_substring` fail with kIoError
  // and leave the destination untouched.
  void fail_renames(std::string path_substring, int count = 1);
  // The next write_file to a matching path writes only the first `keep_bytes` bytes, then
  // reports success: a torn write that was acknowledged (what a lying disk does).
  void truncate_next_write(std::string path_substring, std::size_t keep_bytes);
  // The next `count` appends to a matching path fail with kIoError before writing anything.
  void fail_appends(std::string path_substring, int count = 1);
  // The next `count` fsyncs (sync_file, sync_dir, and the fsync inside write_file and a
  // syncing append_file) of a matching path fail with kIoError after the data was written:
  // it stays in the (simulated) page cache, not durable.
  void fail_syncs(std::string path_substring, int count = 1);
  // The next `count` write_file / append_file calls to a matching path write half their data
  // (not durable) and fail with kIoError "No space left on device" (ENOSPC).
  void fail_writes_no_space(std::string path_substring, int count = 1);
  // Makes disk_space report a full disk (0 free bytes) until cleared with false.
  void set_disk_full(bool full);
  // After `ops` more mutating calls succeed, every later one fails (the power is gone).
  void power_off_after(int ops);
  bool powered_off() const;
  // Truncates tracked files to their durable bytes, deletes those whose directory entry is not
  // durable, and powers on again. Returns how many files it changed.
  int drop_unsynced_data();
  // Makes now() return `t` (until cleared with std::nullopt).
  void set_now(std::optional<std::chrono::system_clock::time_point> t);
  void clear_faults();

  int renames_failed() const;
  int writes_truncated() const;
  int faults_injected() const;  // failed renames/appends/syncs/writes and power-off refusals

  Status write_file(const std::string& path, std::string_view data) override;
  Status append_file(const std::string& path, std::string_view data, bool sync) override;
  Status truncate_file(const std::string& path, std::uint64_t size) override;
  Result<std::string> read_file(const std::string& path) override;
  Result<std::unique_ptr<RandomAccessFile>> open_random_access(const std::string& path) override;
  // Bytes handed out by read_file and by the reads of open_random_access's files, so a test can
  // say how much of a file a reader looked at.
  std::uint64_t bytes_read() const;
  Result<std::uint64_t> file_size(const std::string& path) override;
  bool file_exists(const std::string& path) override;
  Result<std::vector<std::string>> list_dir(const std::string& dir) override;
  Status rename_file(const std::string& from, const std::string& to) override;
  Status remove_file(const std::string& path) override;
  Status create_dirs(const std::string& dir) override;
  Status sync_file(const std::string& path) override;
  Status sync_dir(const std::string& dir) override;
  std::chrono::system_clock::time_point now() override;
  Result<DiskSpace> disk_space(const std::string& dir) override;

 private:
  struct Rule {
    std::string match;
    int remaining = 0;
  };
  struct Durability {
    std::uint64_t synced_bytes = 0;  // survives power loss
    bool entry_durable = false;      // the directory entry survives power loss
  };
  // Counts one mutating call; false when the power is off (the call must fail). Under mu_.
  bool powered_locked();
  Status power_loss(const std::string& path);
  // Consumes one use of `rule` if `path` matches it.
  static bool take(Rule& rule, const std::string& path);

  std::shared_ptr<Env> base_;
  mutable std::mutex mu_;
  Rule rename_rule_;
  Rule append_rule_;
  Rule truncate_rule_;
  std::size_t truncate_keep_ = 0;
  std::optional<std::chrono::system_clock::time_point> fixed_now_;
  int renames_failed_ = 0;
  int writes_truncated_ = 0;
  int faults_ = 0;
  Rule sync_rule_;
  Rule nospace_rule_;
  bool disk_full_ = false;
  int power_ops_left_ = -1;  // -1: no power loss planned
  std::shared_ptr<std::atomic<std::uint64_t>> bytes_read_ = std::make_shared<std::atomic<std::uint64_t>>(0);
  std::map<std::string, Durability> files_;
};

}  // namespace lfdem::store
