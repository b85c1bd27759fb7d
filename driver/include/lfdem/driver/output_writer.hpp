// The outputs of a run, each one writer the run driver feeds at every output point: the
// time series (results.log + results.h5 through store::ResultsFile, or timeseries.csv), and
// whatever a later issue adds (snapshot files: one more class here, one more line where the
// host lists its writers). Checkpoints are not a writer: their schedule is the driver's, since
// pause, shutdown and the end write them too.
//
// The first writer a host gives the driver is the series of record: a resume cuts it back to
// the checkpoint's rows and reads them back to restore the stopping rule. A writer is used by
// one thread.
#pragma once

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "lfdem/driver/provenance.hpp"
#include "lfdem/error.hpp"
#include "lfdem/sample.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/store/results_file.hpp"
#include "lfdem/store/snapshot_file.hpp"

namespace lfdem::driver {

class OutputWriter {
 public:
  virtual ~OutputWriter() = default;
  // Before this attempt's first row: keep the first `rows` rows of earlier attempts (the rows of
  // the checkpoint resumed from, whose strain is `strain`; 0 rows when the run starts from its
  // spec) and drop the rest.
  virtual Status rewind(std::uint64_t rows, double strain) = 0;
  // One output point: its row, and the simulation standing at it (read only).
  virtual Status write(const Sample& row, const Simulation& sim) = 0;
  // The rows kept, for the series of record (others: an empty list).
  virtual Result<std::vector<Sample>> rows_kept() { return std::vector<Sample>{}; }
  virtual std::uint64_t rows() const = 0;
  // The run's provenance (provenance.hpp), given after rewind() and again, with finished_at,
  // before close() when the run completes.
  virtual Status stamp(const Provenance&) { return {}; }
  // The run ended, however: flush and close (errors fail a run that would otherwise complete).
  virtual Status close() { return {}; }
};

// results.log + results.h5 in `dir` (store::ResultsFile); the log is repaired on open, and
// `note` says what was repaired (empty when nothing was).
Result<std::unique_ptr<OutputWriter>> open_results_writer(std::shared_ptr<store::Env> env,
                                                          const std::string& dir,
                                                          const std::string& spec_text,
                                                          std::string* note);

// snapshots.log + snapshots.h5 in `dir` (store::SnapshotFile): a frame (Simulation::frame) at
// every output row whose strain is a multiple of spec.snapshot_every_strain, with its pairs
// when spec.snapshot_contacts; none when that spacing is 0. `attributes` go on snapshots.h5.
Result<std::unique_ptr<OutputWriter>> open_snapshot_writer(std::shared_ptr<store::Env> env,
                                                           const std::string& dir, const RunSpec& spec,
                                                           const store::FileAttributes& attributes,
                                                           std::string* note);

// timeseries.csv (lfdem/timeseries_csv.hpp) on a stream the caller keeps open; a fresh series
// only (rewind(n > 0) is an error). Its provenance goes to provenance.json beside `path`.
std::unique_ptr<OutputWriter> make_csv_writer(std::ostream& out, std::string path);

}  // namespace lfdem::driver
