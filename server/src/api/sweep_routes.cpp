// The sweep routes of lfdemd: HTTP onto SweepService. Installed by install_routes.
#include <httplib.h>

#include <memory>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/sweep_service.hpp"
#include "api/route_helpers.hpp"

namespace lfdem::server {

using nlohmann::ordered_json;

namespace {

void send_ordered(httplib::Response& res, int status, const ordered_json& doc) {
  res.status = status;
  res.set_content(doc.dump(), "application/json");
}

void reply(httplib::Response& res, const Outcome<ordered_json>& out, int status = 200) {
  if (!out.ok()) return send_problem(res, out.problem());
  send_ordered(res, status, out.value());
}

// The body as ordered JSON (axes keep the user's order), or a 400 naming `field`.
Outcome<ordered_json> ordered_body(const httplib::Request& req, const std::string& field) {
  ordered_json j = ordered_json::parse(req.body, nullptr, false);
  if (j.is_discarded()) return Problem::bad_request("the request body is not valid JSON", field);
  return j;
}

}  // namespace

void install_sweep_routes(Router& http, JobService& jobs, ControlBoard& board,
                          Counters& /*counters*/, const RouteConfig& /*cfg*/) {
  // Shared by the handlers, which live as long as the server that holds them.
  auto service = std::make_shared<SweepService>(jobs, jobs.store(), board);

  http.handle("POST", "/v1/sweeps", [service](const httplib::Request& req, httplib::Response& res) {
    auto body = ordered_body(req, "sweep");
    if (!body.ok()) return send_problem(res, body.problem());
    std::optional<std::string> key;
    if (req.has_header("Idempotency-Key")) {
      key = req.get_header_value("Idempotency-Key");
      if (key->empty() || key->size() > 200)  // the same rule as POST /v1/jobs
        return send_problem(res, Problem::bad_request(
                                     "Idempotency-Key must be 1 to 200 characters",
                                     "Idempotency-Key"));
    }
    auto out = service->submit(body.value(), key);
    if (!out.ok()) return send_problem(res, out.problem());
    res.set_header("Location", "/v1/sweeps/" + out->sweep["id"].get<std::string>());
    if (!out->created) res.set_header("Idempotent-Replayed", "true");
    send_ordered(res, out->created ? 202 : 200, out->sweep);
  });

  http.handle("GET", "/v1/sweeps", [service](const httplib::Request&, httplib::Response& res) {
    reply(res, service->list());
  });

  http.handle("GET", "/v1/sweeps/{id}", [service](const httplib::Request& req, httplib::Response& res) {
    reply(res, service->get(req.matches[1]));
  });

  http.handle("GET", "/v1/sweeps/{id}/table",
           [service](const httplib::Request& req, httplib::Response& res) {
             send_table(req, res, [&] { return service->table(req.matches[1]); });
           });

  for (const std::string action : {"cancel", "pause", "resume", "retry"})
    http.handle("POST", "/v1/sweeps/{id}/" + action,
                [service, action](const httplib::Request& req, httplib::Response& res) {
                  reply(res, service->act(req.matches[1], action));
                });

  http.handle("POST", "/v1/sweeps/{id}/points",
            [service](const httplib::Request& req, httplib::Response& res) {
              auto body = ordered_body(req, "points");
              if (!body.ok()) return send_problem(res, body.problem());
              reply(res, service->add_points(req.matches[1], body.value()));
            });
}

}  // namespace lfdem::server
