// HTTP routes of lfdemd: maps cpp-httplib requests onto JobService calls, renders problems as
// application/problem+json, enforces the bearer token (every route but /healthz and the
// dashboard's static files, when a token is set) and bounds the
// number of concurrent /events streams. install_routes is called once, before listening; the
// handlers it installs run on httplib's request threads and share only thread-safe objects.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace httplib {
class Server;
}

namespace lfdem::server {

class JobService;
class ControlBoard;
struct Counters;

struct RouteConfig {
  std::string token;          // empty: no authentication
  int max_watchers = 8;       // concurrent /events streams
  double event_interval_s = 0.5;
  int workers = 1;            // reported by /healthz and /metrics
  std::string version;        // code version for /healthz
  std::size_t max_body_bytes = 1 << 20;  // --max-body-bytes
  // One line per exception a handler threw (answered 500); may be empty.
  std::function<void(const std::string&)> log;
};

void install_routes(httplib::Server& http, JobService& service, ControlBoard& board,
                    Counters& counters, const RouteConfig& config);

// The OpenAPI 3 document of every route (openapi.cpp).
std::string openapi_document(const std::string& version);

}  // namespace lfdem::server
