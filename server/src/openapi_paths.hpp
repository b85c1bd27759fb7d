// OpenAPI path entries contributed by route files other than openapi.cpp (private to
// server/src). Each adds its routes' entries to the document's "paths" object; openapi.cpp calls
// each once. Pure functions.
#pragma once

#include <nlohmann/json.hpp>

namespace lfdem::server {

// GET /v1/jobs/{id}/msd and POST /v1/analysis/jamming-fit (analysis_routes.cpp).
void analysis_openapi_paths(nlohmann::json& paths);

}  // namespace lfdem::server
