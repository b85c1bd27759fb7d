// The grid of a sweep, free of HTTP and of the store: parsing the axes, taking their product or
// zip, and building each point's run spec from the base (value set at the axis's dotted path,
// generator seed varied per replica) through the same validation as POST /v1/jobs
// (JobService::prepare_submission). Private to server/src. Pure functions; thread-safe.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/server/problem.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/store/sweep_records.hpp"

namespace lfdem::server {

struct SweepAxis {
  std::string path;                   // dotted path into the run spec, "control.stress"
  std::vector<nlohmann::json> values;  // in the user's order
};
using SweepAxes = std::vector<SweepAxis>;  // in the user's order

// Points (grid x replicas) one request may make: as many as a whole sweep may hold.
inline constexpr int kMaxSweepPoints = store::kMaxPointsPerSweep;
inline constexpr int kMaxReplicas = 1000;

// {"path": [v, ...], ...} (insertion order kept) -> axes; 400 naming `field` or the axis.
Outcome<SweepAxes> parse_axes(const nlohmann::ordered_json& axes, const std::string& field);
// [["path", [v...]], ...] as the store keeps it, and back.
nlohmann::json axes_to_store(const SweepAxes& axes);
SweepAxes axes_from_store(const std::string& text);
nlohmann::ordered_json axes_document(const SweepAxes& axes);

// The grid's combinations, one value per axis in axis order. "zip" needs equal lengths (400
// naming "axes" otherwise); "product" is the Cartesian product, the last axis varying fastest.
Outcome<std::vector<std::vector<nlohmann::json>>> grid_of(const SweepAxes& axes,
                                                          const std::string& mode);

// The key-sorted {"path": value} object of one combination.
nlohmann::json point_values(const SweepAxes& axes, const std::vector<nlohmann::json>& combo);

struct BuiltPoint {
  nlohmann::json values;  // key-sorted {"path": value}
  int replica = 0;
  int index = 0;          // the grid point's index, as named in errors
  Submission submission;  // canonical spec text and target strain, from check_submission
};

// How a point's spec is checked: JobService::prepare_submission, the same as POST /v1/jobs.
using SubmissionCheck = std::function<Outcome<Submission>(const nlohmann::json&)>;

// Builds and validates (with `check`) the run spec of every (combination, replica), numbering them from
// `first_index`. An unknown path or a refused value is a 400 whose field is the axis and whose
// detail names the grid point and the parser's reason; replicas > 1 on a base without a
// generated configuration is a 400 on "replicas".
Outcome<std::vector<BuiltPoint>> build_points(const nlohmann::json& base, const SweepAxes& axes,
                                              const std::vector<std::vector<nlohmann::json>>& combos,
                                              int replicas, int first_index,
                                              const SubmissionCheck& check);

}  // namespace lfdem::server
