// The analysis routes and their OpenAPI entries: GET /v1/jobs/{id}/msd and
// POST /v1/analysis/jamming-fit. The logic is in analysis_service.cpp; this file only maps HTTP.
#include "lfdem/server/analysis_service.hpp"
#include "lfdem/server/sweep_service.hpp"
#include "api/openapi_paths.hpp"
#include "api/route_helpers.hpp"

namespace lfdem::server {

using nlohmann::json;

void install_analysis_routes(Router& http, JobService& service, const RouteConfig& cfg) {
  http.handle("GET", "/v1/jobs/{id}/msd",
           [&service](const httplib::Request& req, httplib::Response& res) {
             auto doc = msd_document(service, req.matches[1]);
             if (!doc.ok()) return send_problem(res, doc.problem());
             send_json(res, 200, doc.value());
           });

  http.handle("POST", "/v1/analysis/jamming-fit",
            [&service](const httplib::Request& req, httplib::Response& res) {
              json body = json::parse(req.body, nullptr, false);
              if (body.is_discarded())
                return send_problem(
                    res, Problem::bad_request("the request body is not valid JSON", "points"));
              // {"sweep": ID, ...} is the sweep form (sweep_jamming.cpp), else {"points"}.
              auto doc = body.is_object() && body.contains("sweep")
                             ? sweep_jamming_fit(service, body)
                             : jamming_fit_request(body);
              if (!doc.ok()) return send_problem(res, doc.problem());
              send_json(res, 200, doc.value());
            });
}

namespace {

json problem_ref(const std::string& why) {
  return json{{"description", why},
              {"content", {{"application/problem+json",
                            {{"schema", {{"$ref", "#/components/schemas/Problem"}}}}}}}};
}

json reply(const std::string& why, const json& schema) {
  return json{{"description", why}, {"content", {{"application/json", {{"schema", schema}}}}}};
}

}  // namespace

void analysis_openapi_operations(json& ops) {
  const json num{{"type", "number"}};
  const json nnum{{"type", "number"}, {"nullable", true}};
  const json nums{{"type", "array"}, {"items", nnum}};
  const json pair{{"type", "array"}, {"items", num}, {"minItems", 2}, {"maxItems", 2}};
  const json slope{{"type", "object"},
                   {"description", "Mean of the MSD increments over strain >= discard_strain, "
                                   "blocking standard error (a_s^2 per unit strain)"},
                   {"properties", {{"slope", nnum}, {"std_error", nnum},
                                   {"from_strain", nnum}, {"to_strain", nnum}}}};
  const json yz_values{{"type", "object"}, {"properties", {{"y", nums}, {"z", nums}}}};
  const json yz_slopes{{"type", "object"}, {"properties", {{"y", slope}, {"z", slope}}}};
  const json msd{{"type", "object"},
                 {"properties",
                  {{"id", {{"type", "string"}}}, {"discard_strain", num}, {"strain", nums},
                   {"species", {{"type", "object"},
                                {"properties", {{"small", yz_values}, {"large", yz_values}}}}},
                   {"slopes", {{"type", "object"},
                               {"properties", {{"small", yz_slopes}, {"large", yz_slopes}}}}}}}};
  ops["getJobMsd"] = {
      {"summary", "Per-species y and z mean-square displacement (a_s^2) against strain, and the "
                  "slope over the steady window with its error"},
      {"parameters", json::array({json{{"name", "id"}, {"in", "path"}, {"required", true},
                                       {"schema", {{"type", "string"}}},
                                       {"description", "Job id"}}})},
      {"responses", {{"200", reply("MSD curves and slopes", msd)},
                     {"404", problem_ref("No such job")}}}};

  const json fit_body{{"type", "object"},
                      {"description", "either {points} or {sweep, stress_min, stress_max}"},
                      {"properties", {{"points", {{"type", "array"}, {"items", pair},
                                                  {"minItems", 2},
                                                  {"description", "[phi, eta_r] pairs"}}},
                                      {"sweep", {{"type", "string"},
                                                 {"description", "a sweep id: per phi, the mean "
                                                  "eta_r of its completed points with stress in "
                                                  "[stress_min, stress_max]"}}},
                                      {"stress_min", num}, {"stress_max", num}}}};
  const json fit{{"type", "object"},
                 {"properties", {{"phi_j", num}, {"std_error", nnum}, {"rss", nnum},
                                 {"residuals", nums}, {"points", {{"type", "array"}, {"items", pair}}},
                                 {"law", {{"type", "string"}}}}}};
  ops["fitJamming"] = {
      {"summary", "Fit phi_J in eta_r = (1 - phi/phi_J)^-2 by least squares on eta_r"},
      {"security", json::array({json{{"bearer", json::array()}}})},
      {"requestBody", {{"required", true},
                       {"content", {{"application/json", {{"schema", fit_body}}}}}}},
      {"responses", {{"200", reply("phi_J, its standard error and the residuals", fit)},
                     {"400", problem_ref("Invalid points; `field` names the entry, e.g. points[3][1]")},
                     {"401", problem_ref("Missing or invalid bearer token")}}}};
}

}  // namespace lfdem::server
