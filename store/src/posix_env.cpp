// PosixEnv: the Env of production, plain POSIX calls. Stateless, hence thread-safe.
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <ctime>
#include <system_error>

#include "lfdem/store/env.hpp"

namespace lfdem::store {

bool DiskSpace::full() const {
  const std::uint64_t reserve = std::min<std::uint64_t>(16ull << 20, total_bytes / 50);
  return free_bytes < reserve || free_bytes == 0;
}

namespace {

Status errno_status(const std::string& what, const std::string& path, int err) {
  std::string msg = what + " " + path + ": " + std::generic_category().message(err);
  if (err == ENOENT) return Status::not_found(msg);
  if (err == ENOSPC || err == EDQUOT) return Status::no_space(msg);
  return Status::io_error(msg);
}

class PosixRandomAccessFile final : public RandomAccessFile {
 public:
  PosixRandomAccessFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~PosixRandomAccessFile() override { ::close(fd_); }
  Result<std::string> read(std::uint64_t offset, std::size_t n) override {
    std::string out(n, '\0');
    std::size_t got = 0;
    while (got < n) {
      const ssize_t r = ::pread(fd_, out.data() + got, n - got, static_cast<off_t>(offset + got));
      if (r < 0) {
        if (errno == EINTR) continue;
        return errno_status("read", path_, errno);
      }
      if (r == 0) break;
      got += static_cast<std::size_t>(r);
    }
    out.resize(got);
    return out;
  }

 private:
  int fd_;
  std::string path_;
};

// Closes on scope exit; the fd is -1 when open failed.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  // Closing can report a deferred write error, so the writers check it.
  int close() {
    int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }

 private:
  int fd_;
};

Status write_all(int fd, std::string_view data, const std::string& path) {
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno_status("write", path, errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return {};
}

class PosixEnv final : public Env {
 public:
  Status write_file(const std::string& path, std::string_view data) override {
    Fd fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (fd.get() < 0) return errno_status("open", path, errno);
    if (Status s = write_all(fd.get(), data, path); !s.ok()) return s;
    if (::fsync(fd.get()) != 0) return errno_status("fsync", path, errno);
    if (fd.close() != 0) return errno_status("close", path, errno);
    return {};
  }

  Status append_file(const std::string& path, std::string_view data, bool sync) override {
    Fd fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644));
    if (fd.get() < 0) return errno_status("open", path, errno);
    if (Status s = write_all(fd.get(), data, path); !s.ok()) return s;
    if (sync && ::fdatasync(fd.get()) != 0) return errno_status("fdatasync", path, errno);
    if (fd.close() != 0) return errno_status("close", path, errno);
    return {};
  }

  Status truncate_file(const std::string& path, std::uint64_t size) override {
    Fd fd(::open(path.c_str(), O_WRONLY | O_CLOEXEC));
    if (fd.get() < 0) return errno_status("open", path, errno);
    if (::ftruncate(fd.get(), static_cast<off_t>(size)) != 0)
      return errno_status("ftruncate", path, errno);
    if (::fsync(fd.get()) != 0) return errno_status("fsync", path, errno);
    return {};
  }

  Result<std::string> read_file(const std::string& path) override {
    // O_NONBLOCK: opening a FIFO planted in a job directory must not wait for a writer. Only
    // regular files are read (a FIFO, /dev/zero or a socket would block or never end).
    Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
    if (fd.get() < 0) return errno_status("open", path, errno);
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0) return errno_status("stat", path, errno);
    if (!S_ISREG(st.st_mode)) return Status::corruption(path + ": not a regular file");
    std::string out;
    char buf[1 << 16];
    for (;;) {
      ssize_t n = ::read(fd.get(), buf, sizeof buf);
      if (n < 0) {
        if (errno == EINTR) continue;
        return errno_status("read", path, errno);
      }
      if (n == 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }

  Result<std::unique_ptr<RandomAccessFile>> open_random_access(const std::string& path) override {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return errno_status("open", path, errno);
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      return Status::corruption(path + ": not a regular file");
    }
    return std::unique_ptr<RandomAccessFile>(new PosixRandomAccessFile(fd, path));
  }

  Result<std::uint64_t> file_size(const std::string& path) override {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return errno_status("stat", path, errno);
    return static_cast<std::uint64_t>(st.st_size);
  }

  bool file_exists(const std::string& path) override {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0;
  }

  Result<std::vector<std::string>> list_dir(const std::string& dir) override {
    DIR* d = ::opendir(dir.c_str());
    if (d == nullptr) return errno_status("opendir", dir, errno);
    std::vector<std::string> names;
    while (struct dirent* e = ::readdir(d)) {
      std::string name = e->d_name;
      if (name != "." && name != "..") names.push_back(std::move(name));
    }
    ::closedir(d);
    std::sort(names.begin(), names.end());
    return names;
  }

  Status rename_file(const std::string& from, const std::string& to) override {
    if (::rename(from.c_str(), to.c_str()) != 0) return errno_status("rename", from, errno);
    return sync_dir(parent_dir(to));
  }

  Status remove_file(const std::string& path) override {
    if (::unlink(path.c_str()) != 0 && errno != ENOENT) return errno_status("unlink", path, errno);
    return {};
  }

  Status create_dirs(const std::string& dir) override {
    std::string partial;
    std::size_t pos = 0;
    while (pos != std::string::npos) {
      pos = dir.find('/', pos + 1);
      partial = dir.substr(0, pos);
      if (partial.empty()) continue;
      if (::mkdir(partial.c_str(), 0755) == 0) {
        // A new directory survives power loss only once its parent's entry is synced.
        if (Status st = sync_dir(parent_dir(partial)); !st.ok()) return st;
      } else if (errno != EEXIST) {
        return errno_status("mkdir", partial, errno);
      }
    }
    return {};
  }

  Status sync_file(const std::string& path) override {
    Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0) return errno_status("open", path, errno);
    if (::fsync(fd.get()) != 0) return errno_status("fsync", path, errno);
    return {};
  }

  Status sync_dir(const std::string& dir) override {
    Fd fd(::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (fd.get() < 0) return errno_status("open", dir, errno);
    if (::fsync(fd.get()) != 0) return errno_status("fsync", dir, errno);
    return {};
  }

  std::chrono::system_clock::time_point now() override { return std::chrono::system_clock::now(); }

  Result<DiskSpace> disk_space(const std::string& dir) override {
    struct statvfs fs {};
    if (::statvfs(dir.c_str(), &fs) != 0) return errno_status("statvfs", dir, errno);
    DiskSpace d;
    d.free_bytes = static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
    d.total_bytes = static_cast<std::uint64_t>(fs.f_blocks) * fs.f_frsize;
    return d;
  }
};

}  // namespace

Status Env::write_file_atomic(const std::string& path, std::string_view data) {
  const std::string tmp = path + ".tmp";
  if (Status s = write_file(tmp, data); !s.ok()) {
    (void)remove_file(tmp);
    return s;
  }
  Status s = rename_file(tmp, path);
  if (!s.ok()) (void)remove_file(tmp);
  return s;
}

std::shared_ptr<Env> make_posix_env() { return std::make_shared<PosixEnv>(); }

std::string format_utc(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  const auto ms = duration_cast<milliseconds>(t.time_since_epoch()).count();
  std::time_t secs = static_cast<std::time_t>(ms / 1000);
  int millis = static_cast<int>(ms % 1000);
  if (millis < 0) {
    millis += 1000;
    secs -= 1;
  }
  std::tm tm{};
  ::gmtime_r(&secs, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, millis);
  return buf;
}

std::string join_path(std::string_view dir, std::string_view name) {
  std::string out(dir);
  if (!out.empty() && out.back() != '/') out += '/';
  out += name;
  return out;
}

std::string parent_dir(std::string_view path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string_view::npos) return ".";
  if (slash == 0) return "/";
  return std::string(path.substr(0, slash));
}

}  // namespace lfdem::store
