// The OpenAPI 3.0 operations of the sweep routes (sweep_routes.cpp), by operationId, added to
// /v1/openapi.json under their route table rows' paths.
#include <nlohmann/json.hpp>

#include "api/openapi_paths.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

json sweep_id() {
  return json{{"name", "id"}, {"in", "path"}, {"required", true},
              {"schema", {{"type", "string"}}}, {"description", "Sweep id, e.g. s-000001"}};
}

json bearer() { return json::array({json{{"bearer", json::array()}}}); }

json sweep_action(const std::string& summary) {
  return json{{"summary", summary},
              {"parameters", json::array({sweep_id()})},
              {"security", bearer()},
              {"responses",
               {{"200", openapi_object_response("{action, changed: [{job_id, from, to}], unchanged: "
                                        "[{job_id, state}], sweep}")},
                {"401", openapi_problem_response("Missing or invalid bearer token")},
                {"404", openapi_problem_response("No such sweep")}}}};
}

}  // namespace

void sweep_openapi_operations(json& ops) {
  json body_schema{
      {"type", "object"},
      {"required", json::array({"base", "axes"})},
      {"properties",
       {{"name", {{"type", "string"}}},
        {"base", {{"type", "object"}, {"description", "a run spec, as POST /v1/jobs takes"}}},
        {"axes",
         {{"type", "object"},
          {"description", "{\"<dotted path into the run spec>\": [values, ...]}, order kept"},
          {"additionalProperties", {{"type", "array"}}}}},
        {"replicas", {{"type", "integer"}, {"minimum", 1}, {"default", 1},
                      {"description", "each point k times, configuration.generate.seed = base + r"}}},
        {"mode", {{"type", "string"}, {"enum", json::array({"product", "zip"})},
                  {"default", "product"}}},
        {"chain",
         {{"type", "object"},
          {"description", "a ramp: the points along `axis` run one after another, each from the "
                          "previous point's final state (configuration.from_job)"},
          {"required", json::array({"axis", "order"})},
          {"properties",
           {{"axis", {{"type", "string"}, {"description", "one of the axes (numeric values)"}}},
            {"order", {{"type", "string"},
                       {"enum", json::array({"up", "down", "up-down"})}}}}}}}}}};
  ops["createSweep"] = {{"summary", "Create a sweep: one job per grid point (existing jobs of equal spec reused)"},
        {"security", bearer()},
        {"parameters",
         json::array({json{{"name", "Idempotency-Key"}, {"in", "header"}, {"required", false},
                           {"schema", {{"type", "string"}}}}})},
        {"requestBody", {{"required", true},
                         {"content", {{"application/json", {{"schema", body_schema}}}}}}},
        {"responses",
         {{"202", openapi_object_response("The sweep document; Location: /v1/sweeps/{id}")},
          {"200", openapi_object_response("Idempotent replay: the first sweep")},
          {"400", openapi_problem_response("Invalid sweep; `field` names the axis, the detail the grid point")},
          {"401", openapi_problem_response("Missing or invalid bearer token")},
          {"409", openapi_problem_response("Idempotency-Key reused with another body")}}}};
  ops["listSweeps"] = {{"summary", "All sweeps (summaries)"},
               {"responses", {{"200", openapi_object_response("{sweeps: [...]}")}}}};
  ops["getSweep"] = {{"summary", "A sweep: axes, points with their jobs and states, progress"},
               {"parameters", json::array({sweep_id()})},
               {"responses", {{"200", openapi_object_response("The sweep document")},
                              {"404", openapi_problem_response("No such sweep")}}}};
  ops["getSweepTable"] = {{"summary", "One row per point: axis values, state, strain, and each /result quantity's "
                    "mean, std_error and drift"},
        {"parameters",
         json::array({sweep_id(), json{{"name", "format"}, {"in", "query"}, {"required", false},
                                       {"schema", {{"type", "string"},
                                                   {"enum", json::array({"json", "csv"})}}}}})},
        {"responses", {{"200", openapi_object_response("{columns, rows} or text/csv")},
                       {"404", openapi_problem_response("No such sweep")}}}};
  ops["addSweepPoints"] = {{"summary", "Add axis values ({axes}) or explicit points ({points}); existing points stay"},
        {"parameters", json::array({sweep_id()})},
        {"security", bearer()},
        {"responses", {{"200", openapi_object_response("The sweep document with `added` indices")},
                       {"400", openapi_problem_response("Invalid points; `field` names the axis")},
                       {"404", openapi_problem_response("No such sweep")},
                       {"409", openapi_problem_response("The sweep is chained: its points are fixed")}}}};
  ops["cancelSweep"] = sweep_action("Cancel every queued, running or paused job");
  ops["pauseSweep"] = sweep_action("Pause every queued or running job");
  ops["resumeSweep"] = sweep_action("Queue every paused job again");
  ops["retrySweep"] = sweep_action("Requeue every failed job (error cleared)");
}

}  // namespace lfdem::server
