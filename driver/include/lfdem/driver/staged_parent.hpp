// The state a configuration.from_job run starts from, staged in the run's own directory for a
// worker that cannot read jobs.db (`lfdem worker` under Slurm):
//
//   <job dir>/parent/ckpt-<strain>.h5   the parent's pinned checkpoint, as checked by lfdemd
//
// lfdemd checks the parent (server/from_job.hpp: recorded, checksum, radii) and stages it before
// sbatch; the worker reads the newest file there that validates. A file in the checkpoint format
// (store/checkpoint.hpp), in a subdirectory so it is never taken for one of the run's own.
// Free functions, no shared state.
#pragma once

#include <string>

#include "lfdem/error.hpp"
#include "lfdem/state.hpp"
#include "lfdem/store/env.hpp"

namespace lfdem::driver {

inline constexpr const char* kStagedParentDir = "parent";

Status stage_parent_state(store::Env& env, const std::string& job_dir, const EngineState& state,
                          const std::string& spec_text, const std::string& code_version);
Result<EngineState> read_staged_parent_state(store::Env& env, const std::string& job_dir);

}  // namespace lfdem::driver
