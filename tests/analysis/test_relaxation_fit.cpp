// The Fig. 8 relaxation law fitted to synthetic series with known parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lfdem/analysis/relaxation_fit.hpp"

namespace lfdem::analysis {
namespace {

TEST(RelaxationFit, RecoversThePaperParametersWithoutNoise) {
  std::vector<double> g, y;
  for (int k = 0; k <= 300; ++k) {
    g.push_back(0.1 * k);
    y.push_back(relaxation_law(g.back(), 12, 0.15, 13));
  }
  const RelaxationFitOutcome o = fit_relaxation(g, y);
  ASSERT_TRUE(o.ok) << o.problem.reason;
  EXPECT_NEAR(o.fit.A, 12, 1e-6);
  EXPECT_NEAR(o.fit.B, 0.15, 1e-8);
  EXPECT_NEAR(o.fit.C, 13, 1e-6);
  EXPECT_TRUE(o.fit.bounded);
  EXPECT_EQ(o.fit.points, 301u);
}

TEST(RelaxationFit, ErrorsCoverTheTruthUnderNoise) {
  // 200 noisy series: the reported standard error of B covers the truth about 68 % of the time.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 1.0);
  int covered = 0;
  const int draws = 200;
  for (int d = 0; d < draws; ++d) {
    std::vector<double> g, y;
    for (int k = 0; k <= 150; ++k) {
      g.push_back(0.2 * k);
      y.push_back(relaxation_law(g.back(), 12, 0.15, 13) + noise(rng));
    }
    const RelaxationFitOutcome o = fit_relaxation(g, y);
    ASSERT_TRUE(o.ok);
    if (std::fabs(o.fit.B - 0.15) < o.fit.se_B) ++covered;
  }
  EXPECT_GT(covered, 0.58 * draws);
  EXPECT_LT(covered, 0.78 * draws);
}

TEST(RelaxationFit, WindowAwayFromZeroStrain) {
  std::vector<double> g, y;
  for (int k = 0; k <= 100; ++k) {
    g.push_back(20 + 0.1 * k);
    y.push_back(relaxation_law(g.back(), 40, 0.3, 5));
  }
  const RelaxationFitOutcome o = fit_relaxation(g, y);
  ASSERT_TRUE(o.ok);
  EXPECT_NEAR(o.fit.A, 40, 1e-4 * 40);
  EXPECT_NEAR(o.fit.B, 0.3, 1e-7);
  EXPECT_NEAR(o.fit.C, 5, 1e-5);
}

TEST(RelaxationFit, FlatSeriesIsNotBounded) {
  std::vector<double> g, y;
  for (int k = 0; k < 50; ++k) {
    g.push_back(k);
    y.push_back(7.0 + 1e-3 * k);  // a straight line: no exponential resolved
  }
  const RelaxationFitOutcome o = fit_relaxation(g, y);
  ASSERT_TRUE(o.ok);
  EXPECT_FALSE(o.fit.bounded);
}

TEST(RelaxationFit, RefusesWithTheReason) {
  EXPECT_FALSE(fit_relaxation({0, 1, 2}, {3, 2, 1}).ok);
  const RelaxationFitOutcome same = fit_relaxation({1, 1, 2, 2}, {3, 2, 1, 0});
  EXPECT_FALSE(same.ok);
  EXPECT_NE(same.problem.reason.find("distinct"), std::string::npos);
  const RelaxationFitOutcome nan = fit_relaxation({0, 1, 2, 3}, {1, NAN, 1, 1});
  ASSERT_FALSE(nan.ok);
  EXPECT_EQ(nan.problem.point, 1u);
  EXPECT_EQ(nan.problem.component, 1);
}

}  // namespace
}  // namespace lfdem::analysis
