// Root attributes the store writes on its HDF5 files as (name, text) pairs, in order: "spec",
// "code_version" and the run's provenance (job_id, spec_hash, host, executor, started_at,
// finished_at: lfdem/driver/provenance.hpp says what each holds).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "lfdem/store/status.hpp"

namespace lfdem::store {

using FileAttributes = std::vector<std::pair<std::string, std::string>>;

// The provenance every output file carries, in this order (code_version first).
inline constexpr const char* kProvenanceNames[] = {"code_version", "job_id",     "spec_hash",  "host",
                                                   "executor",     "started_at", "finished_at"};

// The provenance attributes (kProvenanceNames) of the HDF5 file at `path` that it has, in that
// order: results.h5, snapshots.h5 or a checkpoint. kNotFound for a missing file.
Result<FileAttributes> read_provenance(const std::string& path);

}  // namespace lfdem::store
