// The stopping rule (lfdem/analysis/stop_rule.hpp) applied to a job's result rows: the runner
// rebuilds its tracker from them after a resume from a checkpoint, so a resumed run stops at the
// same row as an uninterrupted one, and /v1/jobs/{id}/result derives from them why a completed
// job stopped (no column in the job table). Pure functions; thread-safe.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/analysis/stop_rule.hpp"
#include "lfdem/sample.hpp"
#include "lfdem/store/job_store.hpp"

namespace lfdem::server {

// Replaces the tracker's rows by `rows` (strain and eta_r) and returns the decision at the last.
analysis::StopDecision restore_stop_tracker(analysis::StopTracker& tracker,
                                            const std::vector<Sample>& rows);

// /result's "stopped": null unless the job is completed; then the rule's decision at the last
// row, "converged", "max_strain" or "strain" (null if the rows do not end where the rule stops,
// which only a damaged results file would show).
nlohmann::json stopped_field(store::JobState state, const analysis::StopRule& rule,
                             const std::vector<Sample>& rows);

}  // namespace lfdem::server
