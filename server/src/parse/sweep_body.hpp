// The request bodies of the sweep API turned into what the store keeps, free of HTTP and of the
// store's database: POST /v1/sweeps -> store::NewSweep, POST /v1/sweeps/{id}/points -> the new
// axes and points of an existing sweep. Every point's spec is checked with `check` (the same as
// POST /v1/jobs); at most kMaxSweepPoints points (grid x replicas) per request. SweepService
// calls these and stores the result; fuzz/sweep_body.cpp feeds them hostile bodies.
// Private to server/src. Pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/store/sweep_records.hpp"
#include "parse/sweep_grid.hpp"

namespace lfdem::server {

// {"name", "base", "axes", "replicas", "mode"} -> the sweep and its points (idempotency_key
// unset); a 400 naming the field otherwise.
Outcome<store::NewSweep> sweep_from_body(const nlohmann::ordered_json& body,
                                         const SubmissionCheck& check);

struct SweepAddition {
  SweepAxes axes;                              // the sweep's axes with the new values merged
  std::vector<store::NewSweepPoint> points;    // only combinations the sweep lacks, numbered on
};

// {"axes": {"path": [new values]}} or {"points": [{"path": v, ...}, ...]} against `sweep`.
Outcome<SweepAddition> addition_from_body(const store::Sweep& sweep,
                                          const nlohmann::ordered_json& body,
                                          const SubmissionCheck& check);

}  // namespace lfdem::server
