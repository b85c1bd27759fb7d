// The lagged factor's rescaling by the particles' diagonal blocks (src/block_rescaling.hpp):
// T_i carries particle i's current diagonal block back to the factorised one, only the blocks
// that moved are rescaled, and on a matrix that differs from the factorised one by a
// block-diagonal congruence the rescaled factor preconditions CG almost exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "block_rescaling.hpp"
#include "chain_matrix.hpp"
#include "solver.hpp"
#include "sym_matrix.hpp"
#include "thread_team.hpp"

namespace {

using lfdem::detail::BlockRescaling;
using lfdem::detail::SymBlockMatrix;
using Mat6 = SymBlockMatrix::Mat6;

// A symmetric positive definite block matrix by its blocks: a periodic side^3 lattice, random
// pair blocks, diagonal blocks dominant and not multiples of the identity.
struct Blocks {
  int particles = 0;
  std::vector<std::pair<int, int>> pairs;  // sorted, i < j
  std::vector<Mat6> diagonal, pair;        // pair[p]: rows of pairs[p].first, columns of .second

  SymBlockMatrix matrix() const {
    SymBlockMatrix m;
    m.set_pattern(particles, pairs);
    m.set_zero();
    for (size_t p = 0; p < pairs.size(); ++p) m.add_pair_block(static_cast<int>(p), pair[p]);
    for (int i = 0; i < particles; ++i) m.add_diagonal(i, diagonal[i]);
    return m;
  }
  // S B S^T for block-diagonal S.
  Blocks congruent(const std::vector<Mat6>& s) const {
    Blocks b = *this;
    for (int i = 0; i < particles; ++i) b.diagonal[i] = s[i] * diagonal[i] * s[i].transpose();
    for (size_t p = 0; p < pairs.size(); ++p)
      b.pair[p] = s[pairs[p].first] * pair[p] * s[pairs[p].second].transpose();
    return b;
  }
};

Blocks lattice(int side, std::uint64_t seed) {
  Blocks b;
  b.particles = side * side * side;
  b.pairs = lfdem::test::lattice_pairs(side);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> row_sum(b.particles, 0);
  for (const auto& pr : b.pairs) {
    Mat6 m;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) m(r, c) = u(rng);
    b.pair.push_back(m);
    row_sum[pr.first] += m.cwiseAbs().sum();
    row_sum[pr.second] += m.cwiseAbs().sum();
  }
  for (int i = 0; i < b.particles; ++i) {
    Mat6 g;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) g(r, c) = u(rng);
    b.diagonal.push_back((0.05 + row_sum[i]) * Mat6::Identity() + g * g.transpose());
  }
  return b;
}

// S_i = I for even i, I plus a random lower-triangular part of up to `amount` for odd i (each
// entry of the odd blocks changes by far more than kMinChange).
std::vector<Mat6> odd_congruence(int particles, double amount, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  std::vector<Mat6> s(particles, Mat6::Identity());
  for (int i = 1; i < particles; i += 2)
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c <= r; ++c) s[i](r, c) += (r == c ? 0.5 * std::abs(u(rng)) + amount : u(rng));
  return s;
}

Mat6 unpack(const BlockRescaling& rs, int particles, int i) {
  // T_i from its action on the unit vectors.
  std::vector<double> r(6 * particles, 0), out(6 * particles);
  Mat6 t;
  for (int c = 0; c < 6; ++c) {
    std::fill(r.begin(), r.end(), 0.0);
    r[6 * i + c] = 1;
    const double* rp = r.data();
    double* op = out.data();
    rs.apply(1, &rp, &op, nullptr);
    for (int k = 0; k < 6; ++k) t(k, c) = out[6 * i + k];
  }
  return t;
}

TEST(BlockRescaling, CarriesEachMovedBlockBackToTheFactorisedOne) {
  const Blocks b0 = lattice(4, 3);
  const std::vector<Mat6> s = odd_congruence(b0.particles, 0.3, 5);
  const Blocks b1 = b0.congruent(s);
  const SymBlockMatrix m0 = b0.matrix(), m1 = b1.matrix();
  BlockRescaling rs;
  rs.set_factorised(m0, nullptr);
  rs.set_current(m1, nullptr);
  ASSERT_TRUE(rs.ready());
  std::vector<int> odd;
  for (int i = 1; i < b0.particles; i += 2) odd.push_back(i);
  EXPECT_EQ(rs.rescaled(), odd);  // the unchanged blocks are left alone
  for (int i = 0; i < b0.particles; ++i) {
    const Mat6 t = unpack(rs, b0.particles, i);
    // T A1_ii T^T = A0_ii: the rescaled preconditioner has the current diagonal blocks (to the
    // single precision T is kept in).
    EXPECT_LT((t * b1.diagonal[i] * t.transpose() - b0.diagonal[i]).norm(), 1e-6 * b0.diagonal[i].norm()) << i;
    EXPECT_EQ(t.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0) << i;
    if (i % 2 == 0) EXPECT_EQ((t - Mat6::Identity()).norm(), 0.0) << i;
  }
  // apply_transpose is the transpose of apply.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x(m0.dimension()), y(m0.dimension()), tx(m0.dimension());
  for (double& v : x) v = u(rng);
  for (double& v : y) v = u(rng);
  const double* xp = x.data();
  double* txp = tx.data();
  rs.apply(1, &xp, &txp, nullptr);
  std::vector<double> ty = y;
  double* typ = ty.data();
  rs.apply_transpose(1, &typ, nullptr);
  double a = 0, c = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    a += tx[k] * y[k];
    c += x[k] * ty[k];
  }
  EXPECT_NEAR(a, c, 1e-12 * std::abs(a));
}

// The factor of m0 preconditions m1 = S m0 S^T: rescaled, it is m1's own factor up to the
// half-precision copy, so CG needs a fraction of the iterations it needs with the factor as it
// is. The residual bound holds either way, and a team gives the same solution bit for bit.
TEST(BlockRescaling, TheRescaledFactorFollowsACongruenceOfTheBlocks) {
  const Blocks b0 = lattice(6, 7);
  const Blocks b1 = b0.congruent(odd_congruence(b0.particles, 0.3, 11));
  const SymBlockMatrix m0 = b0.matrix(), m1 = b1.matrix();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd B(m1.dimension(), 2);
  for (Eigen::Index k = 0; k < B.size(); ++k) B.data()[k] = u(rng);
  const Eigen::MatrixXd A1 = m1.to_dense();
  long iterations[2];
  Eigen::MatrixXd X[2];
  for (int on = 0; on < 2; ++on) {
    lfdem::SolverParams p;
    p.rescale_blocks = on == 1;
    p.refactor_iterations = 1000;
    p.max_cg_iterations = 1000;
    p.factor_speed_ratio = 0;
    auto chol = lfdem::detail::make_cholmod_solver(p);
    std::string err;
    ASSERT_TRUE(chol->factor(m0, true, &err)) << err;
    ASSERT_TRUE(chol->factor(m1, false, &err)) << err;
    ASSERT_TRUE(chol->solve(B, X[on], &err)) << err;
    EXPECT_EQ(chol->counters().factorisations, 1);
    for (int c = 0; c < 2; ++c) EXPECT_LE((B.col(c) - A1 * X[on].col(c)).norm(), 1e-10 * B.col(c).norm());
    iterations[on] = chol->counters().cg_iterations;
  }
  EXPECT_LE(3 * iterations[1], iterations[0]) << iterations[1] << " rescaled, " << iterations[0] << " not";

  lfdem::SolverParams p;
  lfdem::detail::ThreadTeam team(2);
  auto chol = lfdem::detail::make_cholmod_solver(p, &team);
  std::string err;
  ASSERT_TRUE(chol->factor(m0, true, &err)) << err;
  ASSERT_TRUE(chol->factor(m1, false, &err)) << err;
  Eigen::MatrixXd Xt;
  ASSERT_TRUE(chol->solve(B, Xt, &err)) << err;
  auto alone = lfdem::detail::make_cholmod_solver(p);
  ASSERT_TRUE(alone->factor(m0, true, &err)) << err;
  ASSERT_TRUE(alone->factor(m1, false, &err)) << err;
  Eigen::MatrixXd X1;
  ASSERT_TRUE(alone->solve(B, X1, &err)) << err;
  EXPECT_EQ((Xt - X1).norm(), 0.0);
}

}  // namespace
