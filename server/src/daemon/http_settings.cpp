#include "daemon/http_settings.hpp"

#include <utility>

namespace lfdem::server {

GuardSettings guard_settings(const ServerOptions& o, std::function<void(const std::string&)> log) {
  GuardSettings g;
  g.header_timeout_s = o.header_timeout_s;
  g.max_per_client = o.max_connections_per_client;
  g.framing.max_body_bytes = o.max_body_bytes;
  g.framing.hosts = AllowedHosts(served_host_names(o));
  g.log = std::move(log);
  return g;
}

void configure_http(httplib::Server& http, const ServerOptions& o) {
  http.set_payload_max_length(o.max_body_bytes);
  http.set_read_timeout(o.read_timeout_s, 0);
  http.set_write_timeout(o.write_timeout_s, 0);
  http.set_keep_alive_timeout(5);
  http.set_keep_alive_max_count(1000);
  http.set_tcp_nodelay(true);
}

}  // namespace lfdem::server
