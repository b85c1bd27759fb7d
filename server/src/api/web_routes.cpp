// GET / and GET /ui/{name}: the dashboard (server/web/), served from the bytes embedded in the
// binary (web_assets.hpp). Nothing is read from disk and nothing is fetched from elsewhere.
// The pages only call the public JSON API, so they need no route of their own beyond these.
#include <cstring>
#include <string>

#include "api/route_helpers.hpp"
#include "api/web_assets.hpp"

namespace lfdem::server {

namespace {

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

const char* content_type(const std::string& name) {
  if (ends_with(name, ".html")) return "text/html; charset=utf-8";
  if (ends_with(name, ".js")) return "text/javascript; charset=utf-8";
  if (ends_with(name, ".css")) return "text/css; charset=utf-8";
  if (ends_with(name, ".svg")) return "image/svg+xml";
  return "application/octet-stream";
}

const WebAsset* find_asset(const std::string& name) {
  for (const WebAsset& a : web_assets())
    if (name == a.name) return &a;
  return nullptr;
}

void send_asset(httplib::Response& res, const WebAsset& a) {
  res.status = 200;
  // The files change only with the binary: let a browser keep them for a while, but revalidate
  // the page itself so a new daemon's page is picked up at once.
  res.set_header("Cache-Control", ends_with(a.name, ".html") ? "no-cache" : "max-age=300");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_content(reinterpret_cast<const char*>(a.data), a.size, content_type(a.name));
}

}  // namespace

void install_web_routes(Router& http) {
  http.handle("GET", "/", [](const httplib::Request&, httplib::Response& res) {
    const WebAsset* page = find_asset("index.html");
    if (!page) return send_problem(res, Problem::internal("the dashboard was not built in"));
    send_asset(res, *page);
  });
  http.handle("GET", "/ui/{name}", [](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    const WebAsset* a = find_asset(name);
    if (!a) return send_problem(res, Problem::not_found("no dashboard file " + name));
    send_asset(res, *a);
  });
}

}  // namespace lfdem::server
