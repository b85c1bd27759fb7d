// The jamming fit on the seed paper's Table II (literature data it refits) and on synthetic data
// drawn from the law with a known phi_J, with and without noise; and its refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lfdem/analysis/jamming_fit.hpp"

namespace lfdem::analysis {
namespace {

double fitted(const std::vector<JammingPoint>& pts) {
  const JammingFitOutcome o = fit_jamming(pts);
  EXPECT_TRUE(o.ok) << o.problem.reason;
  EXPECT_EQ(o.fit.residuals.size(), pts.size());
  return o.fit.phi_j;
}

// Table II of Malbranche, Chakraborty & Morris: phi and eta of three literature data sets, and
// the phi_J the paper's method (this fit) gives for each.
TEST(JammingFit, RecoversThePapersTableII) {
  // Pednekar et al. (simulations, delta = 3, zeta = 0.65): phi_J = 0.69.
  const std::vector<JammingPoint> pednekar = {
      {0.60, 70}, {0.62, 120}, {0.64, 220}, {0.65, 320}, {0.66, 560}};
  // Chong et al. (experiments, delta = 3.2, zeta = 0.75): phi_J = 0.68.
  const std::vector<JammingPoint> chong = {{0.550, 13}, {0.575, 19}, {0.585, 20}, {0.605, 60},
                                           {0.615, 70}, {0.630, 170}, {0.650, 700}};
  // Shapiro & Probstein (experiments, delta = 4, zeta = 0.5): phi_J = 0.64. The table's last
  // row, phi = 0.55 with eta = 0.50, is left out: a relative viscosity below 1 is impossible and
  // below the phi = 0.50 row's 21 (eta rises with phi), so it is a misprint (probably 50.0);
  // the law cannot give eta_r <= 1, and fit_jamming would refuse it.
  const std::vector<JammingPoint> shapiro = {
      {0.30, 2.8}, {0.35, 4.0}, {0.40, 6.0}, {0.45, 11.0}, {0.50, 21.0}};
  EXPECT_NEAR(fitted(pednekar), 0.69, 0.01);
  EXPECT_NEAR(fitted(chong), 0.68, 0.01);
  EXPECT_NEAR(fitted(shapiro), 0.64, 0.01);

  std::vector<JammingPoint> with_misprint = shapiro;
  with_misprint.push_back({0.55, 0.50});
  const JammingFitOutcome bad = fit_jamming(with_misprint);
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ(bad.problem.point, 5u);
  EXPECT_EQ(bad.problem.component, 1);
}

// The fit is the least-squares minimum: moving phi_J either way raises the residual sum, and
// the residuals are eta_r minus the law at the fitted phi_J.
TEST(JammingFit, IsTheLeastSquaresMinimumWithItsResiduals) {
  const std::vector<JammingPoint> pts = {{0.550, 13}, {0.575, 19}, {0.585, 20}, {0.605, 60},
                                         {0.615, 70}, {0.630, 170}, {0.650, 700}};
  const JammingFitOutcome o = fit_jamming(pts);
  ASSERT_TRUE(o.ok);
  auto rss = [&](double pj) {
    double s = 0;
    for (const auto& p : pts) s += std::pow(p.eta_r - jamming_law(p.phi, pj), 2);
    return s;
  };
  EXPECT_NEAR(o.fit.rss, rss(o.fit.phi_j), 1e-9 * o.fit.rss);
  for (double d : {1e-5, 1e-4, 1e-3}) {
    EXPECT_GT(rss(o.fit.phi_j + d), o.fit.rss);
    EXPECT_GT(rss(o.fit.phi_j - d), o.fit.rss);
  }
  for (std::size_t i = 0; i < pts.size(); ++i)
    EXPECT_NEAR(o.fit.residuals[i], pts[i].eta_r - jamming_law(pts[i].phi, o.fit.phi_j), 1e-9);
  EXPECT_GT(o.fit.std_error, 0);
  EXPECT_LT(o.fit.std_error, 0.01);
}

// Exact data from the law: phi_J to near machine precision and a zero error.
TEST(JammingFit, ExactSyntheticDataGiveTheTruePhiJ) {
  for (double phi_j : {0.58, 0.64, 0.723}) {
    std::vector<JammingPoint> pts;
    for (double phi = 0.40; phi < phi_j - 0.02; phi += 0.03) pts.push_back({phi, jamming_law(phi, phi_j)});
    const JammingFitOutcome o = fit_jamming(pts);
    ASSERT_TRUE(o.ok);
    EXPECT_NEAR(o.fit.phi_j, phi_j, 1e-9) << phi_j;
    EXPECT_LT(o.fit.std_error, 1e-7);
    for (double r : o.fit.residuals) EXPECT_NEAR(r, 0, 1e-6);
  }
  // Three points suffice (two would leave no degree of freedom).
  EXPECT_NEAR(fitted({{0.5, jamming_law(0.5, 0.63)}, {0.55, jamming_law(0.55, 0.63)},
                      {0.6, jamming_law(0.6, 0.63)}}),
              0.63, 1e-9);
}

// Noisy data (constant absolute noise, the fit's own assumption): the estimates scatter about
// the true phi_J by about their reported standard error, and 2 SE cover most of them.
TEST(JammingFit, NoisySyntheticDataAreUnbiasedWithACalibratedError) {
  const double phi_j = 0.66, noise = 3.0;
  const std::vector<double> phis = {0.50, 0.52, 0.54, 0.56, 0.58, 0.60, 0.61, 0.62};
  std::mt19937_64 rng(99);
  std::normal_distribution<double> e(0, noise);
  const int seeds = 300;
  double sum = 0, sum2 = 0, se_sum = 0;
  int inside = 0;
  for (int s = 0; s < seeds; ++s) {
    std::vector<JammingPoint> pts;
    for (double phi : phis) pts.push_back({phi, jamming_law(phi, phi_j) + e(rng)});
    const JammingFitOutcome o = fit_jamming(pts);
    ASSERT_TRUE(o.ok);
    sum += o.fit.phi_j;
    sum2 += o.fit.phi_j * o.fit.phi_j;
    se_sum += o.fit.std_error;
    inside += std::fabs(o.fit.phi_j - phi_j) < 2 * o.fit.std_error;
  }
  const double mean = sum / seeds, sd = std::sqrt(sum2 / seeds - mean * mean);
  EXPECT_NEAR(mean, phi_j, 3 * sd / std::sqrt(static_cast<double>(seeds)) + 1e-5);
  EXPECT_NEAR(se_sum / seeds / sd, 1.0, 0.2);
  EXPECT_GT(inside, seeds * 85 / 100);  // t with 7 degrees of freedom: about 91 %
  EXPECT_LT(inside, seeds * 99 / 100);
}

TEST(JammingFit, RefusalsNameThePointAndTheReason) {
  const JammingFitOutcome none = fit_jamming({});
  EXPECT_FALSE(none.ok);
  EXPECT_EQ(none.problem.point, FitProblem::npos);
  EXPECT_NE(none.problem.reason.find("at least 3"), std::string::npos);
  EXPECT_FALSE(fit_jamming({{0.5, 10}}).ok);
  const JammingFitOutcome two = fit_jamming({{0.5, 10}, {0.55, 20}});
  EXPECT_FALSE(two.ok);
  EXPECT_NE(two.problem.reason.find("at least 3 points"), std::string::npos) << two.problem.reason;

  struct Bad {
    JammingPoint p;
    int component;
  };
  for (const Bad& b : {Bad{{0.0, 10}, 0}, Bad{{-0.1, 10}, 0}, Bad{{1.0, 10}, 0},
                       Bad{{NAN, 10}, 0}, Bad{{0.5, 1.0}, 1}, Bad{{0.5, 0.3}, 1},
                       Bad{{0.5, INFINITY}, 1}, Bad{{0.5, NAN}, 1}}) {
    const JammingFitOutcome o = fit_jamming({{0.4, 5}, {0.45, 8}, b.p});
    EXPECT_FALSE(o.ok) << b.p.phi << " " << b.p.eta_r;
    EXPECT_EQ(o.problem.point, 2u);
    EXPECT_EQ(o.problem.component, b.component);
    EXPECT_NE(o.problem.reason.find(b.component == 0 ? "phi" : "eta_r"), std::string::npos);
  }
}

// Identical points once gave phi_J 1.707 +- 4.6e-16: one phi determines no phi_J.
TEST(JammingFit, OneDistinctPhiIsRefusedAndPhiJAboveOneIsFlagged) {
  for (const auto& pts : {std::vector<JammingPoint>{{0.5, 10}, {0.5, 10}, {0.5, 10}},
                          std::vector<JammingPoint>{{0.5, 10}, {0.5, 12}, {0.5, 11}}}) {
    const JammingFitOutcome o = fit_jamming(pts);
    EXPECT_FALSE(o.ok) << "phi_J " << o.fit.phi_j;
    EXPECT_EQ(o.problem.point, FitProblem::npos);
    EXPECT_NE(o.problem.reason.find("distinct phi"), std::string::npos) << o.problem.reason;
  }
  const JammingFitOutcome far = fit_jamming(
      {{0.1, jamming_law(0.1, 1.5)}, {0.15, jamming_law(0.15, 1.5)}, {0.2, jamming_law(0.2, 1.5)}});
  ASSERT_TRUE(far.ok) << far.problem.reason;
  EXPECT_NEAR(far.fit.phi_j, 1.5, 1e-6);
  EXPECT_NE(far.fit.warning.find("not a volume fraction"), std::string::npos);
  const JammingFitOutcome near = fit_jamming({{0.5, jamming_law(0.5, 0.64)},
                                                  {0.53, jamming_law(0.53, 0.64)},
                                                  {0.55, jamming_law(0.55, 0.64)}});
  ASSERT_TRUE(near.ok);
  EXPECT_TRUE(near.fit.warning.empty()) << near.fit.warning;
}

TEST(JammingFit, TheLaw) {
  EXPECT_DOUBLE_EQ(jamming_law(0.3, 0.6), 4.0);
  EXPECT_TRUE(std::isinf(jamming_law(0.6, 0.6)));
  EXPECT_TRUE(std::isinf(jamming_law(0.7, 0.6)));
}

}  // namespace
}  // namespace lfdem::analysis
