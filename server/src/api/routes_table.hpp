// Router: registers the handlers of route_table() (lfdem/server/route_table.hpp) on the httplib
// server, each wrapped in admit() (routes_guard.cpp). Private to server/src; used only while
// installing, on one thread.
#pragma once

#include <httplib.h>

#include <set>
#include <string>

#include "lfdem/server/route_table.hpp"

namespace lfdem::server {

struct RouteConfig;

// handle() throws std::logic_error for a (method, path) that has no row or comes twice;
// finish() throws if a row got no handler.
class Router {
 public:
  Router(httplib::Server& http, const RouteConfig& cfg) : http_(http), cfg_(cfg) {}
  void handle(const std::string& method, const std::string& path, httplib::Server::Handler h);
  void finish() const;

 private:
  httplib::Server& http_;
  const RouteConfig& cfg_;
  std::set<std::string> done_;
};

}  // namespace lfdem::server
