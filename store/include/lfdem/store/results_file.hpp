// The time series of one job, kept twice (design in store/README.md):
//
//   results.log  append-only binary log, one checksummed record per Sample, fsynced per
//                append batch. It is the authoritative copy: a row is acknowledged once
//                append() returns ok, and then survives kill -9 and power loss.
//   results.h5   the same rows in HDF5 for users (h5dump, h5py): group /timeseries with one
//                chunked, extendable 1-D float64 dataset per sample_columns() entry, each with
//                a "units" attribute; /timeseries attribute "rows" (committed row count);
//                root attributes "spec" and "format_version". Written in place and flushed
//                after every batch; a crash can tear it, so open() rebuilds or repairs it from
//                the log whenever the previous writer did not close it cleanly.
//
// Rows must come in strictly increasing strain: append() refuses a row whose strain does not
// exceed the last one, so a resumed run cannot duplicate a point.
//
// A ResultsFile is the single writer of its job's files (the job store's claim guarantees one
// worker per job); do not open a second one on the same directory while one is open, since
// open() may rebuild results.h5 under it. Other readers use read_timeseries(). It is THREAD-SAFE: one mutex serialises append/truncate/read, so request
// threads may read through the writer's object. read_timeseries() reads the log without a
// ResultsFile and is safe while a writer appends (a torn tail record is ignored).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lfdem/sample.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/file_attributes.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::store {

inline constexpr int kResultsFormatVersion = 1;

Status write_results_copy(std::shared_ptr<Env> env, const std::string& job_dir,
                          const std::string& spec, const std::string& out_path);

struct ResultsRecovery {
  bool rebuilt_h5 = false;          // results.h5 was recreated from the log
  std::uint64_t rows_replayed = 0;  // rows copied from the log into results.h5 on open
  std::uint64_t log_bytes_dropped = 0;  // torn or corrupt tail of the log cut off
  std::string note;                 // human-readable account, empty when nothing was done
};

class ResultsFile {
 public:
  // Opens the job's results in `job_dir` (created if absent), repairing as described above.
  // `spec` is stored as an attribute of results.h5.
  static Result<std::unique_ptr<ResultsFile>> open(std::shared_ptr<Env> env,
                                                   const std::string& job_dir,
                                                   const std::string& spec);
  ~ResultsFile();  // close()s, ignoring errors
  ResultsFile(const ResultsFile&) = delete;
  ResultsFile& operator=(const ResultsFile&) = delete;

  // Appends a batch: log + fsync first (the acknowledgement point), then results.h5 + flush.
  // kInvalidArgument (nothing written) unless strains increase strictly from the last row.
  Status append(const std::vector<Sample>& rows);
  // Drops every row with strain > `strain` from both files (used on resume from a checkpoint
  // at `strain`, so the rows the lost run wrote after it are written again, not duplicated).
  Status truncate_after(double strain);
  // Keeps the first `keep` rows (no-op if there are fewer). On resume, passing the restored
  // EngineState::output_index avoids comparing strains as floating-point numbers.
  Status truncate_rows(std::uint64_t keep);
  // Rows with strain >= from_strain, read from results.h5.
  Result<std::vector<Sample>> read(
      double from_strain = -std::numeric_limits<double>::infinity()) const;

  std::uint64_t rows() const;
  std::optional<double> last_strain() const;
  const ResultsRecovery& recovery() const { return recovery_; }

  // Writes (or replaces) root text attributes of results.h5 (the provenance); a rebuild from the
  // log loses them until they are set again (the run driver sets them on every open).
  Status set_attributes(const FileAttributes& attributes);
  // Flushes and closes results.h5 and marks it clean. Further calls fail with kConflict.
  Status close();

 private:
  struct Impl;
  explicit ResultsFile(std::unique_ptr<Impl> impl);
  friend Status write_results_copy(std::shared_ptr<Env> env, const std::string& job_dir,
                                   const std::string& spec, const std::string& out_path);

  mutable std::mutex mu_;
  std::unique_ptr<Impl> impl_;
  ResultsRecovery recovery_;
};

// Rows with strain >= from_strain from the job's results.log, without opening results.h5.
// An absent log gives no rows. Safe while a ResultsFile appends in another thread.
Result<std::vector<Sample>> read_timeseries(
    Env& env, const std::string& job_dir,
    double from_strain = -std::numeric_limits<double>::infinity());

// Writes to `out_path` a results.h5 made afresh from the job's results.log (checksummed, the
// authoritative copy), with `spec` as its attribute: what a download serves, so a results.h5
// whose bytes changed on disk is never sent (and never parsed by the daemon). Safe while a
// ResultsFile appends in another thread (its unacknowledged tail is left out).
Status write_results_copy(std::shared_ptr<Env> env, const std::string& job_dir,
                          const std::string& spec, const std::string& out_path);

}  // namespace lfdem::store
