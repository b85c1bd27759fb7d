// GET /v1/contract's document (contract.hpp) and its route.
#include "lfdem/server/contract.hpp"

#include <algorithm>

#include "lfdem/spec_docs.hpp"
#include "lfdem/sample.hpp"
#include "lfdem/store/job_lifecycle.hpp"
#include "api/route_helpers.hpp"

namespace lfdem::server {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

const char* access_name(Access a) {
  switch (a) {
    case Access::kOpen: return "open";
    case Access::kStatic: return "static";
    case Access::kToken: return "token";
  }
  return "token";
}

ordered_json routes() {
  ordered_json out = ordered_json::array();
  for (const RouteRow& r : route_table())
    out.push_back({{"operation_id", r.operation_id}, {"method", r.method}, {"path", r.path},
                   {"tag", r.tag}, {"access", access_name(r.access)}, {"summary", r.summary}});
  return out;
}

ordered_json job_states() {
  ordered_json out = ordered_json::array();
  for (store::JobState s : store::all_job_states()) {
    ordered_json moves = ordered_json::array();
    for (const store::JobTransition& t : store::job_transitions())
      if (t.from == s)
        moves.push_back({{"action", store::job_action_name(t.action)},
                         {"actor", store::job_actor_name(store::job_action_actor(t.action))},
                         {"to", store::job_state_name(t.to)}});
    out.push_back({{"name", store::job_state_name(s)},
                   {"closed", store::is_closed(s)},
                   {"follow", store::job_follow_name(store::job_follow(s))},
                   {"follower_stops", store::follower_stops(s)},
                   {"transitions", std::move(moves)}});
  }
  return out;
}

ordered_json columns() {
  ordered_json out = ordered_json::array();
  for (const SampleColumn& c : sample_columns())
    out.push_back({{"name", c.name}, {"unit", c.unit}});
  return out;
}

}  // namespace

std::vector<std::string> contract_spec_keys() {
  // The run-spec schema table (engine/include/lfdem/spec_keys.def) is the one list.
  std::vector<std::string> keys;
  for (const SpecKeyPath& k : spec_key_paths()) keys.push_back(k.path);
  return keys;
}

ordered_json contract_document() {
  return ordered_json{{"routes", routes()},
                      {"job_states", job_states()},
                      {"columns", columns()},
                      {"spec_keys", contract_spec_keys()}};
}

void install_contract_route(Router& http) {
  const std::string body = contract_document().dump();
  http.handle("GET", "/v1/contract", [body](const httplib::Request&, httplib::Response& res) {
    res.status = 200;
    res.set_content(body, "application/json");
  });
}

}  // namespace lfdem::server
