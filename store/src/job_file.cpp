// open_job_file: openat below a job directory opened without following
// symlinks, with O_NOFOLLOW | O_NONBLOCK, then fstat must say regular.
// O_NONBLOCK only matters for a FIFO (open would wait for a writer); fstat then
// refuses it before any read.
#include "lfdem/store/job_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <functional>
#include <system_error>

#include "lfdem/store/layout.hpp"
#include "lfdem/store/results_file.hpp"
#include "lfdem/store/snapshot_file.hpp"

namespace lfdem::store {

JobFile::JobFile(int fd, std::uint64_t size)
    : fd_(new int(fd),
          [](int *p) {
            ::close(*p);
            delete p;
          }),
      size_(size) {}

bool is_recorded_job_file(const Job &job, const std::string &name) {
  if (!is_servable_file_name(name))
    return false;
  if (name == kResultsFileName || name == kSnapshotsFileName)
    return true;
  for (const CheckpointRecord &c : job.checkpoints)
    if (c.file == name)
      return true;
  return false;
}

Result<JobFile> open_job_file(const std::string &data_dir, const Job &job,
                              const std::string &name) {
  // What a message shows: the path below the data directory, never the absolute
  // one.
  const std::string shown = "jobs/" + job.id + "/" + name;
  if (!is_recorded_job_file(job, name))
    return Status::not_found("no file " + name + " for job " + job.id);
  auto refuse = [&](int err, const std::string &what) -> Status {
    if (err == ENOENT)
      return Status::not_found("no file " + name + " for job " + job.id);
    if (err == ELOOP || err == ENOTDIR)
      return Status::conflict(what +
                              " is a symbolic link, which is never served");
    return Status::io_error("open " + shown + ": " +
                            std::generic_category().message(err));
  };
  const int dir = ::open(job_dir(data_dir, job.id).c_str(),
                         O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (dir < 0)
    return refuse(errno, "jobs/" + job.id);
  const int fd = ::openat(dir, name.c_str(),
                          O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  const int open_errno = errno;
  ::close(dir);
  if (fd < 0)
    return refuse(open_errno, shown);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return Status::io_error("fstat " + shown + ": " +
                            std::generic_category().message(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::conflict(shown +
                            " is not a regular file, which is never served");
  }
  return JobFile(fd, static_cast<std::uint64_t>(st.st_size));
}

namespace {

// After open_job_file's checks on the job's own file `name`, a copy written by `write` to a
// temporary file in the job directory, opened, then unlinked.
Result<JobFile> open_copy(const std::string &data_dir, const Job &job, const std::string &name,
                          const std::function<Status(const std::string &dir, const std::string &path)> &write) {
  auto own = open_job_file(data_dir, job, name);
  if (!own.ok())
    return own.status();
  const std::string dir = job_dir(data_dir, job.id);
  std::string path = join_path(dir, ".download-XXXXXX");
  const int made = ::mkstemp(path.data());
  if (made < 0)
    return Status::io_error("jobs/" + job.id + ": cannot make a download copy: " +
                            std::generic_category().message(errno));
  ::close(made);
  Status s = write(dir, path);
  const int fd = s.ok() ? ::open(path.c_str(), O_RDONLY | O_CLOEXEC) : -1;
  const int open_errno = errno;
  ::unlink(path.c_str());
  if (!s.ok())
    return s;
  if (fd < 0)
    return Status::io_error("jobs/" + job.id + ": cannot open its download copy: " +
                            std::generic_category().message(open_errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return Status::io_error("jobs/" + job.id + ": fstat of its download copy failed");
  }
  return JobFile(fd, static_cast<std::uint64_t>(st.st_size));
}

} // namespace

Result<JobFile> open_results_copy(std::shared_ptr<Env> env,
                                  const std::string &data_dir, const Job &job) {
  return open_copy(data_dir, job, kResultsFileName,
                   [&](const std::string &dir, const std::string &path) {
                     return write_results_copy(env, dir, job.spec, path);
                   });
}

Result<JobFile> open_snapshots_copy(std::shared_ptr<Env> env,
                                    const std::string &data_dir, const Job &job) {
  return open_copy(data_dir, job, kSnapshotsFileName,
                   [&](const std::string &dir, const std::string &path) {
                     return write_snapshots_copy(env, dir, path);
                   });
}

Result<JobFile> open_download(std::shared_ptr<Env> env, const std::string &data_dir,
                              const Job &job, const std::string &name) {
  if (name == kResultsFileName)
    return open_results_copy(env, data_dir, job);
  if (name == kSnapshotsFileName)
    return open_snapshots_copy(env, data_dir, job);
  return open_job_file(data_dir, job, name);
}

} // namespace lfdem::store
