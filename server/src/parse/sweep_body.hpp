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

// {"name", "base", "axes", "replicas", "mode", "chain"} -> the sweep and its points (idempotency_key
// unset); a 400 naming the field otherwise.
Outcome<store::NewSweep> sweep_from_body(const nlohmann::ordered_json& body,
                                         const SubmissionCheck& check);

// A chained sweep's plan: the combinations in run order, chain after chain (one chain per
// combination of the other axes, in their product order), and each one's step along its chain.
// Point i of the sweep is combos[i]; steps[i] == 0 starts a chain, else it runs from point i-1.
// "up" runs the chained axis's distinct values ascending, "down" descending, "up-down"
// ascending then back down (the top value once): v0 < v1 < v2 gives v0 v1 v2 v1 v0.
struct ChainPlan {
  std::string axis, order;
  std::vector<std::vector<nlohmann::json>> combos;
  std::vector<int> steps;
};

// The body's "chain" against its axes: 400 naming chain.axis (not an axis, not numeric),
// chain.order (unknown), chain.<key> (unknown key), replicas (> 1) or mode (zip).
Outcome<ChainPlan> parse_chain(const nlohmann::ordered_json& chain, const SweepAxes& axes,
                               int replicas, const std::string& mode);

struct SweepAddition {
  SweepAxes axes;                              // the sweep's axes with the new values merged
  std::vector<store::NewSweepPoint> points;    // only combinations the sweep lacks, numbered on
};

// {"axes": {"path": [new values]}} or {"points": [{"path": v, ...}, ...]} against `sweep`.
Outcome<SweepAddition> addition_from_body(const store::Sweep& sweep,
                                          const nlohmann::ordered_json& body,
                                          const SubmissionCheck& check);

}  // namespace lfdem::server
