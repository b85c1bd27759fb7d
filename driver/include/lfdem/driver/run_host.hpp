// What differs between the hosts of a run (lfdemd's worker threads, `lfdem worker` under Slurm,
// `lfdem run --out DIR`), behind one small interface the run driver (run_driver.hpp) calls:
// where the run's earlier checkpoints and its parent's state come from, where a committed
// checkpoint is recorded, where progress goes, and whether someone asked the run to stop.
//
// Every call comes from the thread that runs the driver, except stop_requested(), which the
// engine polls once per integration step from that same thread while another thread may be
// posting the request: an implementation reads an atomic or takes a short lock.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "lfdem/error.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/state.hpp"
#include "lfdem/store/checkpoint.hpp"

namespace lfdem::driver {

// Why a run should stop before its end. kPause and kShutdown keep the work (a checkpoint at the
// current output point); kCancel drops it (cancelled, or the job is no longer this run's).
enum class StopKind { kNone, kPause, kCancel, kShutdown };

// What a progress report carries. Strains dimensionless, times in wall seconds.
struct RunProgress {
  double strain = 0;
  double target_strain = 0;
  std::optional<double> eta_r;  // of the latest row
  double wall_seconds = 0;      // of the whole job, earlier attempts included
  double steps_per_second = 0;  // of this attempt
  double strain_per_second = 0;
  std::uint64_t rows = 0;      // in the series of record
  std::uint64_t rows_written = 0;  // by this attempt
  std::string checkpoint;      // newest checkpoint file written or resumed from, "" if none
};

class RunHost {
 public:
  virtual ~RunHost() = default;

  // The newest checkpoint of this run that validates (none: start from the spec), with the
  // newer ones that did not. An error stops the run (failed).
  virtual Result<store::CheckpointSearch> find_checkpoint() = 0;
  // The state a configuration.from_job run starts from (before restart_from).
  virtual Result<EngineState> parent_state(const ConfigurationSource& source) = 0;
  // A checkpoint file was committed in the run's directory: record it where the host keeps the
  // job. An error is logged; the run goes on (the file stays and a later one supersedes it).
  virtual Status record_checkpoint(const store::CheckpointWritten& written) = 0;
  // Progress after each row and at the ends (force: write it now, whatever the throttle).
  virtual void progress(const RunProgress& p, bool force) = 0;
  // Polled between output points and, through the engine's stop request, every step.
  virtual StopKind stop_requested() = 0;
  virtual void log(const std::string& message) = 0;
};

}  // namespace lfdem::driver
