// The API contract of lfdemd: the facts its clients would otherwise copy by hand, as one small
// JSON document served at GET /v1/contract and written at build time by lfdemd_contract
// (server/tools/contract_gen.cpp) into the header lfdemctl compiles against. Keys, exactly:
//   routes      [{operation_id, method, path, tag, access, summary}]  (route_table())
//   job_states  [{name, closed, follow, follower_stops, transitions: [{action, actor, to}]}]
//               (job_states.def; follow is "follow", "stop_ok" or "stop_error")
//   columns     [{name, unit}]  (sample_columns(), the time series in CSV order)
//   spec_keys   ["control.stress", ...]  (contract_spec_keys())
// Pure functions over immutable tables: safe from any thread.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lfdem::server {

nlohmann::ordered_json contract_document();

// Every dotted path a run spec may carry, sorted. The one place the contract learns the spec's
// keys: today the leaves of the parser's canonical form of a few probe specs (engine/spec has
// no public key table yet); point it at the schema table once there is one.
std::vector<std::string> contract_spec_keys();

}  // namespace lfdem::server
