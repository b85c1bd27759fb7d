// The jamming study's decision rule (study_planner.hpp).
#include "lfdem/analysis/study_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lfdem/analysis/flow_table.hpp"

namespace lfdem::analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool usable(const StudyRun& r) {
  return !r.pending && !r.jammed && std::isfinite(r.eta_r) && r.eta_r > 1 &&
         std::isfinite(r.eta_r_se) && r.eta_r_se > 0;
}

double median(std::vector<double> v) {
  if (v.empty()) return StudyRun::kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// d eta / d phi_J of the law at phi.
double sensitivity(double phi, double phi_j) {
  const double x = 1 - phi / phi_j;
  return x <= 0 ? kInf : 2 * std::pow(x, -3) * phi / (phi_j * phi_j);
}

// What the runs of one regime say about noise and cost.
struct RegimeModel {
  double k = 0.3;        // se = k eta / sqrt(strain - discard)
  double log_c = 0;      // core_hours / strain = exp(log_c) eta^b
  double b = 0.5;
  bool has_cost = false;
  double cost(double strain, double eta) const {
    return strain * std::exp(log_c) * std::pow(eta, b);
  }
};

RegimeModel regime_model(const std::vector<StudyRun>& runs, int regime,
                         const StudyPlanOptions& o) {
  RegimeModel m;
  std::vector<double> ks, xs, ys;
  for (const StudyRun& r : runs) {
    if (r.regime != regime || !usable(r) || r.strain <= o.discard_strain) continue;
    ks.push_back(r.eta_r_se / r.eta_r * std::sqrt(r.strain - o.discard_strain));
    if (r.core_hours > 0) {
      xs.push_back(std::log(r.eta_r));
      ys.push_back(std::log(r.core_hours / r.strain));
    }
  }
  if (!ks.empty()) m.k = median(ks);
  if (xs.empty()) {
    // No cost seen in this regime: any run's cost per strain, else one core-hour per strain.
    std::vector<double> all;
    for (const StudyRun& r : runs)
      if (!r.pending && r.core_hours > 0 && r.strain > 0) all.push_back(r.core_hours / r.strain);
    m.log_c = all.empty() ? 0.0 : std::log(median(all));
    return m;
  }
  m.has_cost = true;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) mx += xs[i], my += ys[i];
  mx /= xs.size();
  my /= xs.size();
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    sxx += (xs[i] - mx) * (xs[i] - mx);
    sxy += (xs[i] - mx) * (ys[i] - my);
  }
  if (xs.size() >= 2 && sxx > 1e-12) m.b = std::clamp(sxy / sxx, 0.0, 2.0);
  m.log_c = my - m.b * mx;
  return m;
}

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

}  // namespace

const char* study_regime_name(int regime) {
  return regime == 0 ? "frictionless" : "frictional";
}

const char* study_action_name(StudyAction a) {
  switch (a) {
    case StudyAction::kAddPhi: return "add_phi";
    case StudyAction::kExtend: return "extend";
    case StudyAction::kReplica: return "replica";
    case StudyAction::kWait: return "wait";
    case StudyAction::kStop: return "stop";
  }
  return "?";
}

double study_error(double std_error, double chi2_per_dof) {
  if (!std::isfinite(std_error)) return kInf;
  return std::isfinite(chi2_per_dof) && chi2_per_dof > 1 ? std_error * std::sqrt(chi2_per_dof)
                                                          : std_error;
}

StudyFits study_fits(const std::vector<StudyRun>& runs) {
  StudyFits out;
  for (int g = 0; g < kStudyRegimes; ++g) {
    // The runs of each phi (replicas, a phi run again) combined by the rule the jamming-fit
    // route applies to the study's sweep table (group_by_phi): every run of a regime lies in
    // its window by construction, so the window here is everything.
    std::vector<TablePoint> table;
    for (const StudyRun& r : runs)
      if (r.regime == g && usable(r)) {
        TablePoint p;
        p.row = table.size();
        p.phi = r.phi;
        p.sigma = 1;
        p.eta_r = r.eta_r;
        p.eta_r_se = r.eta_r_se;
        table.push_back(p);
      }
    const PhiGroups groups = group_by_phi(table, {FlowWindow::By::kStress, -kInf, kInf});
    out.error[g] = kInf;
    if (groups.points.size() < 3) {
      out.fits[g].problem.reason = "fewer than 3 phi with a finished run";
      continue;
    }
    JammingFitOptions fo;
    fo.weights = FitWeights::kStdError;
    fo.bootstrap_draws = 0;
    out.fits[g] = fit_jamming(groups.points, fo);
    const JammingFit& f = out.fits[g].fit;
    if (out.fits[g].ok && f.phi_j < 1) out.error[g] = study_error(f.std_error, f.chi2_per_dof);
  }
  return out;
}

std::vector<StudyDecision> initial_study_design(const StudyPlanOptions& o) {
  std::vector<StudyDecision> out;
  const int n = std::max(1, o.initial_phi);
  const double top = o.phi_lo + 0.5 * (o.phi_hi - o.phi_lo);
  for (int g = 0; g < kStudyRegimes; ++g)
    for (int i = 0; i < n; ++i) {
      StudyDecision d;
      d.action = StudyAction::kAddPhi;
      d.regime = g;
      d.phi = n == 1 ? o.phi_lo : o.phi_lo + (top - o.phi_lo) * i / (n - 1);
      d.strain = o.initial_strain;
      d.reason = std::string("initial design: ") + std::to_string(n) + " phi over the lower half "
                 "of phi_range for the " + study_regime_name(g) + " fit";
      out.push_back(d);
    }
  return out;
}

StudyDecision next_study_decision(const std::vector<StudyRun>& runs, const StudyPlanOptions& o) {
  StudyDecision d;
  double spent = 0;
  bool pending = false;
  for (const StudyRun& r : runs) {
    spent += r.core_hours;
    pending = pending || r.pending;
  }
  const StudyFits fits = study_fits(runs);
  const std::string errs = "errors " + fmt("%.4g", fits.error[0]) + " (frictionless), " +
                           fmt("%.4g", fits.error[1]) + " (frictional)";
  if (fits.error[0] < o.target_error && fits.error[1] < o.target_error) {
    d.action = StudyAction::kStop;
    d.stopped = "target";
    d.reason = "both phi_J " + errs + " are below the target " + fmt("%.4g", o.target_error) +
               " (standard errors, times sqrt(chi2/dof) where that exceeds 1)";
    return d;
  }
  if (spent >= o.budget_core_hours) {
    d.action = StudyAction::kStop;
    d.stopped = "budget";
    d.reason = fmt("%.4g", spent) + " core-hours spent of the budget " +
               fmt("%.4g", o.budget_core_hours) + "; " + errs;
    return d;
  }
  if (pending) {
    d.reason = "a run is pending";
    return d;
  }
  // The regime whose error is larger (the frictionless one on a tie).
  const int g = fits.error[1] > fits.error[0] ? 1 : 0;
  const RegimeModel m = regime_model(runs, g, o);
  d.regime = g;
  const std::string why = std::string(study_regime_name(g)) + " phi_J error " +
                          fmt("%.4g", fits.error[g]) + " is the larger (" + errs + ")";

  // The highest phi a new run may take: below every run that jammed and below phi_hi.
  double phi_max = o.phi_hi;
  for (const StudyRun& r : runs)
    if (r.regime == g && r.jammed) phi_max = std::min(phi_max, r.phi - 0.002);
  std::vector<double> have;
  for (const StudyRun& r : runs)
    if (r.regime == g) have.push_back(r.phi);

  if (!std::isfinite(fits.error[g])) {
    // No fit yet: a new phi in the largest gap of the regime's design.
    std::vector<double> pts = have;
    pts.push_back(o.phi_lo);
    pts.push_back(phi_max);
    std::sort(pts.begin(), pts.end());
    double best = -1, at = o.phi_lo;
    for (std::size_t i = 1; i < pts.size(); ++i)
      if (pts[i] - pts[i - 1] > best) best = pts[i] - pts[i - 1], at = 0.5 * (pts[i] + pts[i - 1]);
    d.action = StudyAction::kAddPhi;
    d.phi = at;
    d.strain = o.initial_strain;
    d.predicted_core_hours = m.cost(o.initial_strain, 10);
    d.reason = why + "; no fit yet (" + fits.fits[g].problem.reason +
               "): a new phi in the largest gap of the design";
    if (spent + d.predicted_core_hours > o.budget_core_hours) {
      d.action = StudyAction::kStop;
      d.stopped = "budget";
      d.reason = "the next run would pass the budget; " + errs;
    }
    return d;
  }

  const double phi_j = fits.fits[g].fit.phi_j;
  double info = 1 / (fits.error[g] * fits.error[g]);
  const double window0 = o.initial_strain - o.discard_strain;
  double best_score = -1;
  int considered = 0;
  auto consider = [&](StudyAction a, double phi, int run, double strain, double gain,
                      double cost) {
    if (!(gain > 0) || !(cost > 0)) return;
    ++considered;
    const double err_after = 1 / std::sqrt(info + gain);
    const double score = (fits.error[g] - err_after) / cost;
    if (score <= best_score) return;
    best_score = score;
    d.action = a;
    d.phi = phi;
    d.run = run;
    d.strain = strain;
    d.predicted_core_hours = cost;
    d.predicted_error = err_after;
  };
  // New phi: where the law is steep enough to tell phi_J, but short of where runs would jam.
  const double eta_phi_max = phi_j * (1 - 1 / std::sqrt(o.eta_cap));
  const double hi = std::min(phi_max, eta_phi_max);
  for (int i = 0; i < o.phi_candidates && hi > o.phi_lo; ++i) {
    const double phi = o.phi_lo + (hi - o.phi_lo) * (i + 0.5) / o.phi_candidates;
    bool near = false;
    for (double h : have) near = near || std::fabs(h - phi) < 0.002;
    if (near) continue;
    const double eta = jamming_law(phi, phi_j);
    const double se = m.k * eta / std::sqrt(window0);
    const double s = sensitivity(phi, phi_j);
    consider(StudyAction::kAddPhi, phi, -1, o.initial_strain, s * s / (se * se),
             m.cost(o.initial_strain, eta));
  }
  // Extend or replicate a finished run.
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const StudyRun& r = runs[i];
    if (r.regime != g || !usable(r) || r.phi >= phi_j) continue;
    const double s = sensitivity(r.phi, phi_j);
    const double w = r.strain - o.discard_strain;
    const double cost_per_strain = r.core_hours > 0 ? r.core_hours / r.strain
                                                    : m.cost(1, r.eta_r);
    if (r.strain * 2 <= o.max_strain_factor * o.initial_strain + 1e-9) {
      const double se2 = r.eta_r_se * std::sqrt(w / (w + r.strain));
      consider(StudyAction::kExtend, r.phi, static_cast<int>(i), 2 * r.strain,
               s * s * (1 / (se2 * se2) - 1 / (r.eta_r_se * r.eta_r_se)),
               cost_per_strain * r.strain);
    } else {
      const double se = m.k * r.eta_r / std::sqrt(window0);
      consider(StudyAction::kReplica, r.phi, static_cast<int>(i), o.initial_strain,
               s * s / (se * se), cost_per_strain * o.initial_strain);
    }
  }
  if (best_score < 0) {
    d.action = StudyAction::kStop;
    d.stopped = "budget";
    d.reason = why + "; no action is left that would lower it";
    return d;
  }
  if (spent + d.predicted_core_hours > o.budget_core_hours) {
    const std::string best = study_action_name(d.action);
    d.action = StudyAction::kStop;
    d.stopped = "budget";
    d.reason = "the best action (" + best + ") would cost " +
               fmt("%.4g", d.predicted_core_hours) + " core-hours, past the budget; " + errs;
    return d;
  }
  d.reason = why + "; " + study_action_name(d.action) + " at phi " + fmt("%.4f", d.phi) +
             (d.run >= 0 ? " (run " + std::to_string(d.run) + ")" : std::string()) +
             " to strain " + fmt("%.3g", d.strain) + ": predicted error " +
             fmt("%.4g", fits.error[g]) + " -> " + fmt("%.4g", d.predicted_error) + " for " +
             fmt("%.3g", d.predicted_core_hours) + " core-hours, the most per core-hour of " +
             std::to_string(considered) + " candidates";
  return d;
}

}  // namespace lfdem::analysis
