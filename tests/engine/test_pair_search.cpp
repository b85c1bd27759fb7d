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

// Radii: bidisperse with every fifth particle of radius delta; delta < 0 draws them instead,
// uniform in [1, -delta] (more distinct radii than the search has classes, with pairs on both
// sides of the size ratio 2 where pair_cutoff changes form); delta = 0: three radii 1, 1.99 and
// 2.01 (a class each, on both sides of that ratio).
double radius(int k, double delta, std::mt19937_64& rng) {
  if (delta > 0) return (k % 5 == 0) ? delta : 1.0;
  if (delta == 0) return k % 3 == 0 ? 1.0 : (k % 3 == 1 ? 1.99 : 2.01);
  return std::uniform_real_distribution<double>(1, -delta)(rng);
}

TEST(PairSearch, CellListFindsExactlyThePairsInRange) {
  std::mt19937_64 rng(3);
  for (double L : {9.0, 15.0, 31.0}) {
    for (double delta : {1.0, 1.4, 3.0, 0.0, -2.3}) {
      for (double shift_frac : {0.0, 0.37, 0.9}) {
        Box box{L, L * 1.1, L * 0.9, 0};
        box.shift = shift_frac * box.Lx;
        std::uniform_real_distribution<double> u(0, 1);
        const int n = static_cast<int>(0.05 * box.volume());
        std::vector<Vec3> x(n);
        std::vector<double> a(n);
        for (int k = 0; k < n; ++k) {
          x[k] = Vec3(u(rng) * box.Lx, u(rng) * box.Ly, u(rng) * box.Lz);
          a[k] = radius(k, delta, rng);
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

// With more distinct radii than classes, one cell list serves all, and a particle's reach must
// cover its range with every partner: pair_cutoff drops where the size ratio passes 2, so the
// range with the largest radius (2.01 here: 3.51) is shorter than that with a radius of 1.99
// (3.7375). The pair below sits at 3.7, one cell beyond the shorter reach.
TEST(PairSearch, FindsAPairBeyondTheRangeWithTheLargestRadius) {
  const Box box{25, 25, 25, 0};
  const std::vector<double> a{1.0, 1.99, 2.01, 1.2, 1.3, 1.4, 1.5};
  const std::vector<Vec3> x{Vec3(1.4, 12, 12), Vec3(5.1, 12, 12), Vec3(12, 3, 3), Vec3(20, 20, 3),
                            Vec3(3, 20, 20), Vec3(20, 3, 20), Vec3(12, 20, 12)};
  ASSERT_GT(static_cast<int>(a.size()), PairSearch::kMaxClasses);
  ASSERT_LT(3.7, pair_cutoff(1.0, 1.99, 0.5));
  const auto found = find_pairs(x, a, box, 0.5);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].i, 0);
  EXPECT_EQ(found[0].j, 1);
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

// Particles at uniform random positions in `box`, `density` per unit volume, every
// `large_every`-th of radius 1.4, the others 1.
Particles random_particles(const Box& box, double density, int large_every, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Particles p;
  p.box = box;
  p.n = static_cast<int>(density * p.box.volume());
  p.x.resize(p.n);
  p.disp.assign(p.n, Vec3::Zero());
  p.a.resize(p.n);
  for (int k = 0; k < p.n; ++k) {
    p.x[k] = Vec3(u(rng) * p.box.Lx, u(rng) * p.box.Ly, u(rng) * p.box.Lz);
    p.a[k] = (k % large_every == 0) ? 1.4 : 1.0;
  }
  return p;
}

}  // namespace

// The step loop's search reuses the candidates of a wider cell search while the particles and
// the Lees-Edwards shift have moved less than the skin allows (PairSearchWork); its lists must
// be those of a fresh cell search at every step, through rebuilds and boundary crossings.
TEST(PairSearch, ReusedCandidatesGiveTheFreshSearchsList) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> v(-1, 1);
  Particles p = random_particles(Box{16.0, 15.0, 14.0, 0}, 0.06, 4, rng);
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

// The pair updates and the search share their loops with a team in fixed parts: the lists, and
// every field of every pair, must be those of the same steps without a team, while pairs enter,
// touch, slide and leave.
TEST(PairSearch, ATeamGivesTheSamePairsAsOneThread) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> v(-1, 1);
  Particles p = random_particles(Box{14.0, 13.0, 12.0, 0}, 0.08, 3, rng);
  lfdem::ModelParams model;
  PairSearchWork work_one, work_team2, work_team3;
  ThreadTeam team2(2), team3(3);
  std::vector<Pair> one, with2, with3;
  search_pairs(p, model, one, work_one);
  search_pairs(p, model, with2, work_team2, &team2);
  search_pairs(p, model, with3, work_team3, &team3);
  std::vector<Vec3> vel(p.n), omega(p.n);
  size_t contacts = 0, left = 0;
  for (int step = 0; step < 200; ++step) {
    const double rate = 0.05, dt = 0.01;
    for (int k = 0; k < p.n; ++k) {
      vel[k] = Vec3(v(rng), v(rng), v(rng)) * 0.5 + Vec3(rate * p.x[k].z(), 0, 0);
      omega[k] = Vec3(v(rng), v(rng), v(rng));
      const Vec3 d = vel[k] * dt;
      p.x[k] += d;
      p.disp[k] += d;
      p.box.wrap(p.x[k]);
    }
    p.box.shift += rate * dt * p.box.Lz;
    p.box.shift -= p.box.Lx * std::floor(p.box.shift / p.box.Lx);
    const size_t before = one.size();
    // What the update must keep: the listed pairs still within their cutoff, in order.
    std::vector<FoundPair> staying;
    for (const Pair& q : one) {
      Vec3 r = p.x[q.j] - p.x[q.i];
      p.box.minimum_image(r);
      if (r.norm() <= q.cutoff) staying.push_back({q.i, q.j});
    }
    const double s1 = update_pairs(p, model, vel, omega, rate, dt, one);
    ASSERT_EQ(one.size(), staying.size()) << "step " << step;
    for (size_t k = 0; k < one.size(); ++k) {
      ASSERT_EQ(one[k].i, staying[k].i) << "step " << step;
      ASSERT_EQ(one[k].j, staying[k].j) << "step " << step;
    }
    const double s2 = update_pairs(p, model, vel, omega, rate, dt, with2, &team2);
    const double s3 = update_pairs(p, model, vel, omega, rate, dt, with3, &team3);
    left += before - one.size();
    EXPECT_EQ(s1, s2);
    EXPECT_EQ(s1, s3);
    search_pairs(p, model, one, work_one);
    search_pairs(p, model, with2, work_team2, &team2);
    search_pairs(p, model, with3, work_team3, &team3);
    ASSERT_EQ(one.size(), with2.size()) << "step " << step;
    ASSERT_EQ(one.size(), with3.size()) << "step " << step;
    for (size_t k = 0; k < one.size(); ++k) {
      for (const std::vector<Pair>* other : {&with2, &with3}) {
        const Pair& a = one[k];
        const Pair& b = (*other)[k];
        ASSERT_EQ(a.i, b.i);
        ASSERT_EQ(a.j, b.j);
        ASSERT_EQ(a.contact, b.contact);
        ASSERT_EQ(a.m, b.m);
        ASSERT_EQ(a.xi, b.xi);
        ASSERT_EQ(a.n, b.n);
        ASSERT_EQ(a.stretch, b.stretch);
        ASSERT_EQ(a.slip_speed, b.slip_speed);
      }
      if (one[k].contact != lfdem::detail::kNoContact) ++contacts;
    }
  }
  EXPECT_GT(contacts, 100u) << "the steps should have contacts";
  EXPECT_GT(left, 20u) << "and pairs that leave the list";
}
