// The steady-state estimator on series whose answer is known: AR(1) noise (the exact
// asymptotic standard error of the mean is sigma_e / (1 - rho) / sqrt(n)), stationary series
// for the drift flag's false-alarm rate, and series with a trend or a step for its power.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lfdem/analysis/steady_state.hpp"

namespace lfdem::analysis {
namespace {

// x_t = rho x_{t-1} + e_t, e_t ~ N(0, sigma_e^2), started from the stationary distribution.
std::vector<double> ar1(double rho, std::size_t n, std::uint64_t seed, double sigma_e = 1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> e(0, sigma_e);
  std::vector<double> x(n);
  double prev = e(rng) / std::sqrt(1 - rho * rho);
  for (auto& xi : x) xi = prev = rho * prev + e(rng);
  return x;
}

double exact_se(double rho, std::size_t n, double sigma_e = 1.0) {
  return sigma_e / (1 - rho) / std::sqrt(static_cast<double>(n));
}

struct Case {
  double rho;
  std::size_t n;
};

// The standard error, averaged over seeded realisations, is within 20 % of the exact one; the
// naive sd/sqrt(n) would be off by a factor sqrt((1 + rho) / (1 - rho)), 4.4 at rho = 0.9.
TEST(SteadyState, Ar1StandardErrorWithin20PercentOfTheExactOne) {
  const Case cases[] = {{0.0, 2000}, {0.5, 2000}, {0.8, 3000}, {0.9, 2000},
                        {0.9, 5000}, {0.95, 5000}};
  for (const Case& c : cases) {
    const int seeds = 20;
    double sum = 0;
    int plateaus = 0;
    for (int s = 0; s < seeds; ++s) {
      const SteadyEstimate e = estimate(ar1(c.rho, c.n, 1000 + s));
      ASSERT_TRUE(e.has_error());
      ASSERT_GE(e.blocks, kMinBlocks);
      EXPECT_EQ(e.samples, c.n);
      EXPECT_LE(e.block_size * e.blocks, c.n);
      sum += e.std_error;
      plateaus += e.plateau;
    }
    const double ratio = sum / seeds / exact_se(c.rho, c.n);
    EXPECT_GT(ratio, 0.8) << "rho " << c.rho << " n " << c.n;
    EXPECT_LT(ratio, 1.2) << "rho " << c.rho << " n " << c.n;
    EXPECT_GE(plateaus, seeds * 3 / 4) << "rho " << c.rho << " n " << c.n;
  }
}

// Windows only 13-25 correlation times long (tau = (1 + rho) / (1 - rho) rows): the plain
// blocking error would be 20-30 % low here (the chosen blocks are still correlated); widened by
// their lag-1 correlation it stays within 20 % of the exact one.
TEST(SteadyState, Ar1ShortWindowsErrorWithin20Percent) {
  const Case cases[] = {{0.9, 300}, {0.95, 500}, {0.98, 2000}};
  for (const Case& c : cases) {
    const int seeds = 40;
    double sum = 0;
    for (int s = 0; s < seeds; ++s) {
      const SteadyEstimate e = estimate(ar1(c.rho, c.n, 3000 + s));
      ASSERT_TRUE(e.has_error());
      EXPECT_GE(e.block_correlation, 0);
      EXPECT_LE(e.block_correlation, kMaxBlockLag1);
      sum += e.std_error;
    }
    const double ratio = sum / seeds / exact_se(c.rho, c.n);
    EXPECT_GT(ratio, 0.8) << "rho " << c.rho << " n " << c.n;
    EXPECT_LT(ratio, 1.2) << "rho " << c.rho << " n " << c.n;
  }
}

// The error is calibrated, not just right on average: |mean - 0| < 2 SE in about 95 % of
// realisations (a too-small error would show as a low coverage).
TEST(SteadyState, Ar1CoverageOfTwoStandardErrors) {
  for (double rho : {0.5, 0.9}) {
    const int seeds = 400;
    int inside = 0;
    for (int s = 0; s < seeds; ++s) {
      const SteadyEstimate e = estimate(ar1(rho, 3000, 5000 + s));
      inside += std::fabs(e.mean) < 2 * e.std_error;
    }
    EXPECT_GT(inside, seeds * 88 / 100) << "rho " << rho;
    EXPECT_LT(inside, seeds * 99 / 100) << "rho " << rho;
  }
}

// The error scales with the noise and not with the level.
TEST(SteadyState, ErrorIsShiftInvariantAndScalesWithTheNoise) {
  std::vector<double> x = ar1(0.7, 2000, 11);
  const SteadyEstimate a = estimate(x);
  for (auto& v : x) v = 50 + 3 * v;
  const SteadyEstimate b = estimate(x);
  EXPECT_NEAR(b.mean, 50 + 3 * a.mean, 1e-9);
  EXPECT_NEAR(b.std_error, 3 * a.std_error, 1e-9 * b.std_error);
  EXPECT_EQ(a.block_size, b.block_size);
  EXPECT_EQ(a.drift, b.drift);
  EXPECT_NEAR(b.relative_error(), b.std_error / std::fabs(b.mean), 1e-15);
}

// On stationary series the drift flag seldom fires.
TEST(SteadyState, DriftFalseAlarmRateIsSmallOnStationarySeries) {
  for (const Case& c : {Case{0.0, 2000}, Case{0.9, 2000}, Case{0.9, 5000}, Case{0.95, 3000}}) {
    const int seeds = 500;
    int alarms = 0;
    for (int s = 0; s < seeds; ++s) alarms += estimate(ar1(c.rho, c.n, 20000 + s)).drift;
    EXPECT_LT(alarms, seeds * 5 / 100) << "rho " << c.rho << " n " << c.n << ": " << alarms;
  }
}

// A linear trend and a step between the halves, each of a few standard errors of the
// stationary mean, are flagged in (nearly) every realisation.
TEST(SteadyState, DriftFlagsALinearTrendAndAStep) {
  const std::size_t n = 3000;
  const double rho = 0.9, se = exact_se(rho, n);
  const int seeds = 50;
  int trend_flags = 0, step_flags = 0;
  for (int s = 0; s < seeds; ++s) {
    std::vector<double> t = ar1(rho, n, 40000 + s), st = t;
    // Relaxation: the level falls by 20 stationary SEs over the window (the paper's zeta = 0.85
    // low-stress runs lose a few per cent of eta_r over the window this way).
    for (std::size_t i = 0; i < n; ++i) t[i] -= 20 * se * static_cast<double>(i) / n;
    for (std::size_t i = n / 2; i < n; ++i) st[i] += 10 * se;
    const SteadyEstimate et = estimate(t), es = estimate(st);
    trend_flags += et.drift;
    step_flags += es.drift;
    EXPECT_GT(et.trend_sigmas, 0);
    EXPECT_GT(es.halves_sigmas, 0);
  }
  EXPECT_GE(trend_flags, seeds * 95 / 100);
  EXPECT_GE(step_flags, seeds * 95 / 100);
}

// A series too short for any blocking level: the mean, no error, no plateau; nothing throws.
TEST(SteadyState, TooShortSeriesGivesAMeanAndNoError) {
  for (std::size_t n : {0, 1, 2, 7}) {
    std::vector<double> x(n, 2.5);
    const SteadyEstimate e = estimate(x);
    EXPECT_EQ(e.samples, n);
    EXPECT_FALSE(e.has_error()) << n;
    EXPECT_FALSE(e.plateau) << n;
    EXPECT_FALSE(e.drift) << n;
    EXPECT_EQ(e.blocks, 0u);
    EXPECT_TRUE(std::isnan(e.relative_error()));
    if (n) EXPECT_DOUBLE_EQ(e.mean, 2.5);
    else EXPECT_FALSE(e.valid());
  }
  // Enough rows for blocks but not for a plateau: an error, flagged as a lower bound.
  const SteadyEstimate s = estimate(ar1(0.99, 12, 3));
  EXPECT_TRUE(s.has_error());
  EXPECT_FALSE(s.plateau);
}

// A constant series has a zero error and no drift (no division by zero).
TEST(SteadyState, ConstantSeries) {
  const SteadyEstimate e = estimate(std::vector<double>(500, 7.0));
  EXPECT_DOUBLE_EQ(e.mean, 7.0);
  EXPECT_EQ(e.std_error, 0.0);
  EXPECT_FALSE(e.drift);
}

// steady_estimate takes the rows at strain >= discard_strain only.
TEST(SteadyState, DiscardWindow) {
  const std::vector<double> noise = ar1(0.5, 400, 8);
  std::vector<double> strain, v, tail;
  for (int i = 0; i < 400; ++i) {
    strain.push_back(0.05 * i);
    v.push_back(i < 100 ? 100.0 : 1.0 + 0.01 * noise[i]);
    if (i >= 100) tail.push_back(v.back());
  }
  const SteadyEstimate e = steady_estimate(strain, v, 5.0);
  EXPECT_EQ(e.samples, 300u);
  EXPECT_EQ(e.mean, estimate(tail).mean);
  EXPECT_EQ(e.std_error, estimate(tail).std_error);
  EXPECT_FALSE(e.drift);
  const SteadyEstimate all = steady_estimate(strain, v, 0.0);
  EXPECT_EQ(all.samples, 400u);
  EXPECT_TRUE(all.drift);  // the transient is a step between the halves
}

TEST(SteadyState, ChiSquaredQuantile) {
  EXPECT_NEAR(chi2_quantile_95(1), 3.841, 1e-3);
  EXPECT_NEAR(chi2_quantile_95(10), 18.307, 1e-3);
  EXPECT_NEAR(chi2_quantile_95(30), 43.773, 0.05);
  EXPECT_NEAR(chi2_quantile_95(100), 124.342, 0.1);
}

}  // namespace
}  // namespace lfdem::analysis
