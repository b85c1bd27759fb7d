// /healthz, /metrics, /v1/openapi.json and the hooks every request passes through.
#include <exception>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/daemon.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/metrics.hpp"
#include "http/connection_guard.hpp"
#include "api/route_helpers.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

// The body of a 500 when even building the problem failed (out of memory).
constexpr const char* kLastResortProblem =
    R"({"type":"/problems/internal-error","title":"Internal error","status":500,)"
    R"("detail":"the request could not be served"})";

Problem problem_for_status(int status, const httplib::Request& req) {
  Problem p;
  p.status = status;
  switch (status) {
    case 404:
      p.title = "Not found";
      p.detail = "no route " + req.method + " " + req.path;
      break;
    case 405:
      p.title = "Method not allowed";
      p.detail = req.method + " is not allowed on " + req.path + "; allowed: " +
                 allowed_methods(req.path);
      break;
    case 413:
      p.title = "Payload too large";
      p.detail = "the request body exceeds the server's limit";
      p.field = "body";
      break;
    case 416:
      p.title = "Range not satisfiable";
      p.detail = "the Range header must be byte ranges (bytes=FIRST-LAST, one per request)";
      p.field = "Range";
      break;
    case 414:
      p.title = "URI too long";
      p.detail = "the request target is too long";
      break;
    default:
      p.title = status >= 500 ? "Internal error" : "Bad request";
      p.detail = "the request could not be served";
  }
  return p;
}

}  // namespace

void install_service_routes(httplib::Server& http, Router& router, JobService& service, ControlBoard& board,
                            Counters& counters, const RouteConfig& cfg) {
  // Every reply says it is not to be framed (the dashboard's pause and cancel buttons must not
  // be clickjacked) and loads nothing but the daemon's own files.
  httplib::Headers headers;
  for (const auto& [name, value] : security_headers()) headers.emplace(name, value);
  http.set_default_headers(std::move(headers));
  // httplib calls the error handler and the logger outside its try around the handlers, so
  // neither may throw (ConnectionGuard::serve would still catch it, at the cost of the answer).
  httplib::Server::HandlerWithResponse on_error = [](const httplib::Request& req,
                                                      httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    try {
      // No row for this method, but one for the path: the method is wrong, not the path.
      if (res.status == 404) {
        const std::string allow = allowed_methods(req.path);
        if (!allow.empty()) {
          res.status = 405;
          res.set_header("Allow", allow);
        }
      }
      send_problem(res, problem_for_status(res.status, req));
    } catch (...) {
      res.status = 500;
      res.set_content(kLastResortProblem, "application/problem+json");
    }
    return httplib::Server::HandlerResponse::Handled;
  };
  http.set_error_handler(on_error);
  http.set_exception_handler(
      [log = cfg.log](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unexpected error";
        try {
          if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        try {
          const Problem p = Problem::internal(what);
          if (log) log(req.method + " " + reply_text(req.path) + " threw: " + reply_text(p.detail));
          send_problem(res, p);
        } catch (...) {
          res.status = 500;
          res.set_content(kLastResortProblem, "application/problem+json");
        }
      });
  http.set_logger([&counters](const httplib::Request&, const httplib::Response& res) {
    counters.http_requests++;
    if (res.status >= 500) counters.http_errors++;
  });

  // A full disk makes the daemon "degraded" with a 503: it answers reads, but cannot take or
  // finish work until space is freed (the disk field says how much there is).
  router.handle("GET", "/healthz",
                [&board, &service, cfg](const httplib::Request&, httplib::Response& res) {
                  const bool stopping = board.stopping();
                  json disk = service.disk_document();
                  const bool full = disk["state"] == "full";
                  send_json(res, stopping || full ? 503 : 200,
                            json{{"status", stopping ? "stopping" : full ? "degraded" : "ok"},
                                 {"version", cfg.version},
                                 {"workers", cfg.workers},
                                 {"running", board.running_count()},
                                 {"disk", std::move(disk)}});
                });

  router.handle("GET", "/metrics", [&service, cfg](const httplib::Request&, httplib::Response& res) {
    res.status = 200;
    res.set_content(service.metrics_text(cfg.workers), "text/plain; version=0.0.4");
  });

  router.handle("GET", "/v1/version", [](const httplib::Request&, httplib::Response& res) {
    send_json(res, 200, build_document());
  });

  const std::string openapi = openapi_document(cfg.version);
  router.handle("GET", "/v1/openapi.json", [openapi](const httplib::Request&, httplib::Response& res) {
    res.status = 200;
    res.set_content(openapi, "application/json");
  });
}

}  // namespace lfdem::server
