// Runs that start where another job ended ("configuration": {"from_job": "ID"}): finding and
// checking the parent's checkpoint, at submission (JobService::submit) and again when a worker
// builds the engine (job_runner.cpp), which then starts from restart_from(state, seed)
// (lfdem/state.hpp).
//
// The stored spec pins the parent's state: at submission the daemon sets
// configuration.from_strain to the parent's final strain (unless the caller gave a strain, which
// must be one of the parent's recorded checkpoints), so extending the parent later changes
// neither what the child starts from nor its spec hash.
//
// Problems are 400s naming "configuration.from_job" (or "configuration.from_strain" for a
// strain the parent has no checkpoint at), with the reason in the detail:
//   "configuration.from_job names j-000004, which is running, not completed".
// Free functions over the thread-safe store and env: thread-safe. Strains are dimensionless.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lfdem/server/problem.hpp"
#include "lfdem/state.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/job_store.hpp"

namespace lfdem::server {

struct ParentState {
  std::string job_id;
  double strain = 0;  // strain of the parent's checkpoint
  std::string file;   // its file name in the parent's job directory
  EngineState state;  // as checkpointed (counters not reset)
};

// Reads and checks the parent's checkpoint: the job exists; with require_completed (submission)
// it is completed; the checkpoint at from_strain (none: at the parent's final strain) is
// recorded and validates against its recorded checksum; its particle count and radii are those
// the parent's spec describes (following from_job links back to a generated or file
// configuration).
Outcome<ParentState> load_parent_state(store::JobStore& store, store::Env& env,
                                       const std::string& data_dir, const std::string& parent_id,
                                       std::optional<double> from_strain, bool require_completed);

// For a worker that cannot read jobs.db (the slurm executor's `lfdem worker`): when `job` is a
// from_job run without a checkpoint of its own, checks its parent's pinned state as above and
// stages it in the job's directory (lfdem/driver/staged_parent.hpp). Empty when done or not
// needed, else why the job cannot run (to be recorded as its failure).
std::string stage_parent_for_worker(store::JobStore& store, store::Env& env,
                                    const std::string& data_dir, const store::Job& job,
                                    const std::string& code_version);

// Empty when `state` holds exactly `radii` (count, then each radius to 1e-12 relative), else
// why not, e.g. "holds 30 particles where its spec describes 60".
std::string radii_mismatch(const EngineState& state, const std::vector<double>& radii);

}  // namespace lfdem::server
