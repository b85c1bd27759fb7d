// When a run stops: at its fixed strain, or, with the run spec's optional "until", at the
// first output point past that strain where the steady-state η_r is known well enough, or at
// until.max_strain. Written once here and called by `lfdem run`, by the daemon's job runner
// (after every row, and on the rows rebuilt after a resume) and by /v1/jobs/{id}/result (on the
// completed rows, to say why the job stopped). Pure functions on plain vectors and a small
// value class; thread-safe except that one StopTracker must not be fed from two threads.
//
// The rule, at the latest row (strain s, every row before it in time order):
//   without until:  stop ("strain") once s >= strain;
//   with until:     continue while s < strain; then stop "converged" when the estimate of η_r
//                   over the rows at strain >= discard_strain (steady_estimate) has a plateau
//                   and relative_error() <= rel_error; else stop "max_strain" once
//                   s >= max_strain; else continue.
// Strains are compared with a relative tolerance of 1e-9, the engine's own for output points.
// Strains are dimensionless; η_r is relative viscosity (any positive series works).
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "lfdem/analysis/steady_state.hpp"

namespace lfdem::analysis {

// The run spec's "until" block.
struct Until {
  double rel_error = 0.02;  // stop once SE(η_r)/|mean η_r| is at most this, in (0, 1)
  double max_strain = 0;    // never go past this strain (>= the spec's strain)
};

struct StopRule {
  double strain = 0;          // the spec's "strain": never stop before it
  double discard_strain = 0;  // analysis.discard_strain: start of the steady window
  std::optional<Until> until;
  // The strain the engine is asked to reach: until->max_strain with until, strain without.
  double engine_target() const { return until ? until->max_strain : strain; }
};

enum class StopDecision { kContinue, kConverged, kMaxStrain, kStrain };

// "continue", "converged", "max_strain", "strain": the last three are /result's "stopped".
const char* stop_decision_name(StopDecision d);

// The decision at the last row of (strain, eta_r), both in time order (extra entries of the
// longer vector are ignored). No rows: kContinue.
StopDecision decide_stop(const StopRule& rule, const std::vector<double>& strain,
                         const std::vector<double>& eta_r);

// The same rule fed row by row, as a run produces them (or as a resumed run re-reads them).
class StopTracker {
 public:
  explicit StopTracker(StopRule rule) : rule_(rule) {}
  // Appends one row and returns the decision at it.
  StopDecision add(double strain, double eta_r);
  // Replaces the rows by a whole series (as a resumed run re-reads its results) and returns
  // the decision at its last row; the same as add()ing them one by one, in one pass.
  StopDecision restore(std::vector<double> strain, std::vector<double> eta_r);
  StopDecision decision() const { return decision_; }  // at the last row added
  const StopRule& rule() const { return rule_; }
  std::size_t rows() const { return strain_.size(); }
  // The steady-state estimate of eta_r over the rows so far (the one the rule judged).
  SteadyEstimate estimate() const { return steady_estimate(strain_, eta_r_, rule_.discard_strain); }

 private:
  StopRule rule_;
  std::vector<double> strain_;
  std::vector<double> eta_r_;
  StopDecision decision_ = StopDecision::kContinue;
};

}  // namespace lfdem::analysis
