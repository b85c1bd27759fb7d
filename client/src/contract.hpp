// What lfdemctl knows of lfdemd's API: the contract generated at build time from the server's
// own tables (lfdem_contract.hpp, written by lfdemd_contract; GET /v1/contract serves the same
// document). Routes are contract::route::<operationId> constants, so a route the server drops
// fails to compile here; job states and where a follower stops come from its job_states.
// Pure functions over a document parsed once: thread-safe.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "lfdem_contract.hpp"

namespace lfdemctl {

// The generated contract, parsed (the document GET /v1/contract serves).
const nlohmann::json& contract_document();

// A route template with its {id} filled in, and `name` in its second placeholder if it has
// one ({name}, {k}), both percent-encoded.
std::string route_path(const char* path_template, const std::string& id,
                       const std::string& name = {});

// A follower (submit --wait, watch, sweep watch) stops at this state: nothing happens to the
// job without a user's action. False for a state the contract does not know.
bool follower_stops(const std::string& state);
// The follower stopped well there (completed, or paused and resumable): exit status 0.
bool stopped_ok(const std::string& state);

}  // namespace lfdemctl
