// The cell-list pair search against an all-pairs search, with Lees-Edwards shifts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry.hpp"
#include "lfdem/config.hpp"
#include "pair_update.hpp"
#include "sim_state.hpp"

using namespace lfdem::detail;

namespace {

std::vector<FoundPair> brute_force(const std::vector<Vec3>& x, const std::vector<double>& a,
                                   const Box& box, double g) {
  std::vector<FoundPair> out;
  for (int i = 0; i < static_cast<int>(x.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(x.size()); ++j) {
      Vec3 r = x[j] - x[i];
      box.minimum_image(r);
      const double c = pair_cutoff(a[i], a[j], g);
      if (r.squaredNorm() < c * c) out.push_back({i, j});
    }
  return out;
}

TEST(PairSearch, CellListFindsExactlyThePairsInRange) {
  std::mt19937_64 rng(3);
  for (double L : {9.0, 15.0, 31.0}) {
    for (double delta : {1.0, 1.4, 3.0}) {
      for (double shift_frac : {0.0, 0.37, 0.9}) {
        Box box{L, L * 1.1, L * 0.9, 0};
        box.shift = shift_frac * box.Lx;
        std::uniform_real_distribution<double> u(0, 1);
        const int n = static_cast<int>(0.05 * box.volume());
        std::vector<Vec3> x(n);
        std::vector<double> a(n);
        for (int k = 0; k < n; ++k) {
          x[k] = Vec3(u(rng) * box.Lx, u(rng) * box.Ly, u(rng) * box.Lz);
          a[k] = (k % 5 == 0) ? delta : 1.0;
        }
        const auto fast = find_pairs(x, a, box, 0.5);
        const auto ref = brute_force(x, a, box, 0.5);
        ASSERT_EQ(fast.size(), ref.size()) << "L " << L << " delta " << delta << " shift " << box.shift;
        for (size_t k = 0; k < ref.size(); ++k) {
          EXPECT_EQ(fast[k].i, ref[k].i);
          EXPECT_EQ(fast[k].j, ref[k].j);
        }
      }
    }
  }
}

TEST(Box, MinimumImageCarriesTheLeesEdwardsFlag) {
  Box box{10, 10, 10, 3};
  Vec3 r(0, 0, 9);  // j just below the bottom of i's image: across z
  EXPECT_EQ(box.minimum_image(r), -1);
  EXPECT_NEAR(r.z(), -1, 1e-15);
  EXPECT_NEAR(r.x(), -3, 1e-15);
  Vec3 x(2, 5, 10.5);
  EXPECT_EQ(box.wrap(x), 1);
  EXPECT_NEAR(x.z(), 0.5, 1e-15);
  EXPECT_NEAR(x.x(), 9, 1e-15);  // 2 - 3 wrapped into [0, 10)
}

}  // namespace

// The step loop's search reuses the candidates of a wider cell search while the particles and
// the Lees-Edwards shift have moved less than the skin allows (PairSearchWork); its lists must
// be those of a fresh cell search at every step, through rebuilds and boundary crossings.
TEST(PairSearch, ReusedCandidatesGiveTheFreshSearchsList) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1), v(-1, 1);
  Particles p;
  p.box = Box{16.0, 15.0, 14.0, 0};
  p.n = static_cast<int>(0.06 * p.box.volume());
  p.x.resize(p.n);
  p.disp.assign(p.n, Vec3::Zero());
  p.a.resize(p.n);
  for (int k = 0; k < p.n; ++k) {
    p.x[k] = Vec3(u(rng) * p.box.Lx, u(rng) * p.box.Ly, u(rng) * p.box.Lz);
    p.a[k] = (k % 4 == 0) ? 1.4 : 1.0;
  }
  lfdem::ModelParams model;
  PairSearchWork work;
  std::vector<Pair> pairs;
  int reused = 0;
  for (int step = 0; step < 300; ++step) {
    const double rate = 0.05, dt = 0.01;
    for (int k = 0; k < p.n; ++k) {
      const Vec3 d = (Vec3(v(rng), v(rng), v(rng)) * 0.2 + Vec3(rate * p.x[k].z(), 0, 0)) * dt;
      p.x[k] += d;
      p.disp[k] += d;
      p.box.wrap(p.x[k]);
    }
    p.box.shift += rate * dt * p.box.Lz;
    p.box.shift -= p.box.Lx * std::floor(p.box.shift / p.box.Lx);
    const bool had = work.valid;
    const auto before = work.disp_then;
    search_pairs(p, model, pairs, work);
    if (had && work.disp_then == before) ++reused;
    const auto ref = brute_force(p.x, p.a, p.box, model.lub_max_gap);
    ASSERT_EQ(pairs.size(), ref.size()) << "step " << step;
    for (size_t k = 0; k < ref.size(); ++k) {
      ASSERT_EQ(pairs[k].i, ref[k].i) << "step " << step;
      ASSERT_EQ(pairs[k].j, ref[k].j) << "step " << step;
    }
  }
  EXPECT_GT(reused, 100) << "the candidates should serve most steps";
  EXPECT_LT(reused, 299) << "and be rebuilt now and then";
}
