// Layering, contacts by type and g(r) on configurations whose answer is known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lfdem/analysis/structure.hpp"

namespace lfdem::analysis {
namespace {

TEST(Layering, ExactPlanesGiveOneAtTheirSpacing) {
  // 40 particles in 4 planes a spacing Lz/4 apart, offset from z = 0 and some below 0 (wrapped).
  const double Lz = 24, a = 3;
  std::vector<double> z;
  for (int k = 0; k < 40; ++k) z.push_back(1.3 + (k % 4) * Lz / 4 + (k % 3 == 0 ? -Lz : 0.0));
  const Layering l = layering(z, Lz, a);
  EXPECT_NEAR(l.psi, 1.0, 1e-12);
  EXPECT_EQ(l.mode, 4);
  EXPECT_NEAR(l.spacing, 6.0, 1e-12);
  EXPECT_EQ(l.count, 40u);
}

TEST(Layering, ModesStopAtLzOverRadius) {
  // Planes Lz/10 apart cannot be seen with radius 3 in Lz = 20 (modes 1..6): psi stays low.
  const double Lz = 20;
  std::vector<double> z;
  for (int k = 0; k < 200; ++k) z.push_back((k % 10) * Lz / 10);
  EXPECT_LT(layering(z, Lz, 3.0).psi, 1e-9);
  EXPECT_NEAR(layering(z, Lz, 1.0).psi, 1.0, 1e-12);
}

TEST(Layering, UniformRandomSitsAtItsBaseline) {
  // The mean psi over many uniform configurations equals the reported baseline, for the
  // counts the issue quotes (35 and 7 large particles at N = 200, about 0.25 and 0.6).
  std::mt19937_64 rng(7);
  const double Lz = 20.1, a = 3;
  for (std::size_t count : {35u, 7u, 400u}) {
    std::uniform_real_distribution<double> u(0, Lz);
    double mean = 0;
    const int draws = 4000;
    double baseline = 0;
    for (int d = 0; d < draws; ++d) {
      std::vector<double> z(count);
      for (double& v : z) v = u(rng);
      const Layering l = layering(z, Lz, a);
      mean += l.psi / draws;
      baseline = l.random_baseline;
    }
    EXPECT_NEAR(mean, baseline, 0.04 * baseline + 0.005) << count;
  }
  EXPECT_NEAR(layering_random_baseline(35, 6), 0.25, 0.02);
  EXPECT_NEAR(layering_random_baseline(7, 6), 0.6, 0.05);
}

TEST(Layering, EmptySpeciesIsZero) {
  const Layering l = layering({}, 10, 1);
  EXPECT_EQ(l.psi, 0);
  EXPECT_EQ(l.count, 0u);
}

TEST(ContactsByType, SplitsAndSumsToTheTotal) {
  const std::vector<char> large = {0, 0, 1, 1, 0};
  const std::vector<std::pair<int, int>> contacts = {{0, 1}, {0, 2}, {2, 3}, {1, 4}, {3, 4}};
  const ContactsByType c = contacts_by_type(large, contacts);
  EXPECT_DOUBLE_EQ(c.ss, 2.0 * 2 / 5);
  EXPECT_DOUBLE_EQ(c.sl, 2.0 * 2 / 5);
  EXPECT_DOUBLE_EQ(c.ll, 2.0 * 1 / 5);
  EXPECT_DOUBLE_EQ(c.ss + c.sl + c.ll, 2.0 * contacts.size() / large.size());
}

TEST(MinimumImage, CrossesTheShearedBoundary) {
  const ShearedBox box{10, 10, 10, 3};
  const double xi[3] = {1, 5, 0.5}, xj[3] = {1, 5, 9.5};
  double d[3];
  minimum_image(box, xi, xj, d);
  // j's nearest image is the one below the box, which the engine's convention (images above
  // shifted by +shift, geometry.hpp) places at x_j - shift: dz = -1, dx = -3.
  EXPECT_NEAR(d[2], -1, 1e-12);
  EXPECT_NEAR(d[0], -3, 1e-12);
  EXPECT_NEAR(d[1], 0, 1e-12);
}

TEST(PairDistribution, SimpleCubicLatticeHasSixNeighboursAtItsSpacing) {
  // n^3 small particles on a simple cubic lattice of spacing s: the bin holding s carries
  // exactly 6 neighbours per particle, the next shell (s sqrt 2) 12, and nothing lies between.
  const int n = 6;
  const double s = 2.5, L = n * s, dr = 0.05;
  std::vector<double> x;
  std::vector<char> large;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        x.insert(x.end(), {i * s + 0.1, j * s + 0.2, k * s + 0.3});
        large.push_back(0);
      }
  PairDistribution g(0.5 * L - 1e-9, dr);
  // A shift of one lattice spacing keeps the lattice a lattice across the boundary.
  g.add_frame(x, large, ShearedBox{L, L, L, s});
  const std::vector<double> r = g.r(), gss = g.g(0);
  const double rho = (n * n * n - 1) / (L * L * L);
  auto neighbours = [&](double lo, double hi) {
    double count = 0;
    for (std::size_t b = 0; b < r.size(); ++b) {
      if (r[b] < lo || r[b] > hi) continue;
      const double r0 = b * dr, r1 = r0 + dr;
      count += gss[b] * rho * 4.0 / 3.0 * M_PI * (r1 * r1 * r1 - r0 * r0 * r0);
    }
    return count;
  };
  EXPECT_NEAR(neighbours(s - 0.1, s + 0.1), 6, 1e-9);
  EXPECT_NEAR(neighbours(s * std::sqrt(2.0) - 0.1, s * std::sqrt(2.0) + 0.1), 12, 1e-9);
  EXPECT_NEAR(neighbours(0, s - 0.1), 0, 1e-12);
  EXPECT_NEAR(neighbours(s + 0.1, s * std::sqrt(2.0) - 0.1), 0, 1e-12);
  EXPECT_EQ(g.g(2), std::vector<double>(r.size(), 0.0));  // no large particles
}

TEST(PairDistribution, UniformRandomIsOneOnAverage) {
  std::mt19937_64 rng(3);
  const double L = 12;
  std::uniform_real_distribution<double> u(0, L);
  PairDistribution g(5.5, 0.5);
  for (int f = 0; f < 20; ++f) {
    std::vector<double> x(3 * 300);
    std::vector<char> large(300);
    for (double& v : x) v = u(rng);
    for (std::size_t k = 0; k < large.size(); ++k) large[k] = k % 3 == 0;
    g.add_frame(x, large, ShearedBox{L, L, L, 0.37 * f});
  }
  EXPECT_EQ(g.frames(), 20u);
  for (int type = 0; type < 3; ++type) {
    const std::vector<double> v = g.g(type);
    double mean = 0;
    for (std::size_t b = 4; b < v.size(); ++b) mean += v[b] / (v.size() - 4);
    EXPECT_NEAR(mean, 1.0, 0.03) << type;
  }
}

}  // namespace
}  // namespace lfdem::analysis
