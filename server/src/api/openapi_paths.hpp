// OpenAPI operation details contributed by route files other than openapi.cpp (private to
// server/src). Each adds its routes' operations to an object keyed by operationId (the route
// table's; the path and method are the row's, written there only); openapi.cpp calls each once
// and places every operation under its row's path. Pure functions.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace lfdem::server {

// An error response: application/problem+json with the Problem schema.
inline nlohmann::json openapi_problem_response(const std::string& why) {
  return {{"description", why},
          {"content",
           {{"application/problem+json", {{"schema", {{"$ref", "#/components/schemas/Problem"}}}}}}}};
}

// A success response whose body is a JSON object described in words.
inline nlohmann::json openapi_object_response(const std::string& why) {
  return {{"description", why},
          {"content", {{"application/json", {{"schema", {{"type", "object"}}}}}}}};
}

// getJobMsd and fitJamming (analysis_routes.cpp).
void analysis_openapi_operations(nlohmann::json& ops);
// The snapshot, structure and relaxation-fit routes (structure_routes.cpp).
void structure_openapi_operations(nlohmann::json& ops);
// The sweep routes (sweep_openapi.cpp).
void sweep_openapi_operations(nlohmann::json& ops);
// The study routes (study_routes.cpp).
void study_openapi_operations(nlohmann::json& ops);

}  // namespace lfdem::server
