// The files a job's directory holds for an out-of-process worker (`lfdem worker --job-dir`,
// run by Slurm on a compute node) besides its results and checkpoints:
//
//   <job dir>/spec.json     the job's canonical run spec (written by lfdemd before sbatch)
//   <job dir>/status.json   the worker's heartbeat and outcome (written by the worker)
//
// Both go through Env::write_file_atomic (temp file, fsync, rename, directory fsync), the same
// protocol as checkpoints, so a reader on another node sees the old or the new file, never a
// torn one. The daemon alone opens jobs.db; the worker writes only these files, results.log /
// results.h5 (ResultsFile) and ckpt-*.h5 (write_checkpoint), and the daemon records in SQLite
// what it finds (scan_checkpoints).
//
// Free functions, no shared state: thread-safe. Strains dimensionless, times in seconds
// (wall_seconds) or ISO-8601 UTC (updated_at).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lfdem/store/env.hpp"
#include "lfdem/store/job_store.hpp"
#include "lfdem/store/status.hpp"

namespace lfdem::store {

inline constexpr const char* kSpecFileName = "spec.json";
inline constexpr const char* kStatusFileName = "status.json";

// What a worker says about its run. `state` is one of worker_states(): "running" (heartbeat),
// "completed", "failed" (reason set) or "checkpointed" (stopped on a signal after a checkpoint,
// to be resumed).
struct WorkerStatus {
  std::string state;
  std::string reason;             // why it failed, or which signal stopped it
  double strain = 0;
  double target_strain = 0;
  std::optional<double> eta_r;
  double wall_seconds = 0;        // this job's wall time over all attempts, s
  double steps_per_second = 0;
  std::uint64_t rows = 0;         // rows in results.log
  std::string checkpoint;         // newest checkpoint file written, "" if none
  std::string slurm_job_id;       // $SLURM_JOB_ID of the run that wrote it, "" outside Slurm
  int restart_count = 0;          // $SLURM_RESTART_COUNT (Slurm requeues of that job id)
  long pid = 0;
  std::string host;
  std::string updated_at;         // ISO-8601 UTC, set by write_worker_status
};

const std::vector<std::string>& worker_states();

// Writes DIR/spec.json (the canonical spec text as stored in jobs.db).
Status write_job_spec(Env& env, const std::string& job_dir, const std::string& spec);
Result<std::string> read_job_spec(Env& env, const std::string& job_dir);

// Writes DIR/status.json atomically, stamping updated_at with env.now().
Status write_worker_status(Env& env, const std::string& job_dir, WorkerStatus status);
// kNotFound when the worker has not written one; kCorruption naming the field when malformed.
Result<WorkerStatus> read_worker_status(Env& env, const std::string& job_dir);
// The parsing of read_worker_status on the file's bytes; `path` names the file in errors.
Result<WorkerStatus> parse_worker_status(const std::string& text, const std::string& path);
Status remove_worker_status(Env& env, const std::string& job_dir);

// The checkpoint files in the directory (ckpt-*.h5, temporaries excluded) as records of
// `job_id` with the file's size and whole-file checksum, lowest strain first. Only the name and
// the bytes are read: validate with read_checkpoint / load_latest_good_checkpoint.
Result<std::vector<CheckpointRecord>> scan_checkpoints(Env& env, const std::string& job_dir,
                                                       const std::string& job_id);

}  // namespace lfdem::store
