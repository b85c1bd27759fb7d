#include "lfdem/store/fault_env.hpp"

namespace lfdem::store {

FaultInjectionEnv::FaultInjectionEnv(std::shared_ptr<Env> base) : base_(std::move(base)) {}

bool FaultInjectionEnv::take(Rule& rule, const std::string& path) {
  if (rule.remaining <= 0 || path.find(rule.match) == std::string::npos) return false;
  --rule.remaining;
  return true;
}

void FaultInjectionEnv::fail_renames(std::string path_substring, int count) {
  std::lock_guard<std::mutex> lock(mu_);
  rename_rule_ = {std::move(path_substring), count};
}

void FaultInjectionEnv::truncate_next_write(std::string path_substring, std::size_t keep_bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  truncate_rule_ = {std::move(path_substring), 1};
  truncate_keep_ = keep_bytes;
}

void FaultInjectionEnv::fail_appends(std::string path_substring, int count) {
  std::lock_guard<std::mutex> lock(mu_);
  append_rule_ = {std::move(path_substring), count};
}

void FaultInjectionEnv::set_now(std::optional<std::chrono::system_clock::time_point> t) {
  std::lock_guard<std::mutex> lock(mu_);
  fixed_now_ = t;
}

void FaultInjectionEnv::clear_faults() {
  std::lock_guard<std::mutex> lock(mu_);
  rename_rule_ = {};
  append_rule_ = {};
  truncate_rule_ = {};
}

int FaultInjectionEnv::renames_failed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return renames_failed_;
}

int FaultInjectionEnv::writes_truncated() const {
  std::lock_guard<std::mutex> lock(mu_);
  return writes_truncated_;
}

Status FaultInjectionEnv::write_file(const std::string& path, std::string_view data) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (take(truncate_rule_, path)) {
      ++writes_truncated_;
      data = data.substr(0, std::min(truncate_keep_, data.size()));
    }
  }
  return base_->write_file(path, data);
}

Status FaultInjectionEnv::append_file(const std::string& path, std::string_view data, bool sync) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (take(append_rule_, path)) return Status::io_error("injected append failure: " + path);
  }
  return base_->append_file(path, data, sync);
}

Status FaultInjectionEnv::rename_file(const std::string& from, const std::string& to) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (take(rename_rule_, to)) {
      ++renames_failed_;
      return Status::io_error("injected rename failure: " + from + " -> " + to);
    }
  }
  return base_->rename_file(from, to);
}

Status FaultInjectionEnv::truncate_file(const std::string& path, std::uint64_t size) {
  return base_->truncate_file(path, size);
}
Result<std::string> FaultInjectionEnv::read_file(const std::string& path) {
  return base_->read_file(path);
}
Result<std::uint64_t> FaultInjectionEnv::file_size(const std::string& path) {
  return base_->file_size(path);
}
bool FaultInjectionEnv::file_exists(const std::string& path) { return base_->file_exists(path); }
Result<std::vector<std::string>> FaultInjectionEnv::list_dir(const std::string& dir) {
  return base_->list_dir(dir);
}
Status FaultInjectionEnv::remove_file(const std::string& path) { return base_->remove_file(path); }
Status FaultInjectionEnv::create_dirs(const std::string& dir) { return base_->create_dirs(dir); }
Status FaultInjectionEnv::sync_file(const std::string& path) { return base_->sync_file(path); }
Status FaultInjectionEnv::sync_dir(const std::string& dir) { return base_->sync_dir(dir); }

std::chrono::system_clock::time_point FaultInjectionEnv::now() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (fixed_now_) return *fixed_now_;
  }
  return base_->now();
}

}  // namespace lfdem::store
