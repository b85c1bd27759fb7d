// A small real sweep for the dashboard and example tests: 2 phi x 2 stresses of a 40-particle
// run of 0.3 strain units, submitted to a running lfdemd through POST /v1/sweeps and waited
// for. Not thread-safe.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "harness.hpp"

namespace lfdem::testing {

// The request body: base run spec, axes control.stress and configuration.generate.phi.
nlohmann::json small_sweep_request();

// Submits the sweep and waits (up to `timeout`) until no point is queued or running; returns
// the final GET /v1/sweeps/{id} document ({} when the submit failed, with a test failure).
nlohmann::json run_small_sweep(Http& http, std::chrono::seconds timeout);

// The number of points of a sweep document in state `state`.
int points_in(const nlohmann::json& sweep, const std::string& state);

}  // namespace lfdem::testing
