#include "lfdem/store/fault_env.hpp"

namespace lfdem::store {

FaultInjectionEnv::FaultInjectionEnv(std::shared_ptr<Env> base) : base_(std::move(base)) {}

namespace {
std::uint64_t size_or(Env& env, const std::string& path, std::uint64_t fallback) {
  auto r = env.file_size(path);
  return r.ok() ? *r : fallback;
}
}  // namespace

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
  sync_rule_ = {};
  nospace_rule_ = {};
  power_ops_left_ = -1;
}

int FaultInjectionEnv::renames_failed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return renames_failed_;
}

int FaultInjectionEnv::writes_truncated() const {
  std::lock_guard<std::mutex> lock(mu_);
  return writes_truncated_;
}

void FaultInjectionEnv::fail_syncs(std::string path_substring, int count) {
  std::lock_guard<std::mutex> lock(mu_);
  sync_rule_ = {std::move(path_substring), count};
}

void FaultInjectionEnv::fail_writes_no_space(std::string path_substring, int count) {
  std::lock_guard<std::mutex> lock(mu_);
  nospace_rule_ = {std::move(path_substring), count};
}

void FaultInjectionEnv::power_off_after(int ops) {
  std::lock_guard<std::mutex> lock(mu_);
  power_ops_left_ = ops < 0 ? 0 : ops;
}

bool FaultInjectionEnv::powered_off() const {
  std::lock_guard<std::mutex> lock(mu_);
  return power_ops_left_ == 0;
}

int FaultInjectionEnv::faults_injected() const {
  std::lock_guard<std::mutex> lock(mu_);
  return faults_;
}

bool FaultInjectionEnv::powered_locked() {
  if (power_ops_left_ < 0) return true;
  if (power_ops_left_ == 0) {
    ++faults_;
    return false;
  }
  --power_ops_left_;
  return true;
}

Status FaultInjectionEnv::power_loss(const std::string& path) {
  return Status::io_error("injected power loss: " + path);
}

int FaultInjectionEnv::drop_unsynced_data() {
  std::lock_guard<std::mutex> lock(mu_);
  int changed = 0;
  for (const auto& [path, d] : files_) {
    if (!base_->file_exists(path)) continue;
    if (!d.entry_durable) {
      (void)base_->remove_file(path);
      ++changed;
      continue;
    }
    auto size = base_->file_size(path);
    if (size.ok() && *size > d.synced_bytes) {
      (void)base_->truncate_file(path, d.synced_bytes);
      ++changed;
    }
  }
  files_.clear();  // what is left is durable; untracked files count as durable
  power_ops_left_ = -1;
  return changed;
}

Status FaultInjectionEnv::write_file(const std::string& path, std::string_view data) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!powered_locked()) return power_loss(path);
  if (!files_.count(path)) files_[path].entry_durable = base_->file_exists(path);
  Durability& d = files_[path];
  if (take(nospace_rule_, path)) {
    ++faults_;
    (void)base_->write_file(path, data.substr(0, data.size() / 2));
    d.synced_bytes = 0;
    return Status::no_space("write " + path + ": No space left on device (injected ENOSPC)");
  }
  if (take(truncate_rule_, path)) {
    ++writes_truncated_;
    data = data.substr(0, std::min(truncate_keep_, data.size()));
  }
  Status s = base_->write_file(path, data);
  if (!s.ok()) return s;
  if (take(sync_rule_, path)) {
    ++faults_;
    d.synced_bytes = 0;  // written, never made durable
    return Status::io_error("fsync " + path + ": Input/output error (injected)");
  }
  d.synced_bytes = data.size();
  return s;
}

Status FaultInjectionEnv::append_file(const std::string& path, std::string_view data, bool sync) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!powered_locked()) return power_loss(path);
  if (take(append_rule_, path)) {
    ++faults_;
    return Status::io_error("injected append failure: " + path);
  }
  if (!files_.count(path)) {
    const bool existed = base_->file_exists(path);
    files_[path].entry_durable = existed;
    files_[path].synced_bytes = existed ? size_or(*base_, path, 0) : 0;
  }
  Durability& d = files_[path];
  if (take(nospace_rule_, path)) {
    ++faults_;
    (void)base_->append_file(path, data.substr(0, data.size() / 2), false);
    return Status::no_space("write " + path + ": No space left on device (injected ENOSPC)");
  }
  const bool fail_sync = sync && take(sync_rule_, path);
  Status s = base_->append_file(path, data, sync && !fail_sync);
  if (!s.ok()) return s;
  if (fail_sync) {
    ++faults_;
    return Status::io_error("fdatasync " + path + ": Input/output error (injected)");
  }
  if (sync) d.synced_bytes = size_or(*base_, path, d.synced_bytes);
  return s;
}

Status FaultInjectionEnv::rename_file(const std::string& from, const std::string& to) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!powered_locked()) return power_loss(to);
  if (take(rename_rule_, to)) {
    ++renames_failed_;
    ++faults_;
    return Status::io_error("injected rename failure: " + from + " -> " + to);
  }
  Status s = base_->rename_file(from, to);
  if (!s.ok()) return s;
  Durability d;
  if (auto it = files_.find(from); it != files_.end()) {
    d = it->second;
    files_.erase(it);
  } else {
    d.synced_bytes = size_or(*base_, to, 0);
  }
  d.entry_durable = true;  // rename_file fsyncs the destination's directory
  files_[to] = d;
  return s;
}

Status FaultInjectionEnv::truncate_file(const std::string& path, std::uint64_t size) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!powered_locked()) return power_loss(path);
  Status s = base_->truncate_file(path, size);
  if (!s.ok()) return s;
  if (auto it = files_.find(path); it != files_.end()) it->second.synced_bytes = size;
  return s;
}

Result<std::string> FaultInjectionEnv::read_file(const std::string& path) {
  auto got = base_->read_file(path);
  if (got.ok()) *bytes_read_ += got->size();
  return got;
}

namespace {

// Forwards to the base env's file and counts what it hands out.
class CountingRandomAccessFile final : public RandomAccessFile {
 public:
  CountingRandomAccessFile(std::unique_ptr<RandomAccessFile> base,
                           std::shared_ptr<std::atomic<std::uint64_t>> count)
      : base_(std::move(base)), count_(std::move(count)) {}
  Result<std::string> read(std::uint64_t offset, std::size_t n) override {
    auto got = base_->read(offset, n);
    if (got.ok()) *count_ += got->size();
    return got;
  }

 private:
  std::unique_ptr<RandomAccessFile> base_;
  std::shared_ptr<std::atomic<std::uint64_t>> count_;
};

}  // namespace

Result<std::unique_ptr<RandomAccessFile>> FaultInjectionEnv::open_random_access(const std::string& path) {
  auto f = base_->open_random_access(path);
  if (!f.ok()) return f.status();
  return std::unique_ptr<RandomAccessFile>(new CountingRandomAccessFile(std::move(f.value()), bytes_read_));
}

std::uint64_t FaultInjectionEnv::bytes_read() const { return *bytes_read_; }
Result<std::uint64_t> FaultInjectionEnv::file_size(const std::string& path) {
  return base_->file_size(path);
}
bool FaultInjectionEnv::file_exists(const std::string& path) { return base_->file_exists(path); }
Result<std::vector<std::string>> FaultInjectionEnv::list_dir(const std::string& dir) {
  return base_->list_dir(dir);
}

Status FaultInjectionEnv::remove_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!powered_locked()) return power_loss(path);
  files_.erase(path);
  return base_->remove_file(path);
}

Status FaultInjectionEnv::create_dirs(const std::string& dir) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!powered_locked()) return power_loss(dir);
  return base_->create_dirs(dir);  // durable by Env's contract (parents fsynced)
}

Status FaultInjectionEnv::sync_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!powered_locked()) return power_loss(path);
  if (take(sync_rule_, path)) {
    ++faults_;
    return Status::io_error("fsync " + path + ": Input/output error (injected)");
  }
  Status s = base_->sync_file(path);
  if (!s.ok()) return s;
  if (auto it = files_.find(path); it != files_.end())
    it->second.synced_bytes = size_or(*base_, path, it->second.synced_bytes);
  return s;
}

Status FaultInjectionEnv::sync_dir(const std::string& dir) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!powered_locked()) return power_loss(dir);
  if (take(sync_rule_, dir)) {
    ++faults_;
    return Status::io_error("fsync " + dir + ": Input/output error (injected)");
  }
  Status s = base_->sync_dir(dir);
  if (!s.ok()) return s;
  for (auto& [path, d] : files_)
    if (parent_dir(path) == dir) d.entry_durable = true;
  return s;
}

std::chrono::system_clock::time_point FaultInjectionEnv::now() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (fixed_now_) return *fixed_now_;
  }
  return base_->now();
}

void FaultInjectionEnv::set_disk_full(bool full) {
  std::lock_guard<std::mutex> lock(mu_);
  disk_full_ = full;
}

Result<DiskSpace> FaultInjectionEnv::disk_space(const std::string& dir) {
  auto real = base_->disk_space(dir);
  std::lock_guard<std::mutex> lock(mu_);
  if (!disk_full_ || !real.ok()) return real;
  DiskSpace d = real.value();
  d.free_bytes = 0;
  return d;
}

}  // namespace lfdem::store
