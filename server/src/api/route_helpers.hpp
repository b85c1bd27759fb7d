// Shared by the route files (private to server/src): response helpers and the installers of
// the route groups. Same thread-safety as routes.hpp.
#pragma once

#include <httplib.h>

#include <nlohmann/json.hpp>

#include "lfdem/server/problem.hpp"
#include "lfdem/server/routes.hpp"
#include "api/routes_table.hpp"

namespace lfdem::server {

void send_problem(httplib::Response& res, const Problem& p);
void send_json(httplib::Response& res, int status, const nlohmann::json& doc);
// Answers a table route as its ?format= asks: json (the default) or csv, anything else a 400
// naming `format`. `make` (returning an Outcome of a type with to_csv() and to_json()) is called
// only after the format is known to be good.
template <class Make>
void send_table(const httplib::Request& req, httplib::Response& res, Make&& make) {
  const std::string format = req.has_param("format") ? req.get_param_value("format") : "json";
  if (format != "json" && format != "csv")
    return send_problem(res, Problem::bad_request("format must be json or csv", "format"));
  auto table = make();
  if (!table.ok()) return send_problem(res, table.problem());
  res.status = 200;
  if (format == "csv")
    res.set_content(table->to_csv(), "text/csv");
  else
    res.set_content(table->to_json().dump(), "application/json");
}

// Checks the bearer token; on failure sends 401 and returns false.
bool authorized(const httplib::Request& req, httplib::Response& res, const RouteConfig& cfg);

// Runs the checks of routes_guard.cpp for `row`; on refusal sends the problem, returns false.
bool admit(const RouteRow& row, const RouteConfig& cfg, const httplib::Request& req,
           httplib::Response& res);
// The pre-routing hook: Content-Length 0 when absent.
void install_request_guard(httplib::Server& http);

// /healthz, /metrics, /v1/openapi.json, and the error, exception and logging hooks.
void install_service_routes(httplib::Server& http, Router& router, JobService& service, ControlBoard& board,
                            Counters& counters, const RouteConfig& cfg);
// /v1/jobs and the job routes under it (routes.cpp).
void install_job_routes(Router& http, JobService& service);
// GET /v1/jobs/{id}/events (server-sent events).
void install_event_route(Router& http, JobService& service, ControlBoard& board,
                         Counters& counters, const RouteConfig& cfg);
// GET /v1/contract (contract.cpp).
void install_contract_route(Router& http);
// GET / and GET /ui/{name}: the embedded dashboard (web_routes.cpp).
void install_web_routes(Router& http);

// /v1/sweeps and everything under it (sweep_routes.cpp).
void install_sweep_routes(Router& http, JobService& service, ControlBoard& board,
                          Counters& counters, const RouteConfig& cfg);
// POST /v1/studies/jamming, GET /v1/studies, GET /v1/studies/{id}, POST
// /v1/studies/{id}/cancel (study_routes.cpp).
void install_study_routes(Router& http, JobService& service, ControlBoard& board);
// GET /v1/jobs/{id}/msd, POST /v1/analysis/jamming-fit (analysis_routes.cpp).
void install_analysis_routes(Router& http, JobService& service);
// GET /v1/jobs/{id}/snapshots, /snapshots/{k}, /structure and POST /v1/analysis/relaxation-fit
// (structure_routes.cpp).
void install_structure_routes(Router& http, JobService& service);

}  // namespace lfdem::server
