// Where a job's files live under the data directory. Pure functions of their arguments.
//
//   <data-dir>/jobs.db                    the SQLite job table (plus -wal, -shm)
//   <data-dir>/jobs/<id>/ckpt-*.h5        checkpoints
//   <data-dir>/jobs/<id>/results.h5       time series (HDF5, derived from the log)
//   <data-dir>/jobs/<id>/results.log      time series (append-only, authoritative)
#pragma once

#include <string>

namespace lfdem::store {

std::string database_path(const std::string& data_dir);
std::string job_dir(const std::string& data_dir, const std::string& job_id);
// The inverse: the job id a job directory is named after (its last path component), as
// `lfdem worker --job-dir DIR` learns it.
std::string job_id_of_dir(std::string dir);
inline constexpr const char* kResultsFileName = "results.h5";
inline constexpr const char* kResultsLogName = "results.log";

// `text` with every path below `data_dir` (as given, and made absolute) shown relative to it:
// what a job's error and an HTTP problem say, so no reply shows where the data directory is.
std::string relative_to_data_dir(std::string text, const std::string& data_dir);

// True for names a download may serve: "results.h5" and "ckpt-*.h5" (no slashes, no "..").
bool is_servable_file_name(const std::string& name);

}  // namespace lfdem::store
