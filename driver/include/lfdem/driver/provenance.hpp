// Where an output file came from, the same on every file of a run: results.h5, snapshots.h5 and
// each checkpoint as root attributes (store/file_attributes.hpp's names), and timeseries.csv
// through its sidecar provenance.json (a `#` line would break the readers that take line 1 as
// the header: csv.DictReader, pandas.read_csv without comment='#', `head -1`).
//
//   code_version  the build's (lfdem/build_info.hpp: release+git describe)
//   job_id        lfdemd's job id ("j-000001"); "" for `lfdem run`
//   spec_hash     FNV-1a 64 (16 hex digits) of the canonical spec, every default filled in:
//                 the hash `lfdem run` prints; equal specs give equal hashes on any host
//   host          the machine's host name
//   executor      "local" (an lfdemd worker thread), "slurm" (`lfdem worker`), "lfdem run"
//   started_at    when this attempt started, UTC ISO 8601 ("2026-12-23T22:15:04Z")
//   finished_at   when the run completed; "" until then. A checkpoint's: when it was written.
#pragma once

#include <string>

#include "lfdem/store/file_attributes.hpp"

namespace lfdem::driver {

struct Provenance {
  std::string code_version, job_id, spec_hash, host, executor, started_at, finished_at;

  // In kProvenanceNames order.
  store::FileAttributes attributes() const;
  // One JSON object with the same names (provenance.json).
  std::string json_text() const;
};

// Now, UTC, to the second: "2026-12-23T22:15:04Z".
std::string utc_now();
// gethostname(), or "unknown".
std::string host_name();

}  // namespace lfdem::driver
