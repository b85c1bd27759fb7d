// The checks every request passes, in two places:
//   install_request_guard (httplib's pre-routing hook, after the headers, before the body):
//   - a request with Transfer-Encoding gets 411 and the connection is closed: its size is unknown
//     before reading it, and --max-body-bytes is enforced on the declared Content-Length;
//   - a request with neither Content-Length nor a transfer coding has no body: it is given
//     Content-Length 0 so httplib answers it (a POST, PUT or DELETE) at once instead of
//     reading to the timeout.
//     After the 411 is written, stop_reading() shuts the socket for reading (logger hook).
//   admit (wrapped around every handler by Router, after the bounded body was read):
//   - a POST whose Origin is not the daemon's own (a web page elsewhere) gets 403;
//   - with a token, every row of route_table() with Access::kToken needs it (401);
//   - a POST body that is not application/json gets 415 (a form or text/plain is what a
//     cross-origin page can send without asking).
// Stateless apart from the RouteConfig copies; safe on every request thread.
#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "route_helpers.hpp"
#include "routes_table.hpp"

namespace lfdem::server {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// "application/json; charset=utf-8" -> "application/json".
std::string media_type(const std::string& content_type) {
  std::string t = content_type.substr(0, content_type.find(';'));
  const auto first = t.find_first_not_of(" \t");
  const auto last = t.find_last_not_of(" \t");
  return first == std::string::npos ? std::string() : lower(t.substr(first, last - first + 1));
}

// True when Origin names the host the request was sent to (same scheme-less authority).
bool same_origin(const std::string& origin, const std::string& host) {
  const auto sep = origin.find("://");
  if (sep == std::string::npos || host.empty()) return false;
  return lower(origin.substr(sep + 3)) == lower(host);
}

// httplib 0.11 neither reads a chunked body with a bound nor lets a handler close the
// connection, and the unread body would be parsed as further requests. So the socket of this
// request is found among the open descriptors by its two addresses and shut for reading, once
// the answer is written (from the logger hook): httplib then sees the end of the stream and
// closes instead of parsing the unread body as further requests.
}  // namespace

void stop_reading(const httplib::Request& req) {
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return;
  while (dirent* e = readdir(dir)) {
    const int fd = std::atoi(e->d_name);
    if (fd <= 2) continue;
    sockaddr_storage local{}, peer{};
    socklen_t ll = sizeof local, pl = sizeof peer;
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&local), &ll) != 0) continue;
    if (getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &pl) != 0) continue;
    auto port_of = [](const sockaddr_storage& a) {
      if (a.ss_family == AF_INET) return ntohs(reinterpret_cast<const sockaddr_in&>(a).sin_port);
      if (a.ss_family == AF_INET6)
        return ntohs(reinterpret_cast<const sockaddr_in6&>(a).sin6_port);
      return static_cast<uint16_t>(0);
    };
    auto ip_of = [](const sockaddr_storage& a) {
      char buf[INET6_ADDRSTRLEN] = {};
      if (a.ss_family == AF_INET)
        inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in&>(a).sin_addr, buf, sizeof buf);
      else if (a.ss_family == AF_INET6)
        inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6&>(a).sin6_addr, buf, sizeof buf);
      return std::string(buf);
    };
    if (port_of(local) == req.local_port && port_of(peer) == req.remote_port &&
        ip_of(peer) == req.remote_addr) {
      shutdown(fd, SHUT_RD);
      break;
    }
  }
  closedir(dir);
}

namespace {

Problem make(int status, const char* title, std::string detail, std::string field = {}) {
  return Problem::of(status, title, std::move(detail), std::move(field));
}

}  // namespace

bool admit(const RouteRow& row, const RouteConfig& cfg, const httplib::Request& req,
           httplib::Response& res) {
  const bool post = req.method == "POST";
  if (post && req.has_header("Origin") &&
      !same_origin(req.get_header_value("Origin"), req.get_header_value("Host"))) {
    send_problem(res, make(403, "Forbidden",
                           "cross-origin requests may not change anything (Origin " +
                               req.get_header_value("Origin") + ")",
                           "Origin"));
    return false;
  }
  if (row.access == Access::kToken && !authorized(req, res, cfg)) return false;
  if (post && (!req.body.empty() || req.get_header_value("Content-Length") != "0") &&
      media_type(req.get_header_value("Content-Type")) != "application/json") {
    send_problem(res, make(415, "Unsupported media type",
                           "a POST body must be application/json, got '" +
                               req.get_header_value("Content-Type") + "'",
                           "Content-Type"));
    return false;
  }
  return true;
}

void install_request_guard(httplib::Server& http, const RouteConfig& cfg) {
  http.set_pre_routing_handler([cfg](const httplib::Request& req, httplib::Response& res) {
    using R = httplib::Server::HandlerResponse;
    if (req.has_header("Transfer-Encoding")) {
      send_problem(res, make(411, "Length required",
                             "send the request body with a Content-Length (at most " +
                                 std::to_string(cfg.max_body_bytes) + " bytes)",
                             "Content-Length"));
      return R::Handled;
    }
    if (!req.has_header("Content-Length"))
      // The Request is httplib's own non-const object, passed const to this hook; a zero
      // length is what the request means, and it stops httplib reading until the timeout.
      const_cast<httplib::Request&>(req).headers.emplace("Content-Length", "0");
    return R::Unhandled;
  });
}

}  // namespace lfdem::server
