// The stopping rule of stop_rule.hpp.
#include "lfdem/analysis/stop_rule.hpp"

#include <algorithm>
#include <cmath>

#include "lfdem/analysis/steady_state.hpp"

namespace lfdem::analysis {
namespace {

// s has reached `mark` (output strains land on their marks up to rounding).
bool reached(double s, double mark) { return s >= mark - 1e-9 * std::max(1.0, std::fabs(mark)); }

}  // namespace

const char* stop_decision_name(StopDecision d) {
  switch (d) {
    case StopDecision::kContinue: return "continue";
    case StopDecision::kConverged: return "converged";
    case StopDecision::kMaxStrain: return "max_strain";
    case StopDecision::kStrain: return "strain";
  }
  return "continue";
}

StopDecision decide_stop(const StopRule& rule, const std::vector<double>& strain,
                         const std::vector<double>& eta_r) {
  const std::size_t n = std::min(strain.size(), eta_r.size());
  if (n == 0) return StopDecision::kContinue;
  const double s = strain[n - 1];
  if (!reached(s, rule.strain)) return StopDecision::kContinue;
  if (!rule.until) return StopDecision::kStrain;
  const SteadyEstimate e = steady_estimate(strain, eta_r, rule.discard_strain);
  // A NaN relative error (no error estimate yet, or a zero mean) never converges.
  if (e.plateau && e.relative_error() <= rule.until->rel_error) return StopDecision::kConverged;
  if (reached(s, rule.until->max_strain)) return StopDecision::kMaxStrain;
  return StopDecision::kContinue;
}

StopDecision StopTracker::add(double strain, double eta_r) {
  strain_.push_back(strain);
  eta_r_.push_back(eta_r);
  decision_ = decide_stop(rule_, strain_, eta_r_);
  return decision_;
}

StopDecision StopTracker::restore(std::vector<double> strain, std::vector<double> eta_r) {
  const std::size_t n = std::min(strain.size(), eta_r.size());
  strain.resize(n);
  eta_r.resize(n);
  strain_ = std::move(strain);
  eta_r_ = std::move(eta_r);
  decision_ = decide_stop(rule_, strain_, eta_r_);
  return decision_;
}

}  // namespace lfdem::analysis
