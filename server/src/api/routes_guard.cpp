// The checks every request passes once its head has passed the connection's framing check
// (connection_framing.hpp: no Transfer-Encoding, one Content-Length within --max-body-bytes,
// an allowed Host), in two places:
//   install_request_guard (httplib's pre-routing hook, after the headers, before the body):
//   - a request without Content-Length has no body: it is given Content-Length 0 so httplib
//     answers it (a POST, PUT or DELETE) at once instead of reading to the timeout;
//   admit (wrapped around every handler by Router, after the bounded body was read):
//   - a POST whose Origin is not the daemon's own (a web page elsewhere) gets 403;
//   - with a token, every row of route_table() with Access::kToken needs it (401);
//   - a POST body that is not application/json gets 415 (a form or text/plain is what a
//     cross-origin page can send without asking).
// Stateless apart from the RouteConfig copies; safe on every request thread.
#include <algorithm>
#include <cctype>

#include "api/route_helpers.hpp"
#include "api/routes_table.hpp"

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

void install_request_guard(httplib::Server& http) {
  http.set_pre_routing_handler([](const httplib::Request& req, httplib::Response&) {
    using R = httplib::Server::HandlerResponse;
    // Nothing here may answer (Handled): the body would be left unread.
    if (!req.has_header("Content-Length"))
      // The Request is httplib's own non-const object, passed const to this hook; a zero
      // length is what the request means, and it stops httplib reading until the timeout.
      const_cast<httplib::Request&>(req).headers.emplace("Content-Length", "0");
    return R::Unhandled;
  });
}

}  // namespace lfdem::server
