// The microstructure API's logic, free of HTTP: a job's snapshots (GET /v1/jobs/{id}/snapshots
// and /snapshots/{k}), its structure measures (GET /v1/jobs/{id}/structure) and the strain
// relaxation fit of the seed paper's Fig. 8 (POST /v1/analysis/relaxation-fit). Each function
// returns the reply or a Problem naming the field. Frames are read from the job's
// snapshots.log (safe while the job runs: the frames committed so far). Stateless;
// thread-safe. Lengths in a_s.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "lfdem/frame.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/problem.hpp"

namespace lfdem::server {

// {"id", "snapshots": [{"index", "strain"}, ...]}; an empty list for a job without frames.
Outcome<nlohmann::json> snapshot_list(const JobService& service, const std::string& id);

struct SnapshotReply {
  std::string body;
  std::string content_type;
};
// Frame `k` (a decimal index of the list) as `format`: "json" (the route's default),
// "extxyz" or "lammps-dump". 400 naming `k` or `format`; 404 naming `k` past the last frame.
Outcome<SnapshotReply> snapshot_reply(const JobService& service, const std::string& id,
                                      const std::string& k, const std::string& format);

// The JSON form of a frame: {"index", "strain", "time", "shear_rate", "box": {"Lx", "Ly",
// "Lz", "shift"}, "particles": {field: [...]}, "pairs": {"i", "j", field: [...]}, "units":
// {field: unit}}; vector fields as [[x, y, z], ...].
nlohmann::json frame_json(const Frame& frame, std::uint64_t index);

// {"id", "discard_strain", "frames": [{"index", "strain", "psi": {"small", "large"},
// "layer_spacing": {"small", "large"}, "psi_baseline": {"small", "large"}, "count": {"small",
// "large"}, "contacts_per_particle": {"ss", "sl", "ll"}}, ...], "g_r": {"r": [...], "ss",
// "sl", "ll", "strain_min", "frames"}}: g(r) averaged over the frames with strain >= the
// job's analysis.discard_strain (null arrays when there is none).
Outcome<nlohmann::json> structure_document(const JobService& service, const std::string& id);

// POST /v1/analysis/relaxation-fit: {"job", "column" (default eta_r), "strain_min",
// "strain_max"} or {"points": [[strain, value], ...]}; replies {"A", "B", "C", "std_errors":
// {"A", "B", "C"}, "rss", "points", "bounded"}.
Outcome<nlohmann::json> relaxation_fit_request(const JobService& service, const nlohmann::json& body);

}  // namespace lfdem::server
