// An Env for tests that forwards to another Env and injects faults on request: a failed
// rename, a failed or torn write, a failed append, a fixed clock. Counts operations so a
// test can aim at "the second rename".
//
// Thread-safe (one mutex guards the fault settings and counters).
#pragma once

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
  // Makes now() return `t` (until cleared with std::nullopt).
  void set_now(std::optional<std::chrono::system_clock::time_point> t);
  void clear_faults();

  int renames_failed() const;
  int writes_truncated() const;

  Status write_file(const std::string& path, std::string_view data) override;
  Status append_file(const std::string& path, std::string_view data, bool sync) override;
  Status truncate_file(const std::string& path, std::uint64_t size) override;
  Result<std::string> read_file(const std::string& path) override;
  Result<std::uint64_t> file_size(const std::string& path) override;
  bool file_exists(const std::string& path) override;
  Result<std::vector<std::string>> list_dir(const std::string& dir) override;
  Status rename_file(const std::string& from, const std::string& to) override;
  Status remove_file(const std::string& path) override;
  Status create_dirs(const std::string& dir) override;
  Status sync_file(const std::string& path) override;
  Status sync_dir(const std::string& dir) override;
  std::chrono::system_clock::time_point now() override;

 private:
  struct Rule {
    std::string match;
    int remaining = 0;
  };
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
};

}  // namespace lfdem::store
