// The ramps of chained sweeps: a waiting link of a chain (store::ChainLink) is submitted once
// its predecessor point's job has completed, as that point's spec with configuration
// {"from_job": <the predecessor's job>} through JobService::prepare_submission (the same check
// and from_strain pinning as POST /v1/jobs), so a chained run is the one a user would get by
// submitting the points one by one with from_job. A predecessor that failed or was cancelled,
// or a link that cannot start from it, stops the rest of its chain with the reason.
//
// The state is the store's (sweep_links): the daemon's chain thread calls advance_chains
// periodically, and a restart picks up every link whose predecessor completed meanwhile.
// Private to server/src. Thread-safe (the store's transactions decide who submits a link).
#pragma once

#include <functional>
#include <string>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/store/job_store.hpp"

namespace lfdem::server {

// One pass over the ready links; returns how many were submitted or stopped. Errors reading
// the store are logged and the link is left waiting for the next pass.
int advance_chains(const JobService& jobs, store::JobStore& store, ControlBoard& board,
                   const std::function<void(const std::string&)>& log);

}  // namespace lfdem::server
