// A from_job run's parent state in its own directory (staged_parent.hpp).
#include "lfdem/driver/staged_parent.hpp"

#include "lfdem/driver/store_errors.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/env.hpp"

namespace lfdem::driver {

Status stage_parent_state(store::Env& env, const std::string& job_dir, const EngineState& state,
                          const std::string& spec_text, const std::string& code_version) {
  const std::string dir = store::join_path(job_dir, kStagedParentDir);
  auto w = store::write_checkpoint(env, dir, state, spec_text, code_version);
  return from_store(w.ok() ? store::Status() : w.status(), "cannot stage the parent's state");
}

Result<EngineState> read_staged_parent_state(store::Env& env, const std::string& job_dir) {
  const std::string dir = store::join_path(job_dir, kStagedParentDir);
  auto found = store::load_latest_good_checkpoint_in_dir(env, dir);
  if (!found.ok()) return from_store(found.status(), "configuration.from_job: no staged parent state").error();
  if (!found->record)
    return Error::invalid("configuration.from_job",
                          "has no valid staged state in " + std::string(kStagedParentDir) +
                              "/ (lfdemd stages the parent's checkpoint before sbatch)");
  return std::move(found->data->state);
}

}  // namespace lfdem::driver
