// The job routes of lfdemd and the plumbing every route shares.
#include "lfdem/server/routes.hpp"

#include <httplib.h>

#include <unistd.h>

#include <algorithm>
#include <memory>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/metrics.hpp"
#include "api/route_helpers.hpp"
#include "lfdem/store/layout.hpp"

namespace lfdem::server {

using nlohmann::json;

void send_problem(httplib::Response& res, const Problem& p) {
  res.status = p.status;
  if (p.status == 401) res.set_header("WWW-Authenticate", "Bearer realm=\"lfdemd\"");
  if (p.status == 503 || p.status == 429) res.set_header("Retry-After", "2");
  res.set_content(p.body(), "application/problem+json");
}

void send_json(httplib::Response& res, int status, const json& doc) {
  res.status = status;
  res.set_content(reply_text(doc), "application/json");
}

bool authorized(const httplib::Request& req, httplib::Response& res, const RouteConfig& cfg) {
  if (cfg.token.empty()) return true;
  const std::string expected = "Bearer " + cfg.token;
  const std::string got = req.get_header_value("Authorization");
  // Compare in constant time: the length is not secret, the content is.
  bool same = got.size() == expected.size();
  unsigned char diff = 0;
  for (std::size_t i = 0; same && i < got.size(); ++i)
    diff |= static_cast<unsigned char>(got[i] ^ expected[i]);
  if (same && diff == 0) return true;
  send_problem(res, Problem::unauthorized(got.empty() ? "this route needs a bearer token"
                                                      : "the bearer token is not valid"));
  return false;
}

namespace {

template <class T, class F>
void reply(httplib::Response& res, const Outcome<T>& out, int status, F&& render) {
  if (!out.ok())
    send_problem(res, out.problem());
  else
    render(res, status, out.value());
}

void reply_json(httplib::Response& res, const Outcome<json>& out, int status = 200) {
  reply(res, out, status, [](httplib::Response& r, int s, const json& j) { send_json(r, s, j); });
}

// The JSON body of a request, or a 400 naming `field`.
Outcome<json> body_json(const httplib::Request& req, const std::string& field, bool allow_empty) {
  if (req.body.empty() && allow_empty) return json::object();
  json j = json::parse(req.body, nullptr, false);
  if (j.is_discarded()) return Problem::bad_request("the request body is not valid JSON", field);
  return j;
}

// A Range request on a file being served whole (status 200 with a content provider; RFC 9110
// §14): one satisfiable range is a 206, which httplib then cuts from the provider (with
// Content-Range); a range past the end is 416 with `Content-Range: bytes */SIZE`; several
// ranges are refused alike (416), since no client of this API asks for multipart replies and
// httplib 0.11 frames them wrongly. httplib parsed the header into req.ranges (a malformed one
// is its own 416) and acts on it when it writes the reply, so a refusal clears it.
void apply_range(const httplib::Request& req, httplib::Response& res) {
  if (req.ranges.empty() || res.status != 200 || !res.content_provider_) return;
  const auto size = static_cast<ssize_t>(res.content_length_);
  const httplib::Range r = req.ranges.front();
  const bool one = req.ranges.size() == 1;
  // httplib's pairs: {first, last} with -1 for an absent end ("bytes=-N" is {-1, N}).
  const bool satisfiable = r.first == -1 ? r.second > 0 && size > 0
                                         : r.first < size && (r.second == -1 || r.second >= r.first);
  if (one && satisfiable) {
    res.status = 206;
    return;
  }
  const_cast<httplib::Request&>(req).ranges.clear();  // httplib's own object, passed const
  res.content_provider_ = nullptr;
  res.content_length_ = 0;
  res.headers.erase("Content-Disposition");
  send_problem(res, Problem::of(416, "Range not satisfiable",
                                one ? "the range starts past the file's " + std::to_string(size) +
                                          " bytes"
                                    : "only one range per request is served",
                                "Range"));
  res.set_header("Content-Range", "bytes */" + std::to_string(size));
}

// Streams an opened job file (JobService::open_file chose and opened it) with pread, so
// concurrent downloads of one file share nothing but the descriptor.
void serve_file(httplib::Response& res, const store::JobFile& file, const std::string& name) {
  res.status = 200;
  res.set_header("Content-Disposition", "attachment; filename=\"" + name + "\"");
  res.set_content_provider(
      static_cast<size_t>(file.size()), "application/x-hdf5",
      [file](size_t offset, size_t length, httplib::DataSink& sink) {
        char buf[64 * 1024];
        const size_t n = std::min(length, sizeof buf);
        const ssize_t got = ::pread(file.fd(), buf, n, static_cast<off_t>(offset));
        if (got <= 0) return false;
        return sink.write(buf, static_cast<size_t>(got));
      });
}

}  // namespace

void install_routes(httplib::Server& http, JobService& service, ControlBoard& board,
                    Counters& counters, const RouteConfig& cfg) {
  Router router(http, cfg);
  install_request_guard(http);
  // A problem shows paths below the data directory, never where it is: the store's messages
  // name a file with the path it used (issue 14). Here, so that every problem passes it.
  http.set_post_routing_handler(
      [data_dir = service.data_dir()](const httplib::Request&, httplib::Response& res) {
        if (res.get_header_value("Content-Type") != "application/problem+json") return;
        std::string shown = store::relative_to_data_dir(res.body, data_dir);
        if (shown == res.body) return;
        res.body = std::move(shown);
        res.headers.erase("Content-Length");
        res.set_header("Content-Length", std::to_string(res.body.size()));
      });
  install_service_routes(http, router, service, board, counters, cfg);
  install_event_route(router, service, board, counters, cfg);
  install_sweep_routes(router, service, board, counters, cfg);
  install_study_routes(router, service, board);
  install_web_routes(router);
  install_contract_route(router);
  install_analysis_routes(router, service);
  install_structure_routes(router, service);
  install_job_routes(router, service);
  router.finish();  // every row of route_table() has its handler
}

void install_job_routes(Router& http, JobService& service) {
  http.handle("POST", "/v1/jobs", [&service](const httplib::Request& req, httplib::Response& res) {
    auto body = body_json(req, "spec", false);
    if (!body.ok()) return send_problem(res, body.problem());
    std::optional<std::string> key;
    if (req.has_header("Idempotency-Key")) {
      key = req.get_header_value("Idempotency-Key");
      if (key->empty() || key->size() > 200)
        return send_problem(
            res, Problem::bad_request("Idempotency-Key must be 1 to 200 characters",
                                      "Idempotency-Key"));
    }
    auto out = service.submit(body.value(), key);
    if (!out.ok()) return send_problem(res, out.problem());
    const json& job = out->job;
    res.set_header("Location", "/v1/jobs/" + job["id"].get<std::string>());
    if (!out->created) res.set_header("Idempotent-Replayed", "true");
    send_json(res, out->created ? 202 : 200, job);
  });

  http.handle("GET", "/v1/jobs", [&service](const httplib::Request& req, httplib::Response& res) {
    reply_json(res, service.list(req.get_param_value("state"), req.get_param_value("limit"),
                                 req.get_param_value("cursor")));
  });

  http.handle("GET", "/v1/jobs/{id}", [&service](const httplib::Request& req, httplib::Response& res) {
    reply_json(res, service.get(req.matches[1]));
  });

  http.handle("GET", "/v1/jobs/{id}/timeseries",
           [&service](const httplib::Request& req, httplib::Response& res) {
             send_table(req, res, [&] {
               return service.timeseries(req.matches[1], req.get_param_value("columns"),
                                         req.get_param_value("from_strain"));
             });
           });

  http.handle("GET", "/v1/jobs/{id}/result",
           [&service](const httplib::Request& req, httplib::Response& res) {
             reply_json(res, service.result(req.matches[1]));
           });

  http.handle("GET", "/v1/jobs/{id}/files/{name}",
           [&service](const httplib::Request& req, httplib::Response& res) {
             const std::string name = req.matches[2];
             auto file = service.open_file(req.matches[1], name);
             if (!file.ok()) return send_problem(res, file.problem());
             serve_file(res, file.value(), name);
             apply_range(req, res);
           });

  for (const std::string action : {"cancel", "pause", "resume", "extend"})
    http.handle("POST", "/v1/jobs/{id}/" + action,
                [&service, action](const httplib::Request& req, httplib::Response& res) {
                  const std::string id = req.matches[1];
                  if (action == "cancel") return reply_json(res, service.cancel(id));
                  if (action == "pause") return reply_json(res, service.pause(id));
                  if (action == "resume") return reply_json(res, service.resume(id));
                  auto body = body_json(req, "strain", false);
                  if (!body.ok()) return send_problem(res, body.problem());
                  reply_json(res, service.extend(id, body.value()));
                });
}

}  // namespace lfdem::server
