// GET /v1/jobs/{id}/events: server-sent events with the job document every event interval.
//
// Each stream holds one request thread for its lifetime, so the number of streams is capped
// (RouteConfig::max_watchers, below the size of the request pool): a watcher beyond the cap
// gets 503 with Retry-After instead of a thread, and ordinary requests always find one free.
// A stream ends with an "end" event when the job reaches a state where a follower stops
// (job_states.def: nothing happens without a user's action), when the client goes away, or
// at shutdown.
#include <chrono>
#include <memory>
#include <thread>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/store/job_lifecycle.hpp"
#include "api/route_helpers.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

bool stream_ends(const std::string& state) {
  auto s = store::parse_job_state(state);
  return s && store::follower_stops(*s);
}

bool write_event(httplib::DataSink& sink, const char* event, const std::string& data) {
  const std::string frame = std::string("event: ") + event + "\ndata: " + data + "\n\n";
  return sink.write(frame.data(), frame.size());
}

// Sleeps up to `seconds`, waking early at shutdown.
void nap(const ControlBoard& board, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!board.stopping() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

}  // namespace

void install_event_route(Router& http, JobService& service, ControlBoard& board,
                         Counters& counters, const RouteConfig& cfg) {
  http.handle("GET", "/v1/jobs/{id}/events", [&service, &board, &counters, cfg](
                                                     const httplib::Request& req,
                                                     httplib::Response& res) {
    const std::string id = req.matches[1];
    auto first = service.get(id);
    if (!first.ok()) return send_problem(res, first.problem());
    if (counters.watchers.fetch_add(1) >= cfg.max_watchers) {
      counters.watchers--;
      counters.watchers_refused++;
      return send_problem(
          res, Problem::unavailable("too many event streams are open; retry later or poll "
                                    "GET /v1/jobs/" + id));
    }
    auto sent = std::make_shared<int>(0);
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider(
        "text/event-stream",
        [&service, &board, cfg, id, sent](size_t, httplib::DataSink& sink) {
          if (*sent > 0) nap(board, cfg.event_interval_s);
          if (board.stopping()) {
            write_event(sink, "end", json{{"reason", "server stopping"}}.dump());
            sink.done();
            return true;
          }
          auto doc = service.get(id);
          if (!doc.ok()) {
            write_event(sink, "error", doc.problem().to_json().dump());
            sink.done();
            return true;
          }
          ++*sent;
          const std::string state = doc.value().value("state", std::string());
          if (!write_event(sink, "progress", doc.value().dump())) return false;
          if (stream_ends(state)) {
            write_event(sink, "end", doc.value().dump());
            sink.done();
          }
          return true;
        },
        [&counters](bool) { counters.watchers--; });
  });
}

}  // namespace lfdem::server
