// The analysis routes and their OpenAPI entries: GET /v1/jobs/{id}/msd,
// POST /v1/analysis/jamming-fit and POST /v1/analysis/wyart-cates. The logic is in
// analysis_service.cpp and sweep_jamming.cpp; this file only maps HTTP.
#include "lfdem/server/analysis_service.hpp"
#include "lfdem/server/sweep_service.hpp"
#include "api/openapi_paths.hpp"
#include "api/route_helpers.hpp"

namespace lfdem::server {

using nlohmann::json;

void install_analysis_routes(Router& http, JobService& service) {
  http.handle("GET", "/v1/jobs/{id}/msd",
           [&service](const httplib::Request& req, httplib::Response& res) {
             auto doc = msd_document(service, req.matches[1]);
             if (!doc.ok()) return send_problem(res, doc.problem());
             send_json(res, 200, doc.value());
           });

  // The two fits of a sweep's table take {"sweep": ID, ...} (the sweep form) or inline
  // {"points": [...]}; one handler shape serves both.
  using SweepFit = Outcome<json> (*)(const JobService&, const json&);
  using PointsFit = Outcome<json> (*)(const json&);
  const auto fit_route = [&http, &service](const char* path, SweepFit of_sweep, PointsFit of_points) {
    http.handle("POST", path,
                [&service, of_sweep, of_points](const httplib::Request& req, httplib::Response& res) {
                  json body = json::parse(req.body, nullptr, false);
                  if (body.is_discarded())
                    return send_problem(
                        res, Problem::bad_request("the request body is not valid JSON", "points"));
                  auto doc = body.is_object() && body.contains("sweep") ? of_sweep(service, body)
                                                                        : of_points(body);
                  if (!doc.ok()) return send_problem(res, doc.problem());
                  send_json(res, 200, doc.value());
                });
  };
  fit_route("/v1/analysis/jamming-fit", sweep_jamming_fit, jamming_fit_request);  // sweep_jamming.cpp
  fit_route("/v1/analysis/wyart-cates", sweep_wyart_cates, wyart_cates_request);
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

json described(json schema, const std::string& description) {
  schema["description"] = description;
  return schema;
}

}  // namespace

void analysis_openapi_operations(json& ops) {
  const json num{{"type", "number"}};
  const json nnum{{"type", "number"}, {"nullable", true}};
  const json nums{{"type", "array"}, {"items", nnum}};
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

  const json weights{{"type", "string"}, {"enum", json::array({"se", "none"})},
                     {"description", "se: each point by 1/eta_r_se^2; none: unweighted (the "
                                     "paper's method). Absent: se when every point has an "
                                     "error, none when none has"}};
  const json free_or_number{{"oneOf", json::array({json{{"type", "string"},
                                                        {"enum", json::array({"fit"})}},
                                                   json{{"type", "number"},
                                                        {"exclusiveMinimum", true},
                                                        {"minimum", 0}}})}};
  const json point{{"type", "array"}, {"items", num}, {"minItems", 2}, {"maxItems", 3},
                   {"description", "[phi, eta_r] or [phi, eta_r, eta_r_se]"}};
  const json fit_body{
      {"type", "object"},
      {"description", "either {points} or {sweep, stress_min, stress_max} or {sweep, rate_min, "
                      "rate_max}; weights, exponent, prefactor, seed with either"},
      {"properties",
       {{"points", {{"type", "array"}, {"items", point}, {"minItems", 3},
                    {"description", "[phi, eta_r] pairs (unweighted) or [phi, eta_r, eta_r_se] "
                                    "triples"}}},
        {"sweep", {{"type", "string"},
                   {"description", "a sweep id: per phi, the mean eta_r (and the error of that "
                                   "mean) of its fitted table rows (aggregated over replicas) "
                                   "whose measured stress or rate lies in the window"}}},
        {"stress_min", num}, {"stress_max", num}, {"rate_min", num}, {"rate_max", num},
        {"weights", weights},
        {"exponent", described(free_or_number, "alpha: fit, or fixed (default 2)")},
        {"prefactor", described(free_or_number, "A: fit, or fixed (default 1)")},
        {"seed", {{"type", "integer"}, {"minimum", 0}, {"default", 1},
                  {"description", "seed of the parametric bootstrap"}}}}}};
  const json value_error{{"type", "object"},
                         {"properties", {{"value", num}, {"std_error", nnum}}}};
  const json fit{
      {"type", "object"},
      {"properties",
       {{"phi_j", num},
        {"std_error", {{"type", "number"}, {"nullable", true},
                       {"description", "from the curvature of chi2 (weighted when errors are "
                                       "given)"}}},
        {"bootstrap_std_error", {{"type", "number"}, {"nullable", true},
                                 {"description", "sd of phi_J over 200 seeded refits of the law "
                                                 "plus each point's error"}}},
        {"chi2_per_dof", nnum}, {"dof", {{"type", "integer"}}}, {"weights", weights},
        {"exponent", value_error}, {"prefactor", value_error}, {"rss", nnum},
        {"residuals", nums}, {"normalized_residuals", nums},
        {"points", {{"type", "array"}, {"items", point}}}, {"law", {{"type", "string"}}},
        {"warning", {{"type", "string"}, {"nullable", true}}},
        {"sweep", {{"type", "object"},
                   {"description", "the sweep form: {id, window, <window>_min, <window>_max, "
                                   "groups: [{phi, eta_r, eta_r_se, points, job_ids}], left_out: the "
                                   "same for each phi whose pooled eta_r is not above the law's floor (1, A, or 0 with a free prefactor), with a reason, "
                                   "not fitted}"}}}}}};
  ops["fitJamming"] = {
      {"summary", "Fit phi_J in eta_r = A (1 - phi/phi_J)^-alpha, weighted by the points' errors"},
      {"security", json::array({json{{"bearer", json::array()}}})},
      {"requestBody", {{"required", true},
                       {"content", {{"application/json", {{"schema", fit_body}}}}}}},
      {"responses", {{"200", reply("phi_J, its standard errors, chi2/dof and the residuals", fit)},
                     {"400", problem_ref("Invalid points; `field` names the entry, e.g. points[3][1]")},
                     {"401", problem_ref("Missing or invalid bearer token")},
                     {"404", problem_ref("No such sweep")}}}};

  const json quad{{"type", "array"}, {"items", num}, {"minItems", 3}, {"maxItems", 4},
                  {"description", "[phi, sigma, eta_r, eta_r_se] (sigma in sigma0), or "
                                  "[phi, sigma, eta_r] unweighted"}};
  const json wc_body{{"type", "object"},
                     {"description", "either {points} or {sweep}"},
                     {"properties", {{"points", {{"type", "array"}, {"items", quad},
                                                 {"minItems", 5}}},
                                     {"sweep", {{"type", "string"},
                                                {"description", "a sweep id: every fitted "
                                                 "table row (aggregated over replicas) at its "
                                                 "measured stress"}}},
                                     {"weights", weights}}}};
  json four{{"type", "object"}, {"properties", json::object()}};
  for (const char* k : {"phi_j0", "phi_jmu", "sigma_star", "beta"}) four["properties"][k] = nnum;
  const json wc{
      {"type", "object"},
      {"properties",
       {{"phi_j0", num}, {"phi_jmu", num}, {"sigma_star", num}, {"beta", num},
        {"std_errors", four},
        {"correlation", {{"type", "object"},
                         {"description", "correlation[a][b] of the four parameters"},
                         {"additionalProperties", {{"type", "object"},
                                                   {"additionalProperties", nnum}}}}},
        {"chi2_per_dof", nnum}, {"dof", {{"type", "integer"}}}, {"weights", weights},
        {"residuals", nums}, {"normalized_residuals", nums}, {"law", {{"type", "string"}}},
        {"warning", {{"type", "string"}, {"nullable", true}}},
        {"points", {{"type", "array"},
                    {"description", "inline form: the points as sent; sweep form: {phi, sigma, "
                                    "sigma_se, rate, eta_r, eta_r_se, replicas, f_measured, "
                                    "f_fit, phi_j_fit, job_ids} per fitted row"},
                    {"items", json::object()}}},
        {"sweep", {{"type", "string"}}}}}};
  ops["fitWyartCates"] = {
      {"summary", "Fit phi_J(sigma) = f phi_Jmu + (1 - f) phi_J0, f = exp(-(sigma*/sigma)^beta), "
                  "eta_r = (1 - phi/phi_J(sigma))^-2 to every point at once"},
      {"security", json::array({json{{"bearer", json::array()}}})},
      {"requestBody", {{"required", true},
                       {"content", {{"application/json", {{"schema", wc_body}}}}}}},
      {"responses", {{"200", reply("The four parameters, their errors and correlation", wc)},
                     {"400", problem_ref("Invalid points or too few; `field` names the entry")},
                     {"401", problem_ref("Missing or invalid bearer token")},
                     {"404", problem_ref("No such sweep")}}}};
}

}  // namespace lfdem::server
