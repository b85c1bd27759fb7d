// The route table of lfdemd: every (method, path) the daemon serves, written once. install_routes
// registers exactly these rows (server/src/api/routes_table.hpp's Router refuses a handler without a
// row and a row without a handler), openapi.cpp builds the document's paths and operations from
// them (the per-operation details are keyed by operationId, never by path again), GET
// /v1/contract lists them for the clients, the request checks decide token and 405 from them,
// and the tests and server/README.md's route table are checked against them. The table is
// immutable: any thread may read it.
#pragma once

#include <string>
#include <vector>

namespace lfdem::server {

enum class Access {
  kOpen,    // never needs the token (liveness only)
  kStatic,  // the dashboard's own files: no data in them, served without the token
  kToken,   // needs the bearer token when the daemon has one
};

struct RouteRow {
  const char* method;        // "GET" or "POST"
  const char* path;          // OpenAPI template, e.g. "/v1/jobs/{id}/cancel"
  const char* operation_id;  // OpenAPI operationId, unique
  const char* tag;           // OpenAPI tag: jobs, sweeps, analysis, service, dashboard
  const char* summary;       // one line for the document and the README
  Access access;
  bool json_body;            // takes an application/json request body
  // OpenAPI component schemas (openapi.cpp's schemas()) of the JSON request body and of the
  // JSON success responses; nullptr where the body is described inline or is not JSON. The
  // document takes them from here only.
  const char* request_schema = nullptr;
  const char* response_schema = nullptr;
};

const std::vector<RouteRow>& route_table();

// The httplib regex of a path template: {id} and {name} become one capture group each.
std::string route_pattern(const std::string& path);
// The row whose pattern matches (method, path), or nullptr.
const RouteRow* find_route(const std::string& method, const std::string& path);
// The methods some row serves `path` with, sorted ("GET, POST"); empty if none.
std::string allowed_methods(const std::string& path);

}  // namespace lfdem::server
