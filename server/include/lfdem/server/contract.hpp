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

// Every dotted path a run spec may carry, in the schema table's order (spec_keys.def, through
// lfdem_spec's spec_key_paths()): the one place the contract learns the spec's keys.
std::vector<std::string> contract_spec_keys();

}  // namespace lfdem::server
