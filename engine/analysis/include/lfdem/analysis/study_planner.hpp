// The decision rule of a jamming study that places its own points (issue 17, item 6): given the
// runs so far in the two regimes (frictionless and frictional stress windows), what to run next
// so that the larger of the two phi_J errors falls fastest per core-hour. Pure functions of
// their arguments (no clock, no randomness): the same runs give the same decision, so a study
// continued after a daemon restart decides as it would have. Thread-safe.
//
// Model. Each regime is fitted with the weighted jamming fit (fit_jamming, alpha = 2, A = 1,
// no bootstrap), one point per phi: the runs of a phi (a replica is a point of the study's
// sweep of its own) combined as the jamming-fit route combines the rows of a phi in a window
// (group_by_phi, flow_table.hpp: their mean, with error sqrt(sum se^2) / n), so that the
// planner's fit is the one the study reports (that route on its sweep's window). The error it
// steers by and stops on is study_error: the fit's standard error, scaled up by sqrt(chi2/dof)
// when the law misses the points by more than their errors allow. A run's information on phi_J is
// I = (d eta / d phi_J)^2 / se^2 with d eta / d phi_J = -2 (1 - phi/phi_J)^-3 phi / phi_J^2,
// and the fit's error is 1/sqrt(sum I). A run's noise follows se = k eta / sqrt(strain - discard)
// (k the regime's median over its runs) and its cost core_hours = strain c eta^b (c, b fitted
// to the regime's runs on log scales, b in [0, 2]; 0.5 with a single run). Candidates:
//   add_phi  a new phi on a grid over [phi_lo, phi_max], phi_max below every run that jammed,
//            below phi_hi and where the predicted eta stays under eta_cap (the runs that would
//            jam are never proposed), at the initial strain;
//   extend   a finished run to twice its strain (at most max_strain_factor x initial): its
//            steady window grows without paying the transient again;
//   replica  a finished run's phi again at the initial strain, for a run already at its
//            largest strain.
// Each is scored by the fall of its regime's predicted error per predicted core-hour; the best
// in the regime with the larger error is chosen. A regime with no fit yet (fewer than 3 runs or
// 2 distinct phi) gets a new phi in the largest gap of its design first.
//
// Stopping. "target" when both errors are below target_error; "budget" when the core-hours
// spent reach the budget or the chosen action's predicted cost would pass it. While a run is
// pending the rule waits (one run at a time, so each decision sees every result before it).
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "lfdem/analysis/jamming_fit.hpp"

namespace lfdem::analysis {

inline constexpr int kStudyRegimes = 2;  // 0: frictionless window, 1: frictional window
const char* study_regime_name(int regime);  // "frictionless" | "frictional"

struct StudyRun {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int regime = 0;
  double phi = 0;
  double strain = 0;          // total strain run (or asked for, while pending)
  double core_hours = 0;      // spent so far
  bool pending = false;       // queued or running
  bool jammed = false;        // finished without a usable eta_r (failed, or not steady)
  double eta_r = kNaN;        // steady-window mean, when finished and not jammed
  double eta_r_se = kNaN;     // its standard error
};

struct StudyPlanOptions {
  double phi_lo = 0.5, phi_hi = 0.64;  // the study's phi_range
  double target_error = 0.005;         // on each phi_J
  double budget_core_hours = 1;
  double initial_strain = 2;           // of a new run
  double discard_strain = 0.5;         // transient left out of the steady window
  double max_strain_factor = 4;        // an extended run's strain at most this x initial
  double eta_cap = 1000;               // a new phi's predicted eta_r stays below this
  int phi_candidates = 40;             // grid of new phi over the allowed range
  int initial_phi = 3;                 // the first design: this many phi per regime
};

enum class StudyAction { kAddPhi, kExtend, kReplica, kWait, kStop };
const char* study_action_name(StudyAction a);  // "add_phi" | "extend" | "replica" | ...

struct StudyDecision {
  StudyAction action = StudyAction::kWait;
  int regime = -1;
  double phi = StudyRun::kNaN;  // add_phi / replica: the new run's phi; extend: the run's
  int run = -1;                 // extend / replica: the index of the run in the input
  double strain = StudyRun::kNaN;  // the new (add_phi, replica) or extended total strain
  double predicted_core_hours = StudyRun::kNaN;
  double predicted_error = StudyRun::kNaN;  // the regime's error after it
  std::string stopped;  // kStop: "target" or "budget"
  std::string reason;   // one sentence with the figures that decided
};

struct StudyFits {
  std::array<JammingFitOutcome, kStudyRegimes> fits;
  std::array<double, kStudyRegimes> error{};  // +inf without a fit
};

// The two regimes' fits of the finished runs, the runs of a phi combined as group_by_phi does.
StudyFits study_fits(const std::vector<StudyRun>& runs);

// The error a study steers by and stops on, from a fit's standard error and chi2/dof:
// std_error * max(1, sqrt(chi2_per_dof)) (the Birge ratio: a law that misfits its points by
// more than their errors makes phi_J less certain than the curvature alone says); NaN
// chi2_per_dof (no degree of freedom) leaves std_error; +inf when std_error is not finite.
double study_error(double std_error, double chi2_per_dof);

// The first design: initial_phi phi per regime, evenly over the lower half of phi_range
// (phi_lo, then up to its middle), at the initial strain; each an add_phi decision.
std::vector<StudyDecision> initial_study_design(const StudyPlanOptions& options);

// The next action after `runs` (input order matters only for run indices).
StudyDecision next_study_decision(const std::vector<StudyRun>& runs,
                                  const StudyPlanOptions& options);

}  // namespace lfdem::analysis
