// The OpenAPI 3.0 description of lfdemd's HTTP API, served at /v1/openapi.json. The operations
// are those of route_table() (routes_table.hpp); this file adds their parameters, bodies,
// responses and the shared schemas. Pure functions.
#include <nlohmann/json.hpp>

#include <stdexcept>
#include <utility>

#include "lfdem/server/routes.hpp"
#include "lfdem/spec_docs.hpp"
#include "lfdem/store/job_store.hpp"
#include "api/openapi_paths.hpp"
#include "api/routes_table.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

json ref(const std::string& name) { return json{{"$ref", "#/components/schemas/" + name}}; }

json content(const std::string& type, const json& schema) {
  return json{{type, json{{"schema", schema}}}};
}

// A success response whose JSON schema is the route row's response_schema.
json described(const std::string& why) { return json{{"description", why}}; }

json param(const std::string& name, const std::string& in, const json& schema,
           const std::string& description, bool required = false) {
  return json{{"name", name}, {"in", in}, {"schema", schema},
              {"description", description}, {"required", required || in == "path"}};
}

json id_param() { return param("id", "path", json{{"type", "string"}}, "Job id, e.g. j-000001"); }

json errors(json responses, bool mutating) {
  responses["400"] = openapi_problem_response("Invalid input; `field` names the offending field");
  responses["404"] = openapi_problem_response("No such job");
  if (mutating) {
    responses["401"] = openapi_problem_response("Missing or invalid bearer token");
    responses["409"] = openapi_problem_response("The job's state does not allow this");
  }
  return responses;
}

// A job action; its body and response schemas are the route row's.
json action(const std::string& summary) {
  return json{{"summary", summary},
              {"parameters", json::array({id_param()})},
              {"security", json::array({json{{"bearer", json::array()}}})},
              {"responses", errors(json{{"200", described("The job after the change")}}, true)}};
}

json schemas() {
  json num{{"type", "number"}};
  json nnum{{"type", "number"}, {"nullable", true}};
  json str{{"type", "string"}};
  json nstr{{"type", "string"}, {"nullable", true}};
  json s;
  s["Problem"] = {{"type", "object"},
                  {"description", "RFC 9457 problem details"},
                  {"properties", {{"type", str}, {"title", str}, {"status", {{"type", "integer"}}},
                                  {"detail", str}, {"field", str}}}};
  s["Progress"] = {{"type", "object"},
                   {"properties", {{"strain", num}, {"target_strain", num}, {"fraction", num},
                                   {"eta_r", nnum}, {"wall_seconds", num},
                                   {"seconds_left", nnum}, {"steps_per_second", num}}}};
  s["Checkpoint"] = {{"type", "object"},
                     {"properties", {{"strain", num}, {"file", str}, {"committed_at", str}}}};
  s["Job"] = {
      {"type", "object"},
      {"properties",
       {{"id", str}, {"name", str}, {"priority", {{"type", "integer"}}},
        {"state", {{"type", "string"}, {"enum", lfdem::store::job_state_names()}}},
        {"spec", ref("RunSpec")}, {"spec_hash", str}, {"progress", ref("Progress")},
        {"created_at", str}, {"started_at", nstr}, {"updated_at", str}, {"finished_at", nstr},
        {"attempts", {{"type", "integer"}}},
        {"checkpoints", {{"type", "array"}, {"items", ref("Checkpoint")}}}, {"error", nstr},
        {"links", {{"type", "object"}, {"additionalProperties", str}}},
        {"warnings", {{"type", "array"}, {"items", str},
                      {"description", "In the submit response only: what the spec likely does "
                                      "not mean (analysis.discard_strain beyond the run's strain)"}}}}}};
  s["JobPage"] = {{"type", "object"},
                  {"properties", {{"jobs", {{"type", "array"}, {"items", ref("Job")}}},
                                  {"next_cursor", nstr}}}};
  // The run spec's schema is generated from its one table (lfdem/spec_docs.hpp); a submitted
  // body may add the daemon's own top-level keys.
  s["RunSpec"] = run_spec_schema();
  s["RunSpec"]["properties"]["name"] = {{"type", "string"},
                                        {"description", "a label for the job (submit only)"}};
  s["RunSpec"]["properties"]["priority"] = {
      {"type", "integer"}, {"description", "higher runs first (submit only)"}};
  s["Timeseries"] = {{"type", "object"},
                     {"properties", {{"columns", {{"type", "array"}, {"items", str}}},
                                     {"rows", {{"type", "array"},
                                               {"items", {{"type", "array"}, {"items", nnum}}}}}}}};
  json nint{{"type", "integer"}, {"nullable", true}};
  json nbool{{"type", "boolean"}, {"nullable", true}};
  s["Estimate"] = {{"type", "object"},
                   {"description", "Steady-state mean, blocking standard error and drift flag; "
                                   "null where the window is too short to define them"},
                   {"properties", {{"mean", nnum}, {"std_error", nnum},
                                   {"samples", {{"type", "integer"}}}, {"block_size", nint},
                                   {"blocks", nint}, {"plateau", {{"type", "boolean"}}},
                                   {"drift", nbool}}}};
  s["Result"] = {{"type", "object"},
                 {"properties", {{"id", str}, {"state", str}, {"final", {{"type", "boolean"}}},
                                 {"discard_strain", num}, {"method", str}, {"method_detail", str},
                                 {"window", {{"type", "object"}}},
                                 {"stopped", {{"type", "string"}, {"nullable", true},
                                              {"enum", {"converged", "max_strain", "strain"}}}},
                                 {"quantities", {{"type", "object"},
                                                 {"additionalProperties", ref("Estimate")}}},
                                 {"links", {{"type", "object"}}}}}};
  json objects{{"type", "array"}, {"items", {{"type", "object"}}}};
  s["Contract"] = {{"type", "object"},
                   {"description", "What clients read instead of copying: the routes, the job "
                                   "states with their transitions and whether a follower stops "
                                   "there, the time-series columns and the run spec's keys"},
                   {"required", {"routes", "job_states", "columns", "spec_keys"}},
                   {"properties", {{"routes", objects}, {"job_states", objects},
                                   {"columns", objects},
                                   {"spec_keys", {{"type", "array"}, {"items", str}}}}}};
  s["Extend"] = {{"type", "object"}, {"required", {"strain"}}, {"properties", {{"strain", num}}}};
  s["Version"] = {{"type", "object"},
                  {"description", "The build serving: code_version in every output file is "
                                  "version+git (the release number alone outside a git checkout)"},
                  {"required", {"version", "git", "build_type", "compiler"}},
                  {"properties", {{"version", {{"type", "string"}, {"example", "0.1.0"}}},
                                  {"git", {{"type", "string"},
                                           {"description", "git describe --always --dirty at "
                                                           "configure time; empty outside git"}}},
                                  {"build_type", {{"type", "string"}, {"example", "Release"}}},
                                  {"compiler", {{"type", "string"}, {"example", "GNU 12.2.0"}}}}}};
  return s;
}

// The details of each operation (parameters, bodies, responses) by operationId; the path,
// method, tag, summary and access are the route table row's.
json operation_details() {
  json ops;
  json submit{{"summary", "Submit a run"},
              {"parameters", json::array({param("Idempotency-Key", "header", json{{"type", "string"}},
                                                "A retried submit with the same key returns the first job")})},
              {"security", json::array({json{{"bearer", json::array()}}})},
              {"responses", errors(json{{"202", described("Queued; Location names the job")},
                                        {"200", described("Idempotent replay: the first job")},
                                        {"413", openapi_problem_response("Body too large")}},
                                   true)}};
  json list{{"summary", "List jobs"},
            {"parameters", json::array({param("state", "query", json{{"type", "string"}}, "Filter by state"),
                                        param("limit", "query", json{{"type", "integer"}, {"minimum", 1}, {"maximum", 1000}}, "Page size"),
                                        param("cursor", "query", json{{"type", "string"}}, "next_cursor of the previous page")})},
            {"responses", errors(json{{"200", described("A page of jobs")}}, false)}};
  ops["submitJob"] = submit;
  ops["listJobs"] = list;
  ops["getJob"] = {{"summary", "One job"}, {"parameters", json::array({id_param()})},
                                     {"responses", errors(json{{"200", described("The job")}}, false)}};
  json ts_ok{{"description", "Rows with strain first"},
             {"content", {{"text/csv", {{"schema", {{"type", "string"}}}}}}}};
  ops["getJobTimeseries"] = {
      {"summary", "The time series, while running and after"},
      {"parameters", json::array({id_param(),
                                  param("columns", "query", json{{"type", "string"}}, "Comma-separated column names"),
                                  param("from_strain", "query", json{{"type", "number"}}, "Rows with strain >= this"),
                                  param("format", "query", json{{"type", "string"}, {"enum", {"json", "csv"}}}, "json (default) or csv")})},
      {"responses", errors(json{{"200", ts_ok}}, false)}};
  ops["getJobResult"] = {
      {"summary", "Steady-state means, blocking standard errors and drift flags over strain >= analysis.discard_strain"},
      {"parameters", json::array({id_param()})},
      {"responses", errors(json{{"200", described("Estimates and file links")}}, false)}};
  ops["getJobFile"] = {
      {"summary", "Download results.h5, snapshots.h5 or a checkpoint file of the job"},
      {"parameters", json::array({id_param(), param("name", "path", json{{"type", "string"}}, "results.h5, snapshots.h5 or ckpt-*.h5")})},
      {"responses", errors(json{{"200", {{"description", "The HDF5 file"},
                                         {"content", {{"application/x-hdf5", {{"schema", {{"type", "string"}, {"format", "binary"}}}}}}}}}}, false)}};
  ops["cancelJob"] = action("Cancel a queued, running or paused job");
  ops["pauseJob"] = action("Checkpoint and stop a job; it keeps its place");
  ops["resumeJob"] = action("Queue a paused job again");
  ops["extendJob"] = action("Continue a completed job to a larger total strain");
  ops["getJobEvents"] = {
      {"summary", "Server-sent events: `progress` with the job document, then `end`"},
      {"parameters", json::array({id_param()})},
      {"responses", errors(json{{"200", {{"description", "text/event-stream"},
                                         {"content", {{"text/event-stream", {{"schema", {{"type", "string"}}}}}}}}},
                                {"503", openapi_problem_response("Too many open event streams")}}, false)}};
  ops["getHealth"] = {{"summary", "Liveness"},
                                {"responses", {{"200", {{"description", "ok"}}}, {"503", {{"description", "stopping"}}}}}};
  ops["getMetrics"] = {{"summary", "Prometheus metrics: jobs by state, steps/s, queue length"},
                                {"responses", {{"200", {{"description", "text/plain; version=0.0.4"},
                                                        {"content", {{"text/plain", {{"schema", {{"type", "string"}}}}}}}}}}}};
  ops["getDashboard"] = {{"summary", "The dashboard: jobs, a job's plots, a sweep's flow curves"},
                          {"responses", {{"200", {{"description", "text/html"},
                                                  {"content", {{"text/html", {{"schema", {{"type", "string"}}}}}}}}}}}};
  ops["getDashboardFile"] = {{"summary", "The dashboard's scripts, style sheet and Chart.js, embedded in lfdemd"},
                                  {"parameters", json::array({param("name", "path", json{{"type", "string"}}, "e.g. lfdem.js, chart.js, style.css")})},
                                  {"responses", {{"200", {{"description", "The file"}}},
                                                 {"404", openapi_problem_response("No such file")}}}};
  ops["getContract"] = {{"summary", "The API contract"},
                                    {"responses", {{"200", described("The contract")}}}};
  ops["getVersion"] = {{"summary", "The build"},
                       {"responses", {{"200", {{"description", "Release, git commit, build type, compiler"}}}}}};
  ops["getOpenApi"] = {{"summary", "This document"},
                                        {"responses", {{"200", {{"description", "OpenAPI 3 document"}}}}}};
  sweep_openapi_operations(ops);
  study_openapi_operations(ops);
  analysis_openapi_operations(ops);
  structure_openapi_operations(ops);
  return ops;
}

}  // namespace

// The document: one operation per row of route_table(), in table order, with the row's path,
// operationId, tag, summary and security, and the details (parameters, bodies, responses) of
// operation_details(). A row without details, or details without a row, is a bug caught here.
std::string openapi_document(const std::string& version) {
  const json details = operation_details();
  json paths = json::object();
  std::size_t described = 0;
  for (const RouteRow& row : route_table()) {
    const std::string method = row.method == std::string("GET") ? "get" : "post";
    if (!details.contains(row.operation_id))
      throw std::logic_error(std::string("openapi: no details for ") + row.operation_id);
    json op = details[row.operation_id];
    ++described;
    op["operationId"] = row.operation_id;
    op["tags"] = json::array({row.tag});
    if (op.contains("summary") && op["summary"] != row.summary && !op.contains("description"))
      op["description"] = op["summary"];
    op["summary"] = row.summary;
    json& responses = op["responses"];
    if (row.request_schema) {
      if (!row.json_body || op.contains("requestBody"))
        throw std::logic_error(std::string("openapi: ") + row.operation_id +
                               ": a request schema needs json_body and no second body");
      op["requestBody"] = {{"required", true},
                           {"content", content("application/json", ref(row.request_schema))}};
    }
    if (row.response_schema) {
      for (auto& [code, r] : responses.items()) {
        if (code.empty() || code[0] != '2') continue;
        if (r.contains("content") && r["content"].contains("application/json"))
          throw std::logic_error(std::string("openapi: ") + row.operation_id +
                                 ": the response schema is the row's; say it once");
        r["content"]["application/json"] = {{"schema", ref(row.response_schema)}};
      }
    }
    if (row.access == Access::kToken) {
      op["security"] = json::array({json{{"bearer", json::array()}}});
      responses["401"] = openapi_problem_response("Missing or invalid bearer token (when the daemon has one)");
    } else {
      op["security"] = json::array();  // explicitly open, whatever the token
    }
    if (method == "post") {
      responses["403"] = openapi_problem_response("Origin is not the daemon's own (a cross-origin page)");
      if (row.json_body)
        responses["415"] = openapi_problem_response("The body is not application/json");
    }
    responses["405"] = openapi_problem_response("Another method than this path serves; Allow lists them");
    paths[row.path][method] = op;
  }
  if (details.size() != described)
    throw std::logic_error("openapi: operation details for a route that is not in route_table()");
  json tags = json::array();
  for (const auto& [name, what] : {std::pair<const char*, const char*>{"jobs", "Runs: submit, follow, control, results"},
                                   {"sweeps", "Grids of runs over spec parameters"},
                                   {"studies", "Studies that place their own runs"},
                                   {"analysis", "Fits and derived curves"},
                                   {"service", "Liveness, metrics and this document"},
                                   {"dashboard", "The embedded web pages (static, no data)"}})
    tags.push_back(json{{"name", name}, {"description", what}});
  json doc{{"openapi", "3.0.3"},
           {"info", {{"title", "lfdemd job service"}, {"version", version},
                     {"description", "Submit LF-DEM runs, follow them, fetch their results. "
                                     "With --token-file every operation but /healthz and the "
                                     "dashboard's static files needs the bearer token."},
                     // The repository's LICENSE file (tests/server: OpenApi.LicenseIsTheRepositorys).
                     {"license", {{"name", "BSD-3-Clause"},
                                  {"url", "https://spdx.org/licenses/BSD-3-Clause.html"}}}}},
           {"servers", json::array({json{{"url", "http://127.0.0.1:8080"},
                                         {"description", "the default --listen address"}}})},
           {"security", json::array({json{{"bearer", json::array()}}})},
           {"tags", tags},
           {"paths", paths},
           {"components", {{"schemas", schemas()},
                           {"securitySchemes", {{"bearer", {{"type", "http"}, {"scheme", "bearer"},
                                                            {"description", "the first line of --token-file"}}}}}}}};
  return doc.dump(2);
}

}  // namespace lfdem::server
