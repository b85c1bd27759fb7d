// A number as the API writes it: JSON has no NaN or infinity, so a finite double is itself and
// anything else (a statistic with too few samples, a fit that did not converge) is null.
#pragma once

#include <cmath>

#include <nlohmann/json.hpp>

namespace lfdem::server {

inline nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace lfdem::server
