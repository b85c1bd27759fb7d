// The daemon's options turned into the HTTP edge's settings (server/src/http knows nothing of
// ServerOptions): the connection guard's limits and Host names, and httplib's own timeouts.
// Private to server/src. Pure functions.
#pragma once

#include <functional>
#include <string>

#include "http/connection_guard.hpp"
#include "lfdem/server/options.hpp"

namespace lfdem::server {

// The guard's settings: header deadline, connections per client, body bound, the Host names
// served (served_host_names), and where it logs.
GuardSettings guard_settings(const ServerOptions& o, std::function<void(const std::string&)> log);
// httplib's own settings (body limit, read and write timeouts, keep-alive).
void configure_http(httplib::Server& http, const ServerOptions& o);

}  // namespace lfdem::server
