// The MSD slope on synthetic displacements: free random walks (a known slope, 2D per unit
// strain) and caged particles (a zero slope), through the estimator's error.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lfdem/analysis/msd.hpp"

namespace lfdem::analysis {
namespace {

// The MSD of `particles` walkers, one row per `ds` of strain, `rows` rows from strain 0. Each
// step of a walker is kick + persistence * previous step (persistence > 0 correlates the
// increments over a few rows, as real displacements are); with cage > 0 the walker is pulled
// back to its origin (an Ornstein-Uhlenbeck position: the MSD saturates, zero slope).
struct Walk {
  std::vector<double> strain, msd;
};
Walk walkers(int particles, int rows, double ds, double kick, double persistence, double cage,
             std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, kick);
  std::vector<double> y(particles, 0.0), v(particles, 0.0);
  Walk w;
  for (int r = 0; r < rows; ++r) {
    double m = 0;
    for (int p = 0; p < particles; ++p) m += y[p] * y[p];
    w.strain.push_back(ds * r);
    w.msd.push_back(m / particles);
    for (int p = 0; p < particles; ++p) {
      v[p] = persistence * v[p] + n(rng);
      y[p] += v[p] - cage * y[p];
    }
  }
  return w;
}

// Random walks with persistent steps: step variance of the sum converges to
// kick^2 / (1 - persistence)^2 per row, so the MSD slope is that over ds.
TEST(MsdSlope, DiffusiveWalkersGiveTheirSlopeWithACalibratedError) {
  const double ds = 0.01, kick = 0.02, persistence = 0.5;
  const double truth = kick * kick / ((1 - persistence) * (1 - persistence)) / ds;
  const int seeds = 60;
  double z2 = 0;
  int inside = 0;
  for (int s = 0; s < seeds; ++s) {
    const Walk w = walkers(50, 2500, ds, kick, persistence, 0.0, 300 + s);
    const MsdSlope m = msd_slope(w.strain, w.msd, 5.0);
    ASSERT_TRUE(m.valid());
    ASSERT_TRUE(m.std_error > 0);
    EXPECT_DOUBLE_EQ(m.from_strain, 5.0);
    EXPECT_DOUBLE_EQ(m.to_strain, 24.99);
    EXPECT_EQ(m.increments.samples, 1999u);
    // The mean of the increments is the end-to-end slope on equally spaced rows.
    EXPECT_NEAR(m.slope, (w.msd.back() - w.msd[500]) / (24.99 - 5.0), 1e-9 * truth);
    const double z = (m.slope - truth) / m.std_error;
    z2 += z * z;
    inside += std::fabs(z) < 2;
  }
  // The error is the scatter of the slope: z has unit variance, 2 SE cover about 95 %.
  const double rms = std::sqrt(z2 / seeds);
  EXPECT_GT(rms, 0.75);
  EXPECT_LT(rms, 1.3);
  EXPECT_GE(inside, seeds * 85 / 100);
}

// A least-squares error that treats MSD rows as independent would be far smaller than the
// scatter; the increments' error is not. Checked once against the spread over realisations.
TEST(MsdSlope, ErrorIsTheSpreadOverRealisations) {
  const double ds = 0.01;
  std::vector<double> slopes;
  double se_sum = 0;
  for (int s = 0; s < 80; ++s) {
    const Walk w = walkers(20, 2000, ds, 0.03, 0.0, 0.0, 900 + s);
    const MsdSlope m = msd_slope(w.strain, w.msd, 2.0);
    slopes.push_back(m.slope);
    se_sum += m.std_error;
  }
  double mean = 0, ss = 0;
  for (double v : slopes) mean += v / slopes.size();
  for (double v : slopes) ss += (v - mean) * (v - mean);
  const double spread = std::sqrt(ss / (slopes.size() - 1));
  EXPECT_NEAR(se_sum / slopes.size() / spread, 1.0, 0.25);
  EXPECT_NEAR(mean, 0.03 * 0.03 / ds, 3 * spread / std::sqrt(80.0));
}

// Caged particles: the MSD saturates after the transient; the slope over the window is zero
// within its error, and the error is small against the free walkers' slope.
TEST(MsdSlope, CagedParticlesGiveAZeroSlope) {
  const double ds = 0.01, kick = 0.02;
  const double free_slope = kick * kick / ds;
  int consistent = 0;
  for (int s = 0; s < 20; ++s) {
    const Walk w = walkers(50, 3000, ds, kick, 0.0, 0.05, 700 + s);
    const MsdSlope m = msd_slope(w.strain, w.msd, 5.0);
    ASSERT_TRUE(m.valid());
    consistent += std::fabs(m.slope) < 3 * m.std_error;
    EXPECT_LT(m.std_error, 0.05 * free_slope);
  }
  EXPECT_GE(consistent, 18);
  // The free walkers' slope is far from zero on the same scale.
  const Walk f = walkers(50, 3000, ds, kick, 0.0, 0.0, 700);
  const MsdSlope mf = msd_slope(f.strain, f.msd, 5.0);
  EXPECT_GT(mf.slope, 3 * mf.std_error);
}

TEST(MsdSlope, ShortAndEmptyWindows) {
  const std::vector<double> strain = {0, 0.1, 0.2, 0.3}, msd = {0, 1, 2, 3};
  const MsdSlope m = msd_slope(strain, msd, 0.1);
  EXPECT_DOUBLE_EQ(m.slope, 10.0);
  EXPECT_FALSE(m.std_error == m.std_error);  // 2 increments: no error
  EXPECT_DOUBLE_EQ(m.from_strain, 0.1);
  EXPECT_DOUBLE_EQ(m.to_strain, 0.3);
  EXPECT_FALSE(msd_slope(strain, msd, 0.3).valid());  // one row: no increment
  EXPECT_FALSE(msd_slope(strain, msd, 1.0).valid());
  EXPECT_FALSE(msd_slope({}, {}, 0).valid());
}

}  // namespace
}  // namespace lfdem::analysis
