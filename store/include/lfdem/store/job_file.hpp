// Opening a file of a job's directory for a download, safely: only the files
// the store wrote or recorded (results.h5, snapshots.h5, the checkpoints in the
// job's table rows), never through a symlink (the job directory's or the file's own), never
// anything but a regular file (a FIFO would block the reading thread for good,
// a device never end). Thread-safe (no shared state).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "lfdem/store/env.hpp"
#include "lfdem/store/job_store.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::store {

// An open, read-only file descriptor of a regular file, closed when the last
// copy goes.
class JobFile {
public:
  JobFile(int fd, std::uint64_t size);
  int fd() const { return *fd_; }
  std::uint64_t size() const { return size_; }

private:
  std::shared_ptr<int> fd_; // closes on destruction of the last copy
  std::uint64_t size_ = 0;
};

// True when `name` is a file the store writes in job directories (results.h5,
// snapshots.h5) or one of `job`'s recorded checkpoints: the names a download may
// ask for.
bool is_recorded_job_file(const Job &job, const std::string &name);

// Opens <data_dir>/jobs/<job.id>/<name>. kNotFound when the name is not a
// recorded file of the job (is_recorded_job_file) or is absent; kConflict,
// naming the reason, when the file or the job directory is a symlink, or the
// file is not a regular file. Messages name the file relative to the data
// directory.
Result<JobFile> open_job_file(const std::string &data_dir, const Job &job,
                              const std::string &name);

// results.h5 for a download: after open_job_file's checks on the job's own
// file, a copy made afresh from results.log (write_results_copy), written to a
// temporary file in the job directory that is unlinked once open. So a
// results.h5 with flipped bytes is never served, and the daemon never parses
// it. Errors as open_job_file's.
Result<JobFile> open_results_copy(std::shared_ptr<Env> env,
                                  const std::string &data_dir, const Job &job);

// snapshots.h5 for a download, the same way: a copy made afresh from
// snapshots.log (write_snapshots_copy). kNotFound for a job without snapshots.
Result<JobFile> open_snapshots_copy(std::shared_ptr<Env> env,
                                    const std::string &data_dir, const Job &job);

// What a download of `name` serves: the copies above for results.h5 and
// snapshots.h5, the file itself (open_job_file) for a checkpoint.
Result<JobFile> open_download(std::shared_ptr<Env> env, const std::string &data_dir,
                              const Job &job, const std::string &name);

} // namespace lfdem::store
