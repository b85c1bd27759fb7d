// One run from its parsed spec to its end, for every host (run_host.hpp): lfdemd's worker
// threads, `lfdem worker` under Slurm and `lfdem run`.
//
//   prepare(): the initial state — the newest valid checkpoint (host.find_checkpoint), else the
//              spec's configuration (generated, file, inline) or, for configuration.from_job,
//              the parent's state through restart_from. Nothing is written.
//   run():     the writers are cut back to the checkpoint's output_index rows (or emptied), the
//              stopping rule is restored from the rows kept, the strain-0 row is written on a
//              fresh start; then output point by output point: the row to every writer, a
//              checkpoint when the strain passes the next multiple of
//              output.checkpoint_every_strain, progress. It ends at the target strain, where
//              the stopping rule says (until), on a stop request, or on an error.
//
// Ordering that makes a resume exact: a row is written (results.log fsyncs it) before the
// checkpoint at its strain, and a checkpoint is recorded by the host only after its file is
// committed; on resume every row after the checkpoint is produced again by the deterministic
// engine: no gap, no duplicate.
//
// Stop requests are read between output points (pause and shutdown then checkpoint there) and,
// through the engine's stop request, every step: a cancel interrupts the output interval at
// once; a pause or shutdown waits at most kStopGraceSeconds for the output point in progress,
// then interrupts it too (the interval's work is dropped; the run resumes from its last
// checkpoint). So a run that makes no progress still stops within that bound.
//
// Not thread-safe: one thread calls prepare() then run(); live_progress() may be read from
// another thread.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "lfdem/analysis/stop_rule.hpp"
#include "lfdem/driver/output_writer.hpp"
#include "lfdem/driver/run_host.hpp"
#include "lfdem/error.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/store/env.hpp"

namespace lfdem::driver {

// How long a pause or shutdown waits for the output point in progress before it interrupts the
// step loop (lfdemd's documented shutdown bound is this plus one checkpoint write).
constexpr double kStopGraceSeconds = 5.0;

// The next strain at which a checkpoint is due after `strain`: the next multiple of `every`
// (every > 0; infinity: never). The one place this rule is written.
double next_checkpoint_strain(double strain, double every);

struct RunOptions {
  std::shared_ptr<store::Env> env;
  // Where checkpoints are written (ckpt-<strain>.h5); empty: the run writes none.
  std::string checkpoint_dir;
  std::string spec_text;     // stored inside every checkpoint (and on snapshots.h5)
  std::string code_version;  // likewise, and on every output (provenance.hpp)
  std::string job_id;        // provenance: lfdemd's job id, "" for `lfdem run`
  std::string executor;      // provenance: "local", "slurm" or "lfdem run"
  // Where the particle snapshots go (snapshots.h5, output.snapshot_every_strain); empty: none.
  // The driver adds their writer itself, after the host's, so every host writes them alike.
  std::string snapshot_dir;
  // > 0: the engine's target strain instead of the spec's (an extended job's).
  double target_strain = 0;
  double previous_wall_seconds = 0;  // of earlier attempts, for progress
  double stop_grace_seconds = kStopGraceSeconds;
  // Threads of the engine's parallel parts (RunConfig::execution; results do not depend on it).
  int threads = 1;

  // A job's run: checkpoints and snapshots in its directory (lfdemd's workers, lfdem worker).
  static RunOptions in_job_dir(std::shared_ptr<store::Env> env, const std::string& dir,
                               std::string spec_text, std::string code_version) {
    RunOptions o;
    o.env = std::move(env);
    o.checkpoint_dir = dir;
    o.snapshot_dir = dir;
    o.spec_text = std::move(spec_text);
    o.code_version = std::move(code_version);
    return o;
  }
};

enum class RunEnd {
  kCompleted,  // at the target, or the stopping rule said so; a final checkpoint is written
  kFailed,     // reason says why
  kPaused,     // checkpointed at an output point, or interrupted (resumes from the last one)
  kCancelled,  // nothing written after the request
  kStopped,    // shutdown or a signal: as kPaused, for the host to hand the job back
};

struct RunOutcome {
  RunEnd end = RunEnd::kFailed;
  std::string reason;
  Error error;  // when kFailed: the error (its code tells a rejected spec from a failed run)
  analysis::StopDecision decision = analysis::StopDecision::kContinue;
  double strain = 0;
};

class RunDriver {
 public:
  // writers[0] is the series of record (output_writer.hpp); the spec is the one parse of it.
  RunDriver(const RunSpec& spec, RunHost& host, RunOptions options);
  ~RunDriver();
  RunDriver(const RunDriver&) = delete;
  RunDriver& operator=(const RunDriver&) = delete;

  // Builds the initial state. Errors: kInvalidArgument for a configuration or state that breaks
  // a rule (field named), kInterrupted when a stop request came during generation, others.
  Status prepare();
  void add_writer(std::unique_ptr<OutputWriter> writer);
  // Runs to the end; prepare() must have succeeded and at least one writer must be given.
  RunOutcome run();

  bool resumed() const { return resumed_from_ >= 0; }
  const Simulation* simulation() const { return sim_.get(); }
  const analysis::StopTracker& stop_tracker() const { return stop_; }
  // Strain and steps as of the last step (any thread, once prepare() has succeeded).
  LiveProgress live_progress() const;

 private:
  Status start_rows();
  bool checkpoint();
  void report(bool force);
  bool engine_should_stop();
  RunOutcome finish(RunEnd end, std::string reason = {});
  RunOutcome failed(Error e);
  Status write_row(const Sample& row);
  Status stamp_writers();

  const RunSpec& spec_;
  RunHost& host_;
  RunOptions o_;
  Provenance provenance_;  // started_at set by run(), finished_at at its end
  double every_ = 1;
  double target_ = 0;
  std::unique_ptr<Simulation> sim_;
  std::vector<std::unique_ptr<OutputWriter>> writers_;
  analysis::StopTracker stop_;
  EngineState resume_state_;  // the checkpoint's, until run() has used it
  std::uint64_t resumed_rows_ = 0;
  std::uint64_t rows_written_ = 0;
  double resumed_from_ = -1;  // strain of the checkpoint resumed from, < 0: a fresh start
  std::string last_checkpoint_file_;
  double last_checkpoint_strain_ = -1;
  double next_checkpoint_ = 0;
  Sample last_{};
  bool have_last_ = false;
  double start_strain_ = 0;
  double start_steps_ = 0;
  std::chrono::steady_clock::time_point started_;
  // The first time the step loop saw a pause or shutdown request that is still pending.
  std::chrono::steady_clock::time_point stop_seen_{};
  bool stop_pending_ = false;
  StopKind interrupted_by_ = StopKind::kNone;
};

}  // namespace lfdem::driver
