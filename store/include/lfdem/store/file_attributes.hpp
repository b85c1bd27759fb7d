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

class Env;

// results.h5 and snapshots.h5 are remade from their logs (a rebuild after a crash, every
// download copy), and the logs hold only rows and frames: the root attributes their writers
// set (the provenance) are kept beside them too, in `<h5_path>.attrs` (a text file, "name=value"
// lines with \ and newlines escaped, then the FNV-1a 64 of the lines before), written
// atomically through `env`. The loader returns {} when the file is absent or fails its check,
// so a damaged side file costs a copy its provenance, never its data.
Status save_attributes_beside(Env& env, const std::string& h5_path, const FileAttributes& attributes);
FileAttributes load_attributes_beside(Env& env, const std::string& h5_path);
// `into` with each of `more` replacing the attribute of its name or appended.
void merge_attributes(FileAttributes& into, const FileAttributes& more);

}  // namespace lfdem::store
