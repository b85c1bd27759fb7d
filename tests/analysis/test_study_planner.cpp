// The jamming study's decision rule on synthetic runs: fake results drawn from the law with a
// known phi_J per regime, noise se = k eta / sqrt(steady strain) and cost growing with eta, runs
// at or past phi_J jamming. The rule must reach the target error with fewer core-hours than the
// cheapest uniform grid over the same phi_range (any number of phi, any strain) that reaches
// the same error; it must never propose a phi past a run that jammed; it must decide the same
// again from the same runs; and it must stop on its budget.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "lfdem/analysis/flow_table.hpp"
#include "lfdem/analysis/study_planner.hpp"

namespace lfdem::analysis {
namespace {

constexpr double kTruePhiJ[kStudyRegimes] = {0.64, 0.58};
constexpr double kNoise = 0.3;         // se = k eta / sqrt(strain - discard)
constexpr double kCostPerStrain = 0.01;  // core-hours per unit strain at eta = 1, x eta^0.5

struct Simulator {
  std::mt19937_64 rng;
  StudyPlanOptions o;
  explicit Simulator(std::uint64_t seed, StudyPlanOptions options) : rng(seed), o(options) {}

  double cost(double strain, double eta) const {
    return kCostPerStrain * strain * std::sqrt(eta);
  }
  // The steady-window mean of `strain_window` of steady strain at phi.
  double draw(double eta, double strain_window) {
    std::normal_distribution<double> n(0, kNoise * eta / std::sqrt(strain_window));
    return std::max(1.01, eta + n(rng));
  }
  StudyRun run(int regime, double phi, double strain) {
    StudyRun r;
    r.regime = regime;
    r.phi = phi;
    r.strain = strain;
    if (phi >= kTruePhiJ[regime] - 0.003) {
      r.jammed = true;
      r.core_hours = cost(strain, o.eta_cap);
      return r;
    }
    const double eta = jamming_law(phi, kTruePhiJ[regime]);
    const double w = strain - o.discard_strain;
    r.eta_r = draw(eta, w);
    r.eta_r_se = kNoise * eta / std::sqrt(w);
    r.core_hours = cost(strain, eta);
    return r;
  }
  void extend(StudyRun& r, double strain) {
    const double eta = jamming_law(r.phi, kTruePhiJ[r.regime]);
    const double w = r.strain - o.discard_strain, more = strain - r.strain;
    r.eta_r = (w * r.eta_r + more * draw(eta, more)) / (w + more);
    r.eta_r_se = kNoise * eta / std::sqrt(w + more);
    r.core_hours += cost(more, eta);
    r.strain = strain;
  }
};

struct StudyOutcome {
  std::vector<StudyRun> runs;
  std::vector<StudyDecision> decisions;
  StudyDecision last;
  double core_hours = 0;
};

StudyOutcome run_study(std::uint64_t seed, const StudyPlanOptions& o) {
  Simulator sim(seed, o);
  StudyOutcome out;
  for (const StudyDecision& d : initial_study_design(o)) {
    out.runs.push_back(sim.run(d.regime, d.phi, d.strain));
    out.decisions.push_back(d);
  }
  for (int i = 0; i < 400; ++i) {
    const StudyDecision d = next_study_decision(out.runs, o);
    out.last = d;
    if (d.action == StudyAction::kStop) break;
    EXPECT_NE(d.action, StudyAction::kWait);
    out.decisions.push_back(d);
    if (d.action == StudyAction::kExtend) sim.extend(out.runs[d.run], d.strain);
    else out.runs.push_back(sim.run(d.regime, d.phi, d.strain));
  }
  for (const StudyRun& r : out.runs) out.core_hours += r.core_hours;
  return out;
}

// The cheapest uniform grid per regime over the study's phi_range reaching `target`: n phi in
// 3..24, each at strain initial x 1..32 (the runs at or past phi_J jam and are paid for, as
// a grid that does not know phi_J pays for them); +inf when none does.
double uniform_grid_core_hours(std::uint64_t seed, const StudyPlanOptions& o, double target) {
  double total = 0;
  for (int g = 0; g < kStudyRegimes; ++g) {
    double best = std::numeric_limits<double>::infinity();
    for (int n = 3; n <= 24; ++n)
      for (double m : {1.0, 2.0, 4.0, 8.0, 16.0, 32.0}) {
        Simulator sim(seed * 1000 + n * 10 + static_cast<int>(m), o);
        std::vector<StudyRun> runs;
        double cost = 0;
        const double hi = o.phi_hi;
        for (int i = 0; i < n; ++i) {
          runs.push_back(sim.run(g, o.phi_lo + (hi - o.phi_lo) * i / (n - 1), o.initial_strain * m));
          cost += runs.back().core_hours;
        }
        if (study_fits(runs).error[g] < target) best = std::min(best, cost);
      }
    total += best;
  }
  return total;
}

StudyPlanOptions options() {
  StudyPlanOptions o;
  o.phi_lo = 0.45;
  o.phi_hi = 0.66;
  o.target_error = 0.002;
  o.budget_core_hours = 1000;
  o.initial_strain = 2;
  o.discard_strain = 0.5;
  return o;
}

TEST(StudyPlanner, ReachesTheTargetCheaperThanAnyUniformGrid) {
  const StudyPlanOptions o = options();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const StudyOutcome s = run_study(seed, o);
    ASSERT_EQ(s.last.action, StudyAction::kStop) << s.last.reason;
    ASSERT_EQ(s.last.stopped, "target") << s.last.reason;
    const StudyFits f = study_fits(s.runs);
    int actions[3] = {0, 0, 0};
    for (const auto& d : s.decisions)
      if (d.action != StudyAction::kStop) ++actions[static_cast<int>(d.action)];
    for (int g = 0; g < kStudyRegimes; ++g) {
      EXPECT_LT(f.error[g], o.target_error);
      EXPECT_LT(std::fabs(f.fits[g].fit.phi_j - kTruePhiJ[g]), 4 * f.error[g])
          << "seed " << seed << " regime " << g;
    }
    const double uniform = uniform_grid_core_hours(seed, o, o.target_error);
    std::printf("seed %llu: study %.3f core-hours (%zu runs; add_phi %d, extend %d, replica %d), "
                "cheapest uniform grid %.3f\n",
                static_cast<unsigned long long>(seed), s.core_hours, s.runs.size(), actions[0],
                actions[1], actions[2], uniform);
    EXPECT_LT(s.core_hours, uniform) << "seed " << seed;
  }
}

TEST(StudyPlanner, NeverProposesAPhiPastARunThatJammed) {
  StudyPlanOptions o = options();
  const StudyOutcome s = run_study(7, o);
  for (std::size_t i = 0; i < s.decisions.size(); ++i) {
    const StudyDecision& d = s.decisions[i];
    if (d.action != StudyAction::kAddPhi) continue;
    EXPECT_LT(d.phi, o.phi_hi + 1e-12);
  }
  // A run that jammed bounds the new phi of its regime from then on.
  std::vector<StudyRun> runs;
  Simulator sim(3, o);
  for (double phi : {0.45, 0.5, 0.55, 0.57}) runs.push_back(sim.run(1, phi, 2));
  for (double phi : {0.45, 0.5, 0.55, 0.6, 0.62}) runs.push_back(sim.run(0, phi, 2));
  StudyRun jam;
  jam.regime = 1;
  jam.phi = 0.572;
  jam.strain = 2;
  jam.jammed = true;
  jam.core_hours = 0.1;
  runs.push_back(jam);
  for (int i = 0; i < 30; ++i) {
    const StudyDecision d = next_study_decision(runs, o);
    if (d.action == StudyAction::kStop) break;
    if (d.regime == 1 && d.action == StudyAction::kAddPhi) {
      EXPECT_LT(d.phi, 0.572) << d.reason;
    }
    if (d.action == StudyAction::kExtend) sim.extend(runs[d.run], d.strain);
    else runs.push_back(sim.run(d.regime, d.phi, d.strain));
  }
}

TEST(StudyPlanner, SameRunsSameDecisionAndAReason) {
  const StudyPlanOptions o = options();
  Simulator sim(11, o);
  std::vector<StudyRun> runs;
  for (const StudyDecision& d : initial_study_design(o)) runs.push_back(sim.run(d.regime, d.phi, d.strain));
  const StudyDecision a = next_study_decision(runs, o);
  const StudyDecision b = next_study_decision(runs, o);
  EXPECT_EQ(a.action, b.action);
  EXPECT_EQ(a.phi, b.phi);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_NE(a.reason.find("phi_J error"), std::string::npos) << a.reason;
  EXPECT_NE(a.reason.find("core-hours"), std::string::npos) << a.reason;
  // While a run is pending the rule waits.
  runs.back().pending = true;
  EXPECT_EQ(next_study_decision(runs, o).action, StudyAction::kWait);
}

StudyRun finished(int regime, double phi, double eta, double se) {
  StudyRun r;
  r.regime = regime;
  r.phi = phi;
  r.strain = 2;
  r.core_hours = 0.01;
  r.eta_r = eta;
  r.eta_r_se = se;
  return r;
}

// The planner's fit is the one the study reports: the jamming-fit route's reading of the study's
// sweep table (read_flow_table, group_by_phi over the window, the weighted fit), where a
// replica is a row of its own at the same phi and stress. And a law that misses its points by
// more than their errors allow (chi2/dof > 1) widens the error the study steers by to
// std_error sqrt(chi2/dof).
TEST(StudyPlanner, ItsFitIsTheReportedOneAndAMisfitWidensItsError) {
  const std::vector<StudyRun> runs = {finished(0, 0.50, 10, 0.3), finished(0, 0.54, 16, 0.5),
                                      finished(0, 0.58, 26, 2.2), finished(0, 0.58, 22.6, 0.46)};
  const StudyFits f = study_fits(runs);
  ASSERT_TRUE(f.fits[0].ok) << f.fits[0].problem.reason;
  // The table the daemon serves for such a study, one row per run, stress 0.173 imposed.
  const std::vector<std::string> cols = {"point", "configuration.generate.phi", "replica", "state",
                                         "eta_r_mean", "eta_r_std_error", "shear_stress_mean"};
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    char phi[32], eta[32], se[32];
    std::snprintf(phi, sizeof phi, "%.17g", runs[k].phi);
    std::snprintf(eta, sizeof eta, "%.17g", runs[k].eta_r);
    std::snprintf(se, sizeof se, "%.17g", runs[k].eta_r_se);
    rows.push_back({std::to_string(k), phi, k == 3 ? "1" : "0", "completed", eta, se,
                    "0.17320508075688767"});
  }
  const FlowTableRead table = read_flow_table(cols, rows);
  ASSERT_TRUE(table.ok) << table.error;
  JammingFitOptions fo;
  fo.weights = FitWeights::kStdError;
  fo.bootstrap_draws = 0;
  const JammingFitOutcome reported =
      fit_jamming(group_by_phi(table.points, {FlowWindow::By::kStress, 0.1, 0.3}).points, fo);
  ASSERT_TRUE(reported.ok);
  EXPECT_NEAR(f.fits[0].fit.phi_j, reported.fit.phi_j, 1e-12);
  EXPECT_NEAR(f.fits[0].fit.std_error, reported.fit.std_error, 1e-12);
  EXPECT_EQ(f.fits[0].fit.normalized_residuals.size(), 3u);  // three phi, not four runs
  const double chi2 = reported.fit.chi2_per_dof;
  ASSERT_GT(chi2, 1.5) << "these points must misfit the law for the second half of the test";
  EXPECT_NEAR(f.error[0], reported.fit.std_error * std::sqrt(chi2), 1e-12);
  EXPECT_DOUBLE_EQ(study_error(0.002, 0.5), 0.002);  // a good fit keeps its error
  EXPECT_DOUBLE_EQ(study_error(0.002, 4.0), 0.004);
  EXPECT_TRUE(std::isinf(study_error(StudyRun::kNaN, 1.0)));
  // Three phi are needed, replicas or not: two phi with replicas give no fit.
  const StudyFits two = study_fits({finished(0, 0.5, 10, 0.3), finished(0, 0.5, 11, 0.3),
                                    finished(0, 0.54, 16, 0.5)});
  EXPECT_FALSE(std::isfinite(two.error[0]));
}

TEST(StudyPlanner, StopsOnItsBudgetAndSaysSo) {
  StudyPlanOptions o = options();
  // The first design's cost, plus half a core-hour: far short of what the target needs.
  Simulator sim(2, o);
  double first = 0;
  for (const StudyDecision& d : initial_study_design(o)) first += sim.run(d.regime, d.phi, d.strain).core_hours;
  o.budget_core_hours = first + 0.5;
  const StudyOutcome s = run_study(2, o);
  ASSERT_EQ(s.last.action, StudyAction::kStop);
  EXPECT_EQ(s.last.stopped, "budget") << s.last.reason;
  EXPECT_LE(s.core_hours, o.budget_core_hours + 1e-9);
}

}  // namespace
}  // namespace lfdem::analysis
