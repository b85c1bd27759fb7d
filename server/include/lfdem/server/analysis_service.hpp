// The analysis API's logic, free of HTTP: the jamming-fraction fit (POST
// /v1/analysis/jamming-fit) and a job's mean-square displacements (GET /v1/jobs/{id}/msd).
// Each function returns the reply document or a Problem naming the field; the computations
// are lfdem_analysis's (fit_jamming, msd_slope). Stateless; thread-safe (the JobService it
// reads through is). Units: phi a volume fraction, eta_r relative viscosity, MSD in a_s^2,
// MSD slopes in a_s^2 per unit strain.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/analysis/jamming_fit.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/problem.hpp"

namespace lfdem::server {

// The {"points": [[phi, eta_r], ...]} body of POST /v1/analysis/jamming-fit. The route sends
// the {"sweep": ID, "stress_min": s1, "stress_max": s2} form to sweep_jamming_fit
// (sweep_service.hpp) instead, which builds the points and calls jamming_fit_reply; here it
// is refused with a 400 naming `sweep`.
Outcome<nlohmann::json> jamming_fit_request(const nlohmann::json& body);

// [[phi, eta_r], ...] as points; a malformed entry is a 400 naming `points[i]` or
// `points[i][j]` (`field` replaces "points" in those names).
Outcome<std::vector<analysis::JammingPoint>> parse_jamming_points(
    const nlohmann::json& points, const std::string& field = "points");

// Fits the points and renders the reply: {"phi_j", "std_error", "rss", "residuals": [...],
// "points": [[phi, eta_r], ...], "law"}. A point the fit refuses is a 400 naming
// `field[i][0]` (phi) or `field[i][1]` (eta_r); too few points a 400 naming `field`.
Outcome<nlohmann::json> jamming_fit_reply(const std::vector<analysis::JammingPoint>& points,
                                          const std::string& field = "points");

// GET /v1/jobs/{id}/msd: {"id", "discard_strain", "strain": [...], "species": {"small": {"y":
// [...], "z": [...]}, "large": {...}}, "slopes": {"small": {"y": {"slope", "std_error",
// "from_strain", "to_strain"}, "z": {...}}, "large": {...}}}. The slopes are over strain >=
// the job's analysis.discard_strain; null where the window is too short. Served while the
// job runs too.
Outcome<nlohmann::json> msd_document(const JobService& service, const std::string& id);

// The species and directions of the MSD document and the time-series column of each.
struct MsdSeries {
  const char* species;  // "small" | "large"
  const char* axis;     // "y" | "z"
  const char* column;   // msd_<axis>_<species>
};
const std::vector<MsdSeries>& msd_series();

}  // namespace lfdem::server
