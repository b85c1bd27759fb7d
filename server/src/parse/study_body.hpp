// The body of POST /v1/studies/jamming turned into a checked request, and the sweep points a
// study's decisions make, free of HTTP and of the store (a study's state is the store's; its
// rule is lfdem_analysis's study_planner.hpp). Private to server/src. Pure; thread-safe.
//
// A study runs the base spec under stress control at one imposed stress per regime: the
// geometric mean sqrt(lo hi) of its window (sigma/sigma0), so that the measured stress of every
// run lies inside the window the fits select on. Its points vary configuration.generate.phi
// (rounded to 1e-4) and control.stress; a replica varies the generator seed (base + replica),
// as a sweep's replicas do.
#pragma once

#include <array>
#include <string>

#include <nlohmann/json.hpp>

#include "lfdem/analysis/study_planner.hpp"
#include "lfdem/store/sweep_records.hpp"
#include "parse/sweep_grid.hpp"

namespace lfdem::server {

inline constexpr const char* kStudyPhiPath = "configuration.generate.phi";
inline constexpr const char* kStudyStressPath = "control.stress";
inline constexpr int kMaxInitialPhi = 16;

struct JammingStudyRequest {
  std::string name;
  nlohmann::json base;  // the run spec as given
  std::array<std::array<double, 2>, analysis::kStudyRegimes> windows{};  // [lo, hi], sigma/sigma0
  std::array<double, analysis::kStudyRegimes> stress{};  // the runs' imposed stress per regime
  analysis::StudyPlanOptions plan;  // phi_range, target, budget, strains from the base spec
  // The request as stored: every key, defaults filled, key-sorted.
  nlohmann::json stored() const;
};

// {"name", "base", "phi_range": [lo, hi], "windows": {"frictionless": [lo, hi], "frictional":
// [lo, hi]}, "target_error", "budget_core_hours", "initial_phi"} -> the request; a 400 naming
// the field otherwise ("base.<key>" for a base the run-spec check refuses). The base must
// generate its configuration, run a fixed strain (no until), and not set control.rate.
Outcome<JammingStudyRequest> jamming_study_from_body(const nlohmann::json& body,
                                                     const SubmissionCheck& check);

// The regime whose imposed stress `stress` is (-1 for none).
int study_regime_of(const JammingStudyRequest& r, double stress);

// phi as a study's point holds it: rounded to 1e-4.
double study_phi(double phi);

// The sweep point of a run at (regime, phi), replica `replica`, named `job_name`: values
// {"configuration.generate.phi", "control.stress"}, the spec checked by `check`.
Outcome<store::NewSweepPoint> study_point(const JammingStudyRequest& r, int regime, double phi,
                                          int replica, const std::string& job_name,
                                          const SubmissionCheck& check);

}  // namespace lfdem::server
