// The study routes of lfdemd: HTTP onto StudyService (study_service.hpp), and their OpenAPI
// operations. Installed by install_routes.
#include <httplib.h>

#include <memory>

#include "lfdem/server/study_service.hpp"
#include "api/openapi_paths.hpp"
#include "api/route_helpers.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

void reply(httplib::Response& res, const Outcome<json>& out, int status = 200) {
  if (!out.ok()) return send_problem(res, out.problem());
  send_json(res, status, out.value());
}

json range(const std::string& what) {
  return json{{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2},
              {"maxItems", 2}, {"description", what}};
}

}  // namespace

void install_study_routes(Router& http, JobService& jobs, ControlBoard& board) {
  auto service = std::make_shared<StudyService>(jobs, jobs.store(), board);

  http.handle("POST", "/v1/studies/jamming",
              [service](const httplib::Request& req, httplib::Response& res) {
                const json body = json::parse(req.body, nullptr, false);
                if (body.is_discarded())
                  return send_problem(res, Problem::bad_request("the request body is not valid "
                                                                "JSON", "study"));
                auto out = service->submit_jamming(body);
                if (out.ok()) res.set_header("Location", "/v1/studies/" +
                                                             out.value()["id"].get<std::string>());
                reply(res, out, 202);
              });
  http.handle("POST", "/v1/studies/{id}/cancel",
              [service](const httplib::Request& req, httplib::Response& res) {
                reply(res, service->cancel(req.matches[1]));
              });
  http.handle("GET", "/v1/studies", [service](const httplib::Request&, httplib::Response& res) {
    reply(res, service->list());
  });
  http.handle("GET", "/v1/studies/{id}",
              [service](const httplib::Request& req, httplib::Response& res) {
                reply(res, service->get(req.matches[1]));
              });
}

void study_openapi_operations(json& ops) {
  json body{
      {"type", "object"},
      {"required", json::array({"base", "phi_range", "windows", "target_error",
                                "budget_core_hours"})},
      {"properties",
       {{"name", {{"type", "string"}}},
        {"base", {{"type", "object"},
                  {"description", "a run spec with configuration.generate and a fixed strain; "
                                  "the study sets configuration.generate.phi and control.stress"}}},
        {"phi_range", range("[lo, hi]: the volume fractions the study may place points in")},
        {"windows",
         {{"type", "object"},
          {"required", json::array({"frictionless", "frictional"})},
          {"properties",
           {{"frictionless", range("[lo, hi] sigma/sigma0; runs at sqrt(lo hi)")},
            {"frictional", range("[lo, hi] sigma/sigma0, above the frictionless window")}}}}},
        {"target_error", {{"type", "number"}, {"exclusiveMinimum", true}, {"minimum", 0},
                          {"description", "the standard error wanted on each phi_J"}}},
        {"budget_core_hours", {{"type", "number"}, {"exclusiveMinimum", true}, {"minimum", 0},
                               {"description", "the jobs' wall seconds / 3600, summed"}}},
        {"initial_phi", {{"type", "integer"}, {"minimum", 1}, {"maximum", 16}, {"default", 3},
                         {"description", "the first design's phi per regime"}}}}}};
  json id{{"name", "id"}, {"in", "path"}, {"required", true}, {"schema", {{"type", "string"}}},
          {"description", "Study id, e.g. st-000001"}};
  ops["createJammingStudy"] = {
      {"summary", "Start a jamming study that places its own points"},
      {"requestBody", {{"required", true},
                       {"content", {{"application/json", {{"schema", body}}}}}}},
      {"responses",
       {{"202", openapi_object_response("The study document; Location: /v1/studies/{id}")},
        {"400", openapi_problem_response("Invalid study; `field` names the key")},
        {"507", openapi_problem_response("The data directory's disk is full")}}}};
  ops["cancelStudy"] = {
      {"summary", "Stop a study deciding and cancel its sweep's jobs"},
      {"parameters", json::array({id})},
      {"responses", {{"200", openapi_object_response("{study, sweep_action}")},
                     {"404", openapi_problem_response("No such study")},
                     {"409", openapi_problem_response("The study is not running")}}}};
  ops["listStudies"] = {{"summary", "All studies (summaries)"},
                        {"responses", {{"200", openapi_object_response("{studies: [...]}")}}}};
  ops["getStudy"] = {
      {"summary", "A study: state, stopped, core_hours, decisions with reasons, the two fits"},
      {"parameters", json::array({id})},
      {"responses", {{"200", openapi_object_response("{id, state, stopped, core_hours, decisions, fits, "
                                             "sweep, ...}")},
                     {"404", openapi_problem_response("No such study")}}}};
}

}  // namespace lfdem::server
