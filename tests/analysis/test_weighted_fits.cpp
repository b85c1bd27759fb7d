// The weighted jamming fit (errors that cover the truth, bootstrap, free exponent and
// prefactor), the Wyart-Cates fit over a synthetic sweep, and the sweep-table reading the fits
// share (replicas pooled, stress and rate windows).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <cstdio>
#include <random>
#include <vector>

#include "lfdem/analysis/flow_table.hpp"
#include "lfdem/analysis/jamming_fit.hpp"
#include "lfdem/analysis/wyart_cates.hpp"

namespace lfdem::analysis {
namespace {

// Points from the law with a relative error `rel` per point and Gaussian noise of that size.
std::vector<JammingPoint> noisy_points(double phi_j, const std::vector<double>& phis, double rel,
                                       std::mt19937_64& rng, double alpha = 2, double A = 1) {
  std::normal_distribution<double> unit(0, 1);
  std::vector<JammingPoint> pts;
  for (double phi : phis) {
    const double eta = jamming_law(phi, phi_j, alpha, A), se = rel * eta;
    pts.push_back({phi, eta + se * unit(rng), se});
  }
  return pts;
}

// 200 seeded draws of 7 points whose errors (5 % of eta_r, so the points near jamming are
// the noisiest) are known: the 1-sigma curvature error and the bootstrap error each cover the
// true phi_J in about 68 % of them. With 200 draws the binomial spread of the coverage is 3.3 %,
// so the band [0.58, 0.78] is three of them.
TEST(WeightedJammingFit, ItsErrorCoversTheTruthInAbout68PercentOfDraws) {
  const double phi_j = 0.64;
  const std::vector<double> phis = {0.50, 0.52, 0.54, 0.56, 0.58, 0.60, 0.62};
  std::mt19937_64 rng(2024);
  const int draws = 200;
  int inside = 0, inside_boot = 0;
  double chi2_sum = 0;
  for (int d = 0; d < draws; ++d) {
    JammingFitOptions o;
    o.bootstrap_draws = 100;
    o.seed = 7 + d;
    const JammingFitOutcome f = fit_jamming(noisy_points(phi_j, phis, 0.05, rng), o);
    ASSERT_TRUE(f.ok) << f.problem.reason;
    EXPECT_EQ(f.fit.weights, FitWeights::kStdError);
    inside += std::fabs(f.fit.phi_j - phi_j) < f.fit.std_error;
    inside_boot += std::fabs(f.fit.phi_j - phi_j) < f.fit.bootstrap_std_error;
    chi2_sum += f.fit.chi2_per_dof;
  }
  const double coverage = double(inside) / draws, boot = double(inside_boot) / draws;
  std::printf("coverage of 1 SE over %d draws: curvature %.3f, bootstrap %.3f; mean chi2/dof %.3f\n",
              draws, coverage, boot, chi2_sum / draws);
  ::testing::Test::RecordProperty("coverage_curvature", std::to_string(coverage));
  ::testing::Test::RecordProperty("coverage_bootstrap", std::to_string(boot));
  EXPECT_GE(coverage, 0.58);
  EXPECT_LE(coverage, 0.78);
  EXPECT_GE(boot, 0.58);
  EXPECT_LE(boot, 0.78);
  EXPECT_NEAR(chi2_sum / draws, 1.0, 0.15);  // E[chi2/dof] = 1 with dof = 6
}

// The paper's method is still there: Table II with weights none gives the paper's phi_J.
TEST(WeightedJammingFit, TableIIWithWeightsNoneIsThePapersFit) {
  JammingFitOptions none;
  none.weights = FitWeights::kNone;
  const std::vector<JammingPoint> pednekar = {
      {0.60, 70}, {0.62, 120}, {0.64, 220}, {0.65, 320}, {0.66, 560}};
  const std::vector<JammingPoint> chong = {{0.550, 13}, {0.575, 19}, {0.585, 20}, {0.605, 60},
                                           {0.615, 70}, {0.630, 170}, {0.650, 700}};
  const std::vector<JammingPoint> shapiro = {
      {0.30, 2.8}, {0.35, 4.0}, {0.40, 6.0}, {0.45, 11.0}, {0.50, 21.0}};
  const double paper[3] = {0.69, 0.68, 0.64};
  int k = 0;
  for (const auto* pts : {&pednekar, &chong, &shapiro}) {
    const JammingFitOutcome o = fit_jamming(*pts, none);
    ASSERT_TRUE(o.ok) << o.problem.reason;
    EXPECT_EQ(o.fit.weights, FitWeights::kNone);
    EXPECT_NEAR(o.fit.phi_j, paper[k++], 0.01);
    EXPECT_GT(o.fit.bootstrap_std_error, 0);
    EXPECT_NEAR(o.fit.chi2_per_dof, 1.0, 1e-9);  // sigma^2 is RSS/dof by construction
    ASSERT_EQ(o.fit.normalized_residuals.size(), pts->size());
  }
  // Weights none ignores errors that are given.
  std::vector<JammingPoint> with_se = pednekar;
  for (auto& p : with_se) p.eta_r_se = 0.01 * p.eta_r;
  EXPECT_EQ(fit_jamming(with_se, none).fit.phi_j, fit_jamming(pednekar, none).fit.phi_j);
}

// A point with a large error barely moves the weighted fit, and pulls the unweighted one.
TEST(WeightedJammingFit, ANoisyPointWeighsLittle) {
  std::vector<JammingPoint> pts;
  for (double phi : {0.50, 0.53, 0.56, 0.59}) pts.push_back({phi, jamming_law(phi, 0.64), 0.5});
  pts.push_back({0.62, jamming_law(0.62, 0.64) + 200, 300});  // 1024 +- 300, off by 200
  JammingFitOptions none;
  none.weights = FitWeights::kNone;
  const JammingFitOutcome w = fit_jamming(pts), u = fit_jamming(pts, none);
  ASSERT_TRUE(w.ok && u.ok);
  EXPECT_NEAR(w.fit.phi_j, 0.64, 2e-4);
  EXPECT_GT(std::fabs(u.fit.phi_j - 0.64), 10 * std::fabs(w.fit.phi_j - 0.64));
  EXPECT_NEAR(w.fit.normalized_residuals[4], w.fit.residuals[4] / 300, 1e-12);
}

TEST(WeightedJammingFit, TheBootstrapIsReproducibleFromItsSeed) {
  std::mt19937_64 rng(5);
  const auto pts = noisy_points(0.63, {0.5, 0.53, 0.56, 0.59, 0.61}, 0.04, rng);
  JammingFitOptions a, b;
  b.seed = 2;
  const double e1 = fit_jamming(pts, a).fit.bootstrap_std_error;
  EXPECT_EQ(e1, fit_jamming(pts, a).fit.bootstrap_std_error);
  EXPECT_NE(e1, fit_jamming(pts, b).fit.bootstrap_std_error);
  EXPECT_NEAR(e1 / fit_jamming(pts, a).fit.std_error, 1.0, 0.3);
}

// alpha = 3/2 (the exponent the paper weighs against 2) and a prefactor recovered when freed.
TEST(WeightedJammingFit, AFreeExponentAndPrefactorAreRecovered) {
  std::vector<JammingPoint> pts;
  for (double phi : {0.45, 0.5, 0.54, 0.57, 0.6, 0.62})
    pts.push_back({phi, jamming_law(phi, 0.65, 1.5, 1.3), 0.01 * jamming_law(phi, 0.65, 1.5, 1.3)});
  JammingFitOptions o;
  o.fit_exponent = true;
  o.fit_prefactor = true;
  const JammingFitOutcome f = fit_jamming(pts, o);
  ASSERT_TRUE(f.ok) << f.problem.reason;
  EXPECT_NEAR(f.fit.phi_j, 0.65, 1e-5);
  EXPECT_NEAR(f.fit.exponent, 1.5, 1e-3);
  EXPECT_NEAR(f.fit.prefactor, 1.3, 1e-3);
  EXPECT_GT(f.fit.exponent_std_error, 0);
  EXPECT_GT(f.fit.prefactor_std_error, 0);
  EXPECT_EQ(f.fit.dof, 3);
  // With the exponent held at 2 the same points fit badly.
  EXPECT_GT(fit_jamming(pts).fit.chi2_per_dof, 100);
}

TEST(WeightedJammingFit, RefusalsNameThePointTheComponentAndTheReason) {
  const std::vector<JammingPoint> good = {{0.5, 16, 1}, {0.55, 30, 2}, {0.6, 100, 9}};
  auto with = [&](JammingPoint p) {
    auto v = good;
    v[1] = p;
    return fit_jamming(v);
  };
  const JammingFitOutcome zero = with({0.55, 30, 0});
  EXPECT_FALSE(zero.ok);
  EXPECT_EQ(zero.problem.point, 1u);
  EXPECT_EQ(zero.problem.component, 2);
  EXPECT_NE(zero.problem.reason.find("eta_r_se"), std::string::npos);
  const JammingFitOutcome mixed = with({0.55, 30});
  EXPECT_FALSE(mixed.ok);
  EXPECT_EQ(mixed.problem.point, 1u);
  EXPECT_EQ(mixed.problem.component, 2);
  JammingFitOptions se;
  se.weights = FitWeights::kStdError;
  const JammingFitOutcome missing = fit_jamming({{0.5, 16}, {0.55, 30}, {0.6, 100}}, se);
  EXPECT_FALSE(missing.ok);
  EXPECT_EQ(missing.problem.point, 0u);
  EXPECT_NE(missing.problem.reason.find("weights none"), std::string::npos);
  JammingFitOptions free3;
  free3.fit_exponent = free3.fit_prefactor = true;
  const JammingFitOutcome few = fit_jamming({{0.5, 16}, {0.55, 30}, {0.55, 31}, {0.6, 100}}, free3);
  EXPECT_FALSE(few.ok);
  EXPECT_NE(few.problem.reason.find("4 distinct phi"), std::string::npos) << few.problem.reason;
}

// A synthetic sweep: 5 phi by 8 stresses from a known Wyart-Cates law.
std::vector<FlowPoint> wc_points(const WyartCatesParams& truth, double rel, std::mt19937_64* rng) {
  std::normal_distribution<double> unit(0, 1);
  std::vector<FlowPoint> pts;
  for (double phi : {0.46, 0.49, 0.52, 0.54, 0.56})
    for (double sigma : {0.05, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0}) {
      const double eta = wyart_cates_eta(phi, sigma, truth), se = rel * eta;
      pts.push_back({phi, sigma, rng ? eta + se * unit(*rng) : eta, se});
    }
  return pts;
}

TEST(WyartCates, ExactFlowCurvesGiveTheTrueParameters) {
  const WyartCatesParams truth{0.64, 0.58, 2.0, 1.2};
  const WyartCatesOutcome o = fit_wyart_cates(wc_points(truth, 0.02, nullptr));
  ASSERT_TRUE(o.ok) << o.problem.reason;
  EXPECT_NEAR(o.fit.params.phi_j0, 0.64, 1e-6);
  EXPECT_NEAR(o.fit.params.phi_jmu, 0.58, 1e-6);
  EXPECT_NEAR(o.fit.params.sigma_star, 2.0, 1e-4);
  EXPECT_NEAR(o.fit.params.beta, 1.2, 1e-4);
  EXPECT_LT(o.fit.chi2, 1e-6);
  EXPECT_TRUE(o.fit.warning.empty()) << o.fit.warning;
  for (int a = 0; a < 4; ++a) {
    EXPECT_GT(o.fit.std_errors[a], 0);
    EXPECT_NEAR(o.fit.correlation[a][a], 1.0, 1e-9);
  }
}

// Noisy points (2 % errors, as a steady window gives): every parameter within 3 of its
// standard errors of the truth in each of 20 draws, and chi2/dof near 1 on average.
TEST(WyartCates, NoisyFlowCurvesRecoverTheParametersWithinTheirErrors) {
  const WyartCatesParams truth{0.64, 0.58, 2.0, 1.2};
  std::mt19937_64 rng(11);
  double chi2 = 0;
  int covered[4] = {0, 0, 0, 0};
  const int draws = 20;
  for (int d = 0; d < draws; ++d) {
    const WyartCatesOutcome o = fit_wyart_cates(wc_points(truth, 0.02, &rng));
    ASSERT_TRUE(o.ok) << o.problem.reason;
    const double got[4] = {o.fit.params.phi_j0, o.fit.params.phi_jmu, o.fit.params.sigma_star,
                           o.fit.params.beta};
    const double want[4] = {truth.phi_j0, truth.phi_jmu, truth.sigma_star, truth.beta};
    for (int a = 0; a < 4; ++a) {
      EXPECT_LT(std::fabs(got[a] - want[a]), 3 * o.fit.std_errors[a])
          << wyart_cates_parameter_names()[a] << " draw " << d;
      covered[a] += std::fabs(got[a] - want[a]) < o.fit.std_errors[a];
    }
    chi2 += o.fit.chi2_per_dof;
  }
  std::printf("Wyart-Cates: 1 SE covers phi_j0 %d, phi_jmu %d, sigma* %d, beta %d of %d; chi2/dof %.3f\n",
              covered[0], covered[1], covered[2], covered[3], draws, chi2 / draws);
  EXPECT_NEAR(chi2 / draws, 1.0, 0.2);
}

// A sweep that sees only the frictionless branch (every stress far below sigma*) cannot tell
// the onset apart from the two branches: the fit still answers, and its warning names each
// undetermined parameter with its error (here sigma* and beta, which it puts below every
// point's stress) instead of printing errors of 1e6 without comment.
TEST(WyartCates, AParameterThePointsDoNotDetermineIsNamedInTheWarning) {
  const WyartCatesParams truth{0.64, 0.58, 20.0, 1.2};
  std::vector<FlowPoint> pts;
  for (double phi : {0.50, 0.55})
    for (double sigma : {0.01, 0.02, 0.03, 0.05}) {
      const double eta = wyart_cates_eta(phi, sigma, truth);
      pts.push_back({phi, sigma, eta, 0.02 * eta});
    }
  const WyartCatesOutcome o = fit_wyart_cates(pts);
  ASSERT_TRUE(o.ok) << o.problem.reason;
  EXPECT_NE(o.fit.warning.find("not determined by these points"), std::string::npos) << o.fit.warning;
  for (int a = 0; a < 4; ++a) {
    const bool loose = !(o.fit.std_errors[a] <= (a < 2 ? 0.05 : std::fabs(a == 2 ? o.fit.params.sigma_star
                                                                                 : o.fit.params.beta)));
    const std::string name = std::string(wyart_cates_parameter_names()[a]) + " = ";
    EXPECT_EQ(o.fit.warning.find(name) != std::string::npos, loose) << name << o.fit.warning;
  }
  EXPECT_GT(o.fit.std_errors[2], o.fit.params.sigma_star);
}

TEST(WyartCates, RefusalsNameThePointTheComponentAndTheReason) {
  const WyartCatesParams truth{0.64, 0.58, 2.0, 1.2};
  auto pts = wc_points(truth, 0.02, nullptr);
  pts[3].sigma = -1;
  WyartCatesOutcome o = fit_wyart_cates(pts);
  EXPECT_FALSE(o.ok);
  EXPECT_EQ(o.problem.point, 3u);
  EXPECT_EQ(o.problem.component, 1);
  EXPECT_NE(o.problem.reason.find("sigma"), std::string::npos);
  pts = wc_points(truth, 0.02, nullptr);
  pts.resize(4);
  o = fit_wyart_cates(pts);
  EXPECT_FALSE(o.ok);
  EXPECT_NE(o.problem.reason.find("at least 5 points"), std::string::npos);
  // Three imposed stresses, measured with differences in the last digits, are three.
  std::vector<FlowPoint> three_sigma;
  int k = 0;
  for (double phi : {0.4, 0.45, 0.5})
    for (double s : {0.1, 1.0, 10.0}) {
      const double measured = s * (1 + 1e-12 * ++k);
      three_sigma.push_back({phi, measured, wyart_cates_eta(phi, measured, truth)});
    }
  o = fit_wyart_cates(three_sigma);
  EXPECT_FALSE(o.ok);
  EXPECT_EQ(o.problem.component, 1);
  EXPECT_NE(o.problem.reason.find("4 distinct sigma"), std::string::npos);
}

TEST(FlowTable, ReplicasArePooledAndAggregatedRowsAreTheOnesFitted) {
  const PooledEstimate a = pool_replicas({10, 12}, {0.1, 0.1});
  EXPECT_DOUBLE_EQ(a.mean, 11);
  EXPECT_EQ(a.count, 2);
  EXPECT_NEAR(a.std_error, 1.0, 1e-12);  // between-replica sd/sqrt(n) = 1.414/1.414
  const PooledEstimate b = pool_replicas({10, 10.01}, {1, 1});
  EXPECT_NEAR(b.std_error, std::sqrt(2.0) / 2, 1e-12);  // propagated wins
  const PooledEstimate c = pool_replicas({10, NAN}, {1, NAN});
  EXPECT_EQ(c.count, 1);
  EXPECT_DOUBLE_EQ(c.std_error, 1);

  const std::vector<std::string> cols = {"point", "configuration.generate.phi", "replica", "replicas",
                                         "state", "eta_r_mean", "eta_r_std_error",
                                         "shear_stress_mean", "shear_rate_mean"};
  const std::vector<std::vector<std::string>> rows = {
      {"0", "0.5", "0", "", "completed", "10", "1", "2", "0.2"},
      {"1", "0.5", "1", "", "completed", "12", "1", "2.1", "0.17"},
      {"0", "0.5", "", "2", "", "11", "1", "2.05", "0.185"},
      {"2", "0.55", "0", "", "failed", "", "", "", ""},
      {"2", "0.55", "", "0", "", "", "", "", ""}};
  const FlowTableRead r = read_flow_table(cols, rows);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.points.size(), 1u);
  EXPECT_EQ(r.points[0].row, 2u);
  EXPECT_EQ(r.points[0].replicas, 2);
  const PhiGroups in = group_by_phi(r.points, {FlowWindow::By::kRate, 0.1, 0.2});
  ASSERT_EQ(in.points.size(), 1u);
  EXPECT_DOUBLE_EQ(in.points[0].eta_r, 11);
  EXPECT_TRUE(group_by_phi(r.points, {FlowWindow::By::kStress, 3, 4}).points.empty());
  // A bound equal to an imposed stress holds its measured value, a few ulps below it.
  TablePoint at_bound = r.points[0];
  at_bound.sigma = 0.099999999999999784;
  EXPECT_EQ(group_by_phi({at_bound}, {FlowWindow::By::kStress, 0.1, 0.3}).points.size(), 1u);
  EXPECT_TRUE(group_by_phi({at_bound}, {FlowWindow::By::kStress, 0.1001, 0.3}).points.empty());

  // A phi whose pooled eta_r is not above 1 (or not finite) is left out of a fit, by index.
  PhiGroups mixed;
  for (double eta : {3.0, 1.0, -132.0, 8.0, std::numeric_limits<double>::quiet_NaN()}) {
    mixed.points.push_back({0.5 + 0.01 * static_cast<double>(mixed.points.size()), eta, 1.0});
    mixed.members.push_back({mixed.points.size() - 1});
  }
  const FittableGroups f = fittable_groups(mixed, jamming_eta_floor(JammingFitOptions{}));
  ASSERT_EQ(f.kept.points.size(), 2u);
  EXPECT_DOUBLE_EQ(f.kept.points[1].eta_r, 8.0);
  EXPECT_EQ(f.kept.members[1], std::vector<std::size_t>{3});
  EXPECT_EQ(f.left_out, (std::vector<std::size_t>{1, 2, 4}));
  // The floor is the fit's own: with a free prefactor any eta_r > 0 is on the law.
  JammingFitOptions free_prefactor;
  free_prefactor.fit_prefactor = true;
  EXPECT_EQ(fittable_groups(mixed, jamming_eta_floor(free_prefactor)).left_out,
            (std::vector<std::size_t>{2, 4}));

  const FlowTableRead bad = read_flow_table({"point", "eta_r_mean"}, {});
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("configuration.generate.phi"), std::string::npos);
}

}  // namespace
}  // namespace lfdem::analysis
