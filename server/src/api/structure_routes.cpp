// The microstructure routes and their OpenAPI entries: GET /v1/jobs/{id}/snapshots,
// GET /v1/jobs/{id}/snapshots/{k}, GET /v1/jobs/{id}/structure and
// POST /v1/analysis/relaxation-fit. The logic is in structure_service.cpp; this file only maps
// HTTP. Each handler catches what the service or the JSON library could throw (a frame too
// large to allocate, a bug) and answers 500 with a problem instead.
#include <exception>

#include "lfdem/server/structure_service.hpp"
#include "api/openapi_paths.hpp"
#include "api/route_helpers.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

template <class F>
httplib::Server::Handler guarded(F f) {
  return [f = std::move(f)](const httplib::Request& req, httplib::Response& res) {
    try {
      f(req, res);
    } catch (const std::exception& e) {
      send_problem(res, Problem::internal(std::string("the reply could not be made: ") + e.what()));
    } catch (...) {
      send_problem(res, Problem::internal("the reply could not be made"));
    }
  };
}

void reply_json(httplib::Response& res, const Outcome<json>& doc) {
  if (!doc.ok()) return send_problem(res, doc.problem());
  send_json(res, 200, doc.value());
}

}  // namespace

void install_structure_routes(Router& http, JobService& service) {
  http.handle("GET", "/v1/jobs/{id}/snapshots",
              guarded([&service](const httplib::Request& req, httplib::Response& res) {
                reply_json(res, snapshot_list(service, req.matches[1]));
              }));

  http.handle("GET", "/v1/jobs/{id}/snapshots/{k}",
              guarded([&service](const httplib::Request& req, httplib::Response& res) {
                const std::string format =
                    req.has_param("format") ? req.get_param_value("format") : "json";
                auto reply = snapshot_reply(service, req.matches[1], req.matches[2], format);
                if (!reply.ok()) return send_problem(res, reply.problem());
                res.status = 200;
                res.set_content(reply.value().body, reply.value().content_type);
              }));

  http.handle("GET", "/v1/jobs/{id}/structure",
              guarded([&service](const httplib::Request& req, httplib::Response& res) {
                reply_json(res, structure_document(service, req.matches[1]));
              }));

  http.handle("POST", "/v1/analysis/relaxation-fit",
              guarded([&service](const httplib::Request& req, httplib::Response& res) {
                const json body = json::parse(req.body, nullptr, false);
                if (body.is_discarded())
                  return send_problem(res, Problem::bad_request("the request body is not valid JSON"));
                reply_json(res, relaxation_fit_request(service, body));
              }));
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

json job_id() {
  return json{{"name", "id"}, {"in", "path"}, {"required", true},
              {"schema", {{"type", "string"}}}, {"description", "Job id"}};
}

json object_of(const json& properties) {
  return json{{"type", "object"}, {"properties", properties}};
}

}  // namespace

void structure_openapi_operations(json& ops) {
  const json num{{"type", "number"}};
  const json nnum{{"type", "number"}, {"nullable", true}};
  const json integer{{"type", "integer"}, {"minimum", 0}};
  const json nums{{"type", "array"}, {"items", num}, {"nullable", true}};
  const json species = object_of({{"small", num}, {"large", num}});

  ops["listJobSnapshots"] = {
      {"summary", "The job's snapshots so far: index and strain of each frame"},
      {"parameters", json::array({job_id()})},
      {"responses",
       {{"200", reply("The frames, oldest first (empty when the job has none yet)",
                      object_of({{"id", {{"type", "string"}}},
                                 {"snapshots", {{"type", "array"},
                                                {"items", object_of({{"index", integer},
                                                                     {"strain", num}})}}}}))},
        {"404", problem_ref("No such job")}}}};

  const json frame = object_of(
      {{"index", integer}, {"strain", num}, {"time", num}, {"shear_rate", num},
       {"box", object_of({{"Lx", num}, {"Ly", num}, {"Lz", num}, {"shift", num}})},
       {"particles", {{"type", "object"},
                      {"description", "per particle: position, displacement, velocity, "
                                      "angular_velocity ([x, y, z] each), radius, species "
                                      "(0 small, 1 large)"}}},
       {"pairs", {{"type", "object"},
                  {"description", "per interacting pair: i, j, contact_state (0 none, 1 static, "
                                  "2 sliding), gap, normal, and the forces by source"}}},
       {"units", {{"type", "object"}, {"additionalProperties", {{"type", "string"}}}}}});
  ops["getJobSnapshot"] = {
      {"summary", "One snapshot of the job as JSON, extended XYZ or a LAMMPS text dump"},
      {"parameters",
       json::array({job_id(),
                    json{{"name", "k"}, {"in", "path"}, {"required", true}, {"schema", integer},
                         {"description", "Frame index, from GET /v1/jobs/{id}/snapshots"}},
                    json{{"name", "format"}, {"in", "query"}, {"required", false},
                         {"schema", {{"type", "string"},
                                     {"enum", {"json", "extxyz", "lammps-dump"}},
                                     {"default", "json"}}},
                         {"description", "json (default), extxyz or lammps-dump"}}})},
      {"responses",
       {{"200", {{"description", "The frame (lengths in a_s; units names each field's unit)"},
                 {"content", {{"application/json", {{"schema", frame}}},
                              {"text/plain", {{"schema", {{"type", "string"}}}}}}}}},
        {"400", problem_ref("k is not a frame index, or format is not one of the three")},
        {"404", problem_ref("No such job, or no frame k (field k)")}}}};

  const json structure_frame = object_of(
      {{"index", integer}, {"strain", num}, {"psi", species}, {"layer_spacing", species},
       {"psi_baseline", species},
       {"count", object_of({{"small", integer}, {"large", integer}})},
       {"contacts_per_particle", object_of({{"ss", num}, {"sl", num}, {"ll", num}})}});
  const json g_r = object_of({{"r", nums}, {"ss", nums}, {"sl", nums}, {"ll", nums},
                              {"strain_min", nnum}, {"frames", integer}});
  ops["getJobStructure"] = {
      {"summary", "Per frame: the layering order parameter psi and its layer spacing for each "
                  "species, with N_s and the psi of a uniform random configuration of N_s; "
                  "contacts per particle by pair type. Over strain >= analysis.discard_strain: "
                  "the partial pair distribution functions"},
      {"parameters", json::array({job_id()})},
      {"responses",
       {{"200", reply("The structure measures (lengths in a_s)",
                      object_of({{"id", {{"type", "string"}}}, {"discard_strain", num},
                                 {"frames", {{"type", "array"}, {"items", structure_frame}}},
                                 {"g_r", g_r}}))},
        {"404", problem_ref("No such job")}}}};

  const json pair{{"type", "array"}, {"items", num}, {"minItems", 2}, {"maxItems", 2}};
  const json body{
      {"type", "object"},
      {"description", "either {job, column, strain_min, strain_max} or {points}"},
      {"properties",
       {{"job", {{"type", "string"}, {"description", "a job id"}}},
        {"column", {{"type", "string"}, {"default", "eta_r"},
                    {"description", "a time-series column of the job"}}},
        {"strain_min", num},
        {"strain_max", num},
        {"points", {{"type", "array"}, {"items", pair}, {"description", "[strain, value] pairs"}}}}}};
  const json errors = object_of({{"A", nnum}, {"B", nnum}, {"C", nnum}});
  ops["fitRelaxation"] = {
      {"summary", "Fit y = A exp(-B strain) + C by nonlinear least squares, with standard errors"},
      {"requestBody", {{"required", true},
                       {"content", {{"application/json", {{"schema", body}}}}}}},
      {"responses",
       {{"200", reply("The fit",
                      object_of({{"A", nnum}, {"B", nnum}, {"C", nnum}, {"std_errors", errors},
                                 {"rss", nnum}, {"points", integer},
                                 {"bounded", {{"type", "boolean"}}},
                                 {"law", {{"type", "string"}}}}))},
        {"400", problem_ref("Invalid body or too few points; `field` names the entry")},
        {"404", problem_ref("No such job")}}}};
}

}  // namespace lfdem::server
