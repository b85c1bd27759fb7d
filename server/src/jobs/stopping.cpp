// The stopping rule over result rows (stopping.hpp).
#include "lfdem/server/stopping.hpp"

namespace lfdem::server {
namespace {

void split(const std::vector<Sample>& rows, std::vector<double>& strain, std::vector<double>& eta) {
  strain.reserve(rows.size());
  eta.reserve(rows.size());
  for (const Sample& s : rows) {
    strain.push_back(s.strain);
    eta.push_back(s.eta_r);
  }
}

}  // namespace

analysis::StopDecision restore_stop_tracker(analysis::StopTracker& tracker,
                                            const std::vector<Sample>& rows) {
  std::vector<double> strain, eta;
  split(rows, strain, eta);
  return tracker.restore(std::move(strain), std::move(eta));
}

nlohmann::json stopped_field(store::JobState state, const analysis::StopRule& rule,
                             const std::vector<Sample>& rows) {
  if (state != store::JobState::kCompleted) return nullptr;
  std::vector<double> strain, eta;
  split(rows, strain, eta);
  const analysis::StopDecision d = analysis::decide_stop(rule, strain, eta);
  if (d == analysis::StopDecision::kContinue) return nullptr;
  return analysis::stop_decision_name(d);
}

}  // namespace lfdem::server
