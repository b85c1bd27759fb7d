// The job table: a SQLite database (WAL mode, busy timeout, foreign keys on) holding every job
// with its spec, state, progress, timestamps, attempts, error and owner, plus the list of
// committed checkpoints of each job.
//
// JobStore owns a small pool of SQLite connections (one per concurrently calling thread,
// handed out under a mutex) and is THREAD-SAFE: any number of threads may call any method at
// once. Every claim and state change runs in a BEGIN IMMEDIATE transaction, so two workers
// never claim the same job and a late update never overwrites a newer state; writers queue
// on SQLite's lock for up to `busy_timeout_ms` instead of failing with "database is locked".
//
// Strains are dimensionless (cumulated shear strain); times are ISO-8601 UTC strings taken
// from Env::now(); wall_seconds is wall-clock seconds spent running, summed over attempts.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lfdem/store/env.hpp"
#include "lfdem/store/job_lifecycle.hpp"
#include "lfdem/store/status.hpp"
#include "lfdem/store/study_records.hpp"
#include "lfdem/store/sweep_records.hpp"

struct sqlite3;

namespace lfdem::store {

struct Progress {
  double strain = 0;              // strain reached (after a resume: the checkpoint's strain)
  double target_strain = 0;       // total strain of the run
  std::optional<double> eta_r;    // latest relative viscosity, none before the first row
  double wall_seconds = 0;        // s, wall clock spent running, all attempts
  double steps_per_second = 0;    // latest integration rate, 1/s
};

struct CheckpointRecord {
  std::string job_id;
  double strain = 0;
  std::string file;          // name inside the job directory, e.g. "ckpt-00001.0000.h5"
  std::string committed_at;  // ISO-8601 UTC
  std::uint64_t bytes = 0;
  std::string checksum;      // whole-file checksum, "fnv1a64:<16 hex>" (see checkpoint.hpp)
};

struct Job {
  std::string id;    // "j-000001", assigned in creation order, never reused
  std::string name;
  int priority = 0;  // higher runs first; ties go to the older job
  JobState state = JobState::kQueued;
  std::string spec;       // run spec JSON text
  std::string spec_hash;  // "fnv1a64:<hex>" of the canonical (key-sorted, compact) spec JSON
  std::optional<std::string> idempotency_key;
  Progress progress;
  std::string created_at;
  std::optional<std::string> started_at;   // first claim
  std::string updated_at;
  std::optional<std::string> finished_at;  // entering completed, failed or cancelled
  int attempts = 0;                         // claims so far
  std::optional<std::string> error;         // why it failed (set by fail())
  // The worker holding the job: set by a claim, cleared by that worker's end of the run
  // (complete, fail, release) or, after a user's pause or cancel, by its let_go once it has
  // stopped (job_states.def, "The owner"). No claim takes a job that has one.
  std::optional<std::string> owner;
  std::optional<std::string> executor;      // "local" or "slurm": who ran the latest claim
  std::optional<std::string> slurm_job_id;  // the latest sbatch's job id (slurm executor)
  std::vector<CheckpointRecord> checkpoints;  // oldest (lowest strain) first
};

struct NewJob {
  std::string name;
  int priority = 0;
  std::string spec;            // must parse as a JSON object
  double target_strain = 0;    // the spec's total strain, as the caller's parser read it
  std::optional<std::string> idempotency_key;
};

struct CreateResult {
  Job job;
  bool created = true;  // false: the idempotency key was already used, `job` is the first one
};

struct ListOptions {
  std::optional<JobState> state;  // filter; none = all
  int limit = 50;                 // clamped to [1, 1000]
  std::string cursor;             // from the previous page's next_cursor; empty = first page
};

struct JobPage {
  std::vector<Job> jobs;    // in id (creation) order
  std::string next_cursor;  // empty when this was the last page; opaque to callers
};

struct StoreOptions {
  int busy_timeout_ms = 5000;
};

class JobStore {
 public:
  // Opens or creates the database at `path` (creating its directory), applies the schema
  // and checks schema_version. `env` supplies the clock. Refuses (kCorruption, a message
  // saying what to do) a database that fails PRAGMA quick_check, and an empty database
  // (new or truncated to 0 bytes) beside a jobs/ directory that holds job directories.
  static Result<std::unique_ptr<JobStore>> open(const std::string& path,
                                                std::shared_ptr<Env> env,
                                                StoreOptions options = {});
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  static constexpr int kSchemaVersion = 6;  // 2: sweeps; 3: executor, slurm_job_id; 4: index;
                                            // 5: chains (ramps); 6: studies

  // Inserts a queued job. With an idempotency key already in use, returns the existing job
  // (created = false) when its spec_hash equals this spec's, kConflict otherwise.
  Result<CreateResult> create(const NewJob& job);
  Result<Job> get(const std::string& id);
  Result<JobPage> list(const ListOptions& options);

  // Atomically takes the best queued job that no worker holds (owner empty: highest priority,
  // then oldest): state -> running,
  // owner = worker, attempts + 1, started_at set on the first claim, progress.strain reset to
  // the newest recorded checkpoint's strain (0 without one). std::nullopt when none is queued.
  // `executor` is recorded on the job (and slurm_job_id cleared: a new claim, a new sbatch).
  Result<std::optional<Job>> claim_next(const std::string& worker,
                                        const std::string& executor = "local");

  // The Slurm job id of the running job's current claim, stored as soon as sbatch returns it;
  // clears the job's error (an earlier sbatch failure). kConflict unless running under worker.
  Status set_slurm_job_id(const std::string& id, const std::string& worker,
                          const std::string& slurm_job_id);
  // running (under worker) -> queued, keeping `error` on the job: a submission that failed
  // and will be retried (sbatch refused it, the controller was down).
  Result<Job> release_with_error(const std::string& id, const std::string& worker,
                                 const std::string& error);

  // Only while the job is running under `worker`; otherwise kConflict and nothing changes
  // (a late update from a worker that lost the job, or on a closed job, is dropped).
  Status update_progress(const std::string& id, const std::string& worker, const Progress& p);

  // State changes; each checks the transition and reports kConflict naming the current state
  // when it is not allowed, kNotFound for an unknown id. All return the job after the change.
  Result<Job> cancel(const std::string& id);  // queued|running|paused -> cancelled
  Result<Job> pause(const std::string& id);   // queued|running -> paused
  Result<Job> resume(const std::string& id);  // paused -> queued
  // running (owned by worker) -> completed, recording `final_progress` in the same
  // transaction: kInvalidArgument (nothing changes) unless a checkpoint at final_progress.strain
  // is recorded, so a completed job always holds its final state and strain.
  Result<Job> complete(const std::string& id, const std::string& worker,
                       const Progress& final_progress);
  // running (owned by worker) -> failed.

  Result<Job> fail(const std::string& id, const std::string& worker, const std::string& error);
  // running (owned by worker) -> queued: a clean shutdown hands the job back.
  Result<Job> release(const std::string& id, const std::string& worker);
  // The worker's run has returned: it lets go of the job it held (owner cleared) when a user's
  // pause or cancel left the job in its hands. Nothing changes when `worker` does not hold the
  // job, or holds it running (its end is recorded by complete, fail or release).
  Status let_go(const std::string& id, const std::string& worker);
  // completed -> queued with a larger total strain; sets progress.target_strain and the spec's
  // top-level "strain" member to `new_target_strain` (kInvalidArgument unless it exceeds the
  // strain reached). `check`, when given, sees the new spec text inside the transaction and
  // can refuse it (its Status is returned, nothing changes): the caller validates the spec the
  // job will run exactly as a submission's, so an extend a worker would refuse never lands.
  Result<Job> extend(const std::string& id, double new_target_strain,
                     const std::function<Status(const std::string& new_spec)>& check = {});
  // The named methods above are `apply` of their action (job_states.def): the action's
  // transition from the current state, kConflict when it has none there; `worker`, when
  // given, must own the job.
  Result<Job> apply(const std::string& id, JobAction action,
                    const std::optional<std::string>& worker = std::nullopt,
                    const std::optional<std::string>& error = std::nullopt);
  // The general form: `to` must be reachable from the current state by a plain action of
  // job_states.def; `worker`, when given, must own the job. Prefer the named methods.
  Result<Job> set_state(const std::string& id, JobState to,
                        const std::optional<std::string>& worker = std::nullopt,
                        const std::optional<std::string>& error = std::nullopt);

  // Call after the checkpoint file is durably in place (write_checkpoint returned ok).
  // Allowed while the job is queued, running or paused (a pause writes its checkpoint after
  // the state changed); kConflict on a closed job. Re-recording the same file replaces it.
  Status record_checkpoint(const CheckpointRecord& record);
  Result<std::vector<CheckpointRecord>> list_checkpoints(const std::string& id);  // by strain

  // Jobs a dead process left running go back to queued (owner cleared) so that a worker
  // resumes them from their last checkpoint, and its workers' holds on jobs in other states
  // (paused or cancelled while running) are cleared. Call once at daemon start, before any
  // worker claims. Returns the ids requeued.
  // Jobs whose owner is `keep_owner` are left alone (the slurm executor adopts its own).
  Result<std::vector<std::string>> requeue_orphans(const std::string& keep_owner = "");

  // failed -> queued, a user's retry of a failed job: clears error,
  // owner and finished_at; a worker resumes it from its newest good checkpoint, if any.
  // kConflict for any other state.
  Result<Job> retry(const std::string& id);

  // The job to reuse for a spec of this hash ("fnv1a64:<hex>", as Job::spec_hash): the newest
  // completed one, else the newest queued, running or paused one; none when no such job.
  // Failed and cancelled jobs are never reused.
  Result<std::optional<Job>> find_job_by_spec_hash(const std::string& spec_hash);

  // ---- Sweeps (sweep_store.cpp) ----
  // Inserts the sweep, its new jobs and its points, kSweepPointsPerTransaction points per write
  // transaction (the first one also inserts the sweep): an error in the first stores nothing,
  // an error in a later one (an I/O failure) leaves the points stored so far, which a repeated
  // add_sweep_points of the same points completes. More than kMaxPointsPerSweep: kConflict,
  // nothing stored. A point whose spec hash matches a reusable job (find_job_by_spec_hash, jobs
  // made earlier in the same call included) gets that job with reused = true. An idempotency
  // key in use returns the first sweep (created = false) when body_hash is equal, kConflict
  // otherwise.
  Result<SweepCreateResult> create_sweep(const NewSweep& sweep);
  Result<Sweep> get_sweep(const std::string& id);
  Result<std::vector<Sweep>> list_sweeps();  // creation order, points included
  // Replaces the sweep's axes text and adds the points whose (values, replica) the sweep does
  // not hold yet, with the next indices, in transactions as create_sweep (the axes change with
  // the first). kConflict, nothing changed, when the sweep would then hold more than
  // kMaxPointsPerSweep points. Returns the sweep and, in `added`, the indices created.
  Result<Sweep> add_sweep_points(const std::string& id, const std::string& axes,
                                 const std::vector<NewSweepPoint>& points,
                                 std::vector<int>* added = nullptr);
  Status set_point_error(const std::string& sweep_id, int index,
                         const std::optional<std::string>& error);

  // ---- Chains of sweeps (chain_store.cpp) ----
  // The waiting links of every sweep whose predecessor is not waiting itself, oldest sweep
  // first; `parent_job` is the predecessor point's job (none when the predecessor stopped).
  struct WaitingLink {
    std::string sweep_id;
    ChainLink link;
    std::optional<std::string> parent_job;
    std::optional<std::string> parent_reason;  // why the predecessor stopped
  };
  Result<std::vector<WaitingLink>> ready_links();
  // Submits a waiting link: inserts its job (spec `job_spec`, canonical) and its sweep point in
  // one transaction. kConflict when the link no longer waits (another call took it).
  Result<std::string> submit_link(const std::string& sweep_id, int index,
                                  const std::string& job_spec, double target_strain);
  // Stops a waiting link with the reason (kConflict when it no longer waits).
  Status stop_link(const std::string& sweep_id, int index, const std::string& reason);
  // Every stopped link of the sweep waits again (after a retry of its failed points); the
  // chain thread stops again those whose predecessor is still failed or cancelled.
  Status reopen_links(const std::string& sweep_id);

  // ---- Studies (study_store.cpp) ----
  // Inserts the sweep with its points and jobs, the study and its first decisions (decision i
  // gets the job of sweep point i) in one transaction: all or nothing. At most
  // kSweepPointsPerTransaction points (kInvalidArgument otherwise).
  Result<Study> create_study(const NewStudy& study);
  Result<Study> get_study(const std::string& id);  // decisions included
  Result<std::vector<Study>> list_studies();        // creation order, decisions included
  // Appends decision d.index to a running study. kConflict, nothing changed, unless d.index is
  // the number of decisions held (a decision is never made twice) and the study is running.
  Status add_study_decision(const std::string& id, const StudyDecisionRecord& d);
  // Records the job a decision acted on (applied_at now). kConflict when it already has one.
  Status set_study_decision_job(const std::string& id, int index, const std::string& job_id);
  // running -> `state` ("stopped" with `stopped` "target" or "budget", "failed" or
  // "cancelled") with the reason; kConflict when the study is not running.
  Status close_study(const std::string& id, const std::string& state,
                     const std::optional<std::string>& stopped, const std::string& reason);

  // Number of jobs in every state (all states present, zeros included), for /metrics.
  Result<std::map<JobState, std::int64_t>> count_by_state();

 private:
  class Pool;
  JobStore(std::shared_ptr<Env> env, std::unique_ptr<Pool> pool, std::string data_dir);
  // With an action: the table's transition of that action from the current state (kConflict
  // when it does not apply). Without: a plain transition to `wanted` (set_state).
  Result<Job> change_state(const std::string& id, std::optional<JobAction> action,
                           std::optional<JobState> wanted,
                           const std::optional<std::string>& worker,
                           const std::optional<std::string>& error);

  // One write transaction on job `id`: loads it, runs `change` on it (a Status that is not ok
  // rolls everything back and is returned), reloads it and commits. Returns the job as changed.
  Result<Job> update_job(const std::string& id,
                         const std::function<Status(sqlite3*, const Job&)>& change);

  std::shared_ptr<Env> env_;
  std::unique_ptr<Pool> pool_;
  std::string data_dir_;  // parent of jobs.db; job directories are data_dir_/jobs/<id>
};

}  // namespace lfdem::store
