// The analysis API's logic, free of HTTP: the jamming-fraction fit (POST
// /v1/analysis/jamming-fit), the Wyart-Cates fit (POST /v1/analysis/wyart-cates) and a job's
// mean-square displacements (GET /v1/jobs/{id}/msd). Each function returns the reply document or a Problem naming the field; the computations
// are lfdem_analysis's (fit_jamming, msd_slope). Stateless; thread-safe (the JobService it
// reads through is). Units: phi a volume fraction, eta_r relative viscosity, MSD in a_s^2,
// MSD slopes in a_s^2 per unit strain.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/analysis/jamming_fit.hpp"
#include "lfdem/analysis/wyart_cates.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/problem.hpp"

namespace lfdem::server {

// The {"points": [[phi, eta_r], ...] | [[phi, eta_r, eta_r_se], ...], "weights", "exponent",
// "prefactor", "seed"} body of POST /v1/analysis/jamming-fit. The route sends the {"sweep":
// ID, ...} form to sweep_jamming_fit (sweep_service.hpp) instead, which builds the points and
// calls jamming_fit_reply; here it is refused with a 400 naming `sweep`.
Outcome<nlohmann::json> jamming_fit_request(const nlohmann::json& body);

// [[phi, eta_r], ...] or [[phi, eta_r, eta_r_se], ...] as points (pairs have no error); a
// malformed entry is a 400 naming `points[i]` or `points[i][j]` (`field` replaces "points").
Outcome<std::vector<analysis::JammingPoint>> parse_jamming_points(
    const nlohmann::json& points, const std::string& field = "points");

// The fit's options from the body's "weights" ("se" | "none"; absent: "se" when every point has
// an error, "none" when none has), "exponent" (a number > 0, default 2, or "fit"), "prefactor"
// (a number > 0, default 1, or "fit") and "seed" (an integer >= 0, default 1: the bootstrap's).
// A bad value is a 400 naming its key.
Outcome<analysis::JammingFitOptions> jamming_fit_options(const nlohmann::json& body);
// The keys jamming_fit_options reads.
const std::vector<std::string>& jamming_fit_option_keys();

// Fits the points and renders the reply: {"phi_j", "std_error", "bootstrap_std_error",
// "chi2_per_dof", "dof", "weights": "se" | "none", "exponent": {"value", "std_error"},
// "prefactor": {"value", "std_error"}, "rss", "residuals": [...], "normalized_residuals":
// [...], "points": [[phi, eta_r(, eta_r_se)], ...], "law", "warning"}. A point the fit refuses
// is a 400 naming `field[i][0]` (phi), `field[i][1]` (eta_r) or `field[i][2]` (eta_r_se); too
// few points a 400 naming `field`.
Outcome<nlohmann::json> jamming_fit_reply(const std::vector<analysis::JammingPoint>& points,
                                          const analysis::JammingFitOptions& options = {},
                                          const std::string& field = "points");

// POST /v1/analysis/wyart-cates, inline form: {"points": [[phi, sigma, eta_r, eta_r_se], ...]
// (or triples without the error), "weights"}.
Outcome<nlohmann::json> wyart_cates_request(const nlohmann::json& body);

// "weights" of a body: "se", "none" or absent (kAuto). 400 naming `weights`.
Outcome<analysis::FitWeights> fit_weights_of(const nlohmann::json& body);

// Fits and renders: {"phi_j0", "phi_jmu", "sigma_star", "beta", "std_errors": {the same four},
// "correlation": {a: {b: r_ab}}, "chi2_per_dof", "dof", "weights", "residuals": [...],
// "normalized_residuals": [...], "law", "warning"}. Refusals name `field[i][k]` (k: 0 phi,
// 1 sigma, 2 eta_r, 3 eta_r_se) or `field`.
Outcome<nlohmann::json> wyart_cates_reply(const std::vector<analysis::FlowPoint>& points,
                                          analysis::FitWeights weights,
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
