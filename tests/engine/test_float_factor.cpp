// The single-precision supernodal factor (float_factor.hpp) against CHOLMOD's own double solve
// with the same factor: a layout or permutation slip would be off by O(1), single precision is
// off by about 1e-7; one and two columns per pass give the same columns; a simplicial factor
// is refused. take_values() gives the same copy as load_values(), drops the whole huge-page
// extents of the double values it has read (and nothing else), and CHOLMOD's next
// factorisation into those pages gives the same factor. The single-precision factorisation
// on the analysis alone agrees with CHOLMOD's double one to single precision, reproduces itself
// bit for bit, and reports a pivot lost in single precision, which the solver then hands to
// CHOLMOD.
#include <gtest/gtest.h>

#include <cstdio>

#include <Eigen/Eigenvalues>

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "chain_matrix.hpp"
#include "float_factor.hpp"
#include "lfdem/process_memory.hpp"
#include "solver.hpp"
#include "thread_team.hpp"

namespace {

struct Cholmod {
  cholmod_common c;
  cholmod_sparse* A = nullptr;
  cholmod_factor* L = nullptr;
  Cholmod(const lfdem::detail::SymBlockMatrix& m, int supernodal) {
    cholmod_start(&c);
    c.print = 0;
    c.supernodal = supernodal;
    const size_t n = m.dimension(), nz = m.row_indices().size();
    A = cholmod_allocate_sparse(n, n, nz, 1, 1, -1, CHOLMOD_REAL, &c);
    std::memcpy(A->p, m.column_pointers().data(), sizeof(int) * (n + 1));
    std::memcpy(A->i, m.row_indices().data(), sizeof(int) * nz);
    std::memcpy(A->x, m.values().data(), sizeof(double) * nz);
    L = cholmod_analyze(A, &c);
    cholmod_factorize(A, L, &c);
  }
  ~Cholmod() {
    cholmod_free_factor(&L, &c);
    cholmod_free_sparse(&A, &c);
    cholmod_finish(&c);
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) {
    cholmod_dense bd{static_cast<size_t>(b.size()), 1, static_cast<size_t>(b.size()),
                     static_cast<size_t>(b.size()), const_cast<double*>(b.data()), nullptr,
                     CHOLMOD_REAL, CHOLMOD_DOUBLE};
    cholmod_dense* x = cholmod_solve(CHOLMOD_A, L, &bd, &c);
    Eigen::VectorXd out = Eigen::Map<Eigen::VectorXd>(static_cast<double*>(x->x), b.size());
    cholmod_free_dense(&x, &c);
    return out;
  }
};

TEST(FloatFactor, SolvesLikeTheDoubleFactorToSinglePrecision) {
  const lfdem::test::Chain chain;
  const auto m = chain.at(0.3);
  Cholmod chol(m, CHOLMOD_SUPERNODAL);
  ASSERT_TRUE(chol.L->is_super);
  lfdem::detail::FloatFactor f;
  ASSERT_TRUE(f.load_structure(*chol.L));
  f.load_values(*chol.L);
  ASSERT_TRUE(f.ready());

  const int n = m.dimension();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd B(n, 2);
  for (Eigen::Index k = 0; k < B.size(); ++k) B.data()[k] = u(rng);
  Eigen::MatrixXd X2(n, 2), X1(n, 2);
  const double* b2[2] = {B.col(0).data(), B.col(1).data()};
  double* x2[2] = {X2.col(0).data(), X2.col(1).data()};
  f.solve(2, b2, x2);
  for (int q = 0; q < 2; ++q) {
    const double* b1[1] = {B.col(q).data()};
    double* x1[1] = {X1.col(q).data()};
    f.solve(1, b1, x1);
  }
  for (int q = 0; q < 2; ++q) {
    const Eigen::VectorXd ref = chol.solve(B.col(q));
    const double err = (X2.col(q) - ref).norm() / ref.norm();
    EXPECT_LT(err, 1e-5) << "column " << q;
    EXPECT_LT((X1.col(q) - X2.col(q)).norm(), 1e-14 * ref.norm()) << "column " << q;
  }
}

TEST(FloatFactor, TakingTheValuesDropsTheDoublePagesAndChangesNothing) {
  // A factor of about 5 MB: it holds at least one whole 2 MiB extent of address space.
  const lfdem::test::Chain chain(600, {1, 2, 7, 30});
  const auto m = chain.at(0.3);
  Cholmod chol(m, CHOLMOD_SUPERNODAL);
  const size_t entries = static_cast<const int*>(chol.L->px)[chol.L->nsuper];
  double* x = static_cast<double*>(chol.L->x);
  const std::vector<double> before(x, x + entries);
  const size_t huge = lfdem::kHugePage / sizeof(double);
  const size_t first = (huge - reinterpret_cast<std::uintptr_t>(x) / sizeof(double) % huge) % huge;
  ASSERT_GE(entries, first + huge) << "the factor must span a whole huge-page extent for this test";

  lfdem::detail::FloatFactor kept, taken;
  ASSERT_TRUE(kept.load_structure(*chol.L));
  ASSERT_TRUE(taken.load_structure(*chol.L));
  kept.load_values(*chol.L);
  taken.take_values(*chol.L);
  ASSERT_TRUE(taken.ready());

  // The first whole extent inside L.x now reads as zeros (the factor's values were not all zero
  // there); what comes before it was not given back, so no huge page was split.
  size_t zeros = 0, nonzero_before = 0;
  for (size_t k = first; k < first + huge; ++k) {
    zeros += x[k] == 0.0;
    nonzero_before += before[k] != 0.0;
  }
  EXPECT_GT(nonzero_before, 0u);
  EXPECT_EQ(zeros, huge);
  size_t kept_head = 0;
  for (size_t k = 0; k < first; ++k) kept_head += x[k] == before[k];
  EXPECT_EQ(kept_head, first);

  const int n = m.dimension();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd B(n, 2), Xk(n, 2), Xt(n, 2);
  for (Eigen::Index k = 0; k < B.size(); ++k) B.data()[k] = u(rng);
  const double* b[2] = {B.col(0).data(), B.col(1).data()};
  double* xk[2] = {Xk.col(0).data(), Xk.col(1).data()};
  double* xt[2] = {Xt.col(0).data(), Xt.col(1).data()};
  kept.solve(2, b, xk);
  taken.solve(2, b, xt);
  EXPECT_EQ((Xk - Xt).cwiseAbs().maxCoeff(), 0.0);

  // Refactorising into the dropped pages gives the factor bit for bit.
  ASSERT_TRUE(cholmod_factorize(chol.A, chol.L, &chol.c));
  x = static_cast<double*>(chol.L->x);
  size_t differ = 0;
  for (size_t k = 0; k < entries; ++k) differ += x[k] != before[k];
  EXPECT_EQ(differ, 0u);
  taken.release_values();
  EXPECT_FALSE(taken.ready());
}

// drop_huge_extents gives back exactly the whole 2 MiB extents inside the range it is given
// (they read as zeros after), nothing around them, and says where it stopped.
TEST(FloatFactor, DropHugeExtentsGivesBackWholeExtentsOnly) {
  const size_t huge = lfdem::kHugePage;
  char* p = static_cast<char*>(std::aligned_alloc(huge, 4 * huge));
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, 4 * huge);
  EXPECT_EQ(lfdem::drop_huge_extents(p + 100, huge), p + 100);  // no whole extent inside
  char* end = lfdem::drop_huge_extents(p + 100, 2 * huge + huge / 2);
  EXPECT_EQ(end, p + 2 * huge);  // [huge, 2 huge) is the one whole extent
  size_t ones_before = 0, zeros = 0, ones_after = 0;
  for (size_t k = 0; k < huge; ++k) ones_before += p[k] == 1;
  for (size_t k = huge; k < 2 * huge; ++k) zeros += p[k] == 0;
  for (size_t k = 2 * huge; k < 4 * huge; ++k) ones_after += p[k] == 1;
  EXPECT_EQ(ones_before, huge);
  EXPECT_EQ(zeros, huge);
  EXPECT_EQ(ones_after, 2 * huge);
  std::free(p);
}

// The symbolic analysis alone, as the solver has it before its first factorisation.
struct Symbolic {
  cholmod_common c;
  cholmod_sparse A;
  cholmod_factor* L = nullptr;
  explicit Symbolic(const lfdem::detail::SymBlockMatrix& m) : A{} {
    cholmod_start(&c);
    c.print = 0;
    c.supernodal = CHOLMOD_SUPERNODAL;
    A.nrow = A.ncol = m.dimension();
    A.nzmax = m.row_indices().size();
    A.p = const_cast<int*>(m.column_pointers().data());
    A.i = const_cast<int*>(m.row_indices().data());
    A.x = const_cast<double*>(m.values().data());
    A.stype = -1;
    A.itype = CHOLMOD_INT;
    A.xtype = CHOLMOD_REAL;
    A.dtype = CHOLMOD_DOUBLE;
    A.sorted = A.packed = 1;
    L = cholmod_analyze(&A, &c);
  }
  ~Symbolic() {
    cholmod_free_factor(&L, &c);
    cholmod_finish(&c);
  }
};

Eigen::MatrixXd random_columns(int n, int k, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd B(n, k);
  for (Eigen::Index e = 0; e < B.size(); ++e) B.data()[e] = u(rng);
  return B;
}

// factorize() on the analysis alone gives the factor CHOLMOD computes in double, to single
// precision: solves with it agree with CHOLMOD's double solves to about 1e-6 (a slip in the
// scatter of A or of an update, or in the order of the supernodes, is off by O(1)), and the
// same matrix factorised twice gives the same values bit for bit. A factor spanning many
// supernodes with wide updates (offsets up to 30), and a band one.
TEST(FloatFactor, FactorisesInSinglePrecisionWhatCholmodFactorisesInDouble) {
  for (const auto& offsets : {std::vector<int>{1, 2, 7}, std::vector<int>{1, 2, 7, 30}}) {
    const lfdem::test::Chain chain(600, offsets);
    const auto m = chain.at(0.3);
    Cholmod chol(m, CHOLMOD_SUPERNODAL);
    Symbolic sym(m);
    ASSERT_TRUE(sym.L->is_super);
    ASSERT_EQ(sym.L->xtype, CHOLMOD_PATTERN);
    lfdem::detail::FloatFactor f;
    ASSERT_TRUE(f.load_structure(*sym.L));
    ASSERT_TRUE(f.factorize(sym.A));
    ASSERT_TRUE(f.ready());
    const int n = m.dimension();
    const Eigen::MatrixXd B = random_columns(n, 2, 7);
    Eigen::MatrixXd X(n, 2), again(n, 2);
    const double* b[2] = {B.col(0).data(), B.col(1).data()};
    double* x[2] = {X.col(0).data(), X.col(1).data()};
    f.solve(2, b, x);
    for (int q = 0; q < 2; ++q) {
      const Eigen::VectorXd ref = chol.solve(B.col(q));
      EXPECT_LT((X.col(q) - ref).norm() / ref.norm(), 1e-5) << "offsets " << offsets.size() << ", column " << q;
    }
    ASSERT_TRUE(f.factorize(sym.A));
    double* y[2] = {again.col(0).data(), again.col(1).data()};
    f.solve(2, b, y);
    EXPECT_EQ((X - again).cwiseAbs().maxCoeff(), 0.0);
    // The bins factorised concurrently by a team of 2 or 3: the same factor.
    ASSERT_FALSE(f.bin(0).empty() || f.bin(1).empty()) << "the schedule has no two bins to share";
    for (int threads : {2, 3}) {
      lfdem::detail::ThreadTeam team(threads);
      ASSERT_TRUE(f.factorize(sym.A, &team));
      again.setZero();
      f.solve(2, b, y);
      EXPECT_EQ((X - again).cwiseAbs().maxCoeff(), 0.0) << threads << " threads";
    }
  }
}

// Particles on a 10 x 10 x 10 periodic lattice coupled to their six neighbours (the graph of a
// dense suspension's resistance matrix, roughly): nested dissection puts a separator of some
// hundred particles at the root, a top supernode that the factorisation takes in two parts
// (factor_wide_supernode) and in panels. The factor agrees with CHOLMOD's to single precision
// and is the same with a team of 2 as without.
// A periodic side^3 lattice of particles, random pair blocks, diagonally dominant: a wide root
// separator (600 columns at side 10) over two bins of subtrees.
lfdem::detail::SymBlockMatrix lattice_matrix(int side, std::uint64_t seed) {
  using Mat6 = lfdem::detail::SymBlockMatrix::Mat6;
  const int n = side * side * side;
  const std::vector<std::pair<int, int>> pairs = lfdem::test::lattice_pairs(side);
  lfdem::detail::SymBlockMatrix m;
  m.set_pattern(n, pairs);
  m.set_zero();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> row_sum(n, 0);
  for (size_t p = 0; p < pairs.size(); ++p) {
    Mat6 b;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) b(r, c) = u(rng);
    m.add_pair_block(static_cast<int>(p), b);
    row_sum[pairs[p].first] += b.cwiseAbs().sum();
    row_sum[pairs[p].second] += b.cwiseAbs().sum();
  }
  for (int i = 0; i < n; ++i) m.add_diagonal(i, (0.05 + row_sum[i]) * Mat6::Identity());
  return m;
}

TEST(FloatFactor, AWideRootSupernodeIsFactorisedInTwoPartsAlike) {
  const lfdem::detail::SymBlockMatrix m = lattice_matrix(10, 13);
  Cholmod chol(m, CHOLMOD_SUPERNODAL);
  Symbolic sym(m);
  lfdem::detail::FloatFactor f;
  ASSERT_TRUE(f.load_structure(*sym.L));
  ASSERT_GE(f.wide_top_supernodes(), 1) << "no top supernode is wide enough to be split";
  ASSERT_TRUE(f.factorize(sym.A));
  const Eigen::MatrixXd B = random_columns(m.dimension(), 2, 17);
  Eigen::MatrixXd X(m.dimension(), 2), Y(m.dimension(), 2);
  const double* b[2] = {B.col(0).data(), B.col(1).data()};
  double* x[2] = {X.col(0).data(), X.col(1).data()};
  double* y[2] = {Y.col(0).data(), Y.col(1).data()};
  f.solve(2, b, x);
  for (int q = 0; q < 2; ++q) {
    const Eigen::VectorXd ref = chol.solve(B.col(q));
    EXPECT_LT((X.col(q) - ref).norm() / ref.norm(), 1e-6) << "column " << q;  // 8e-8 measured
  }
  lfdem::detail::ThreadTeam team(2);
  ASSERT_TRUE(f.factorize(sym.A, &team));
  f.solve(2, b, y);
  EXPECT_EQ((X - Y).cwiseAbs().maxCoeff(), 0.0);
}

// binary16 rounding of v (|v| < 2^15), to nearest with ties to even, subnormal below 2^-14: the
// rule FloatFactor::compress() applies to each value divided by its column's scale.
double to_binary16(double v) {
  if (std::fabs(v) < std::ldexp(1.0, -14)) return std::nearbyint(std::ldexp(v, 24)) * std::ldexp(1.0, -24);
  int e = 0;
  std::frexp(v, &e);  // |v| in [2^(e-1), 2^e): 11 significant bits
  return std::nearbyint(std::ldexp(v, 11 - e)) * std::ldexp(1.0, e - 11);
}

TEST(FloatFactor, CompressedPassesApplyTheHalfPrecisionFactor) {
  // compress() keeps each value as binary16 times a power of two per column of L, the one that
  // puts the column's largest magnitude in [2^14, 2^15). Its passes must apply exactly that
  // factor: the same solves, to double rounding, as the single-precision passes over a factor
  // rounded so in the test; for any team (the wide root's shared rows, columns and chunks);
  // and a preconditioner still (about 1e-3 from the exact solve, single precision 1e-7).
  const lfdem::detail::SymBlockMatrix m = lattice_matrix(10, 29);
  Cholmod chol(m, CHOLMOD_SUPERNODAL);
  lfdem::detail::FloatFactor half, rounded;
  ASSERT_TRUE(half.load_structure(*chol.L));
  ASSERT_TRUE(rounded.load_structure(*chol.L));
  half.load_values(*chol.L);
  if (!half.compress()) {
    if (std::getenv("CI")) FAIL() << "compress() refused: this CPU lacks AVX2, FMA or F16C";
    GTEST_SKIP() << "this CPU lacks AVX2, FMA or F16C: no half-precision passes";
  }
  EXPECT_TRUE(half.compressed());
  EXPECT_FALSE(half.compress());  // once
  EXPECT_FALSE(rounded.compress(std::size_t(1) << 40));  // below min_bytes: left as it is
  // The same rounding in the test, on a copy of CHOLMOD's factor.
  const cholmod_factor& L = *chol.L;
  std::vector<double> x(static_cast<const double*>(L.x), static_cast<const double*>(L.x) + static_cast<const int*>(L.px)[L.nsuper]);
  const int* super = static_cast<const int*>(L.super);
  const int* pi = static_cast<const int*>(L.pi);
  const int* px = static_cast<const int*>(L.px);
  long changed = 0;
  for (size_t sn = 0; sn < L.nsuper; ++sn) {
    const int ncol = super[sn + 1] - super[sn], nrow = pi[sn + 1] - pi[sn];
    for (int c = 0; c < ncol; ++c) {
      double* col = x.data() + px[sn] + static_cast<long>(c) * nrow;
      float largest = 0;
      for (int r = 0; r < nrow; ++r) largest = std::max(largest, std::fabs(static_cast<float>(col[r])));
      int e = 0;
      std::frexp(largest, &e);
      const double scale = std::ldexp(1.0, e - 15);
      for (int r = 0; r < nrow; ++r) {
        const double v = static_cast<float>(col[r]);
        col[r] = to_binary16(v / scale) * scale;
        changed += col[r] != v;
      }
    }
  }
  ASSERT_GT(changed, 0);
  cholmod_factor copy = L;
  copy.x = x.data();
  rounded.load_values(copy);
  const Eigen::MatrixXd B = random_columns(m.dimension(), 2, 31);
  Eigen::MatrixXd X(m.dimension(), 2), R(m.dimension(), 2), Y(m.dimension(), 2), X1(m.dimension(), 1);
  const double* b[2] = {B.col(0).data(), B.col(1).data()};
  double* xp[2] = {X.col(0).data(), X.col(1).data()};
  double* rp[2] = {R.col(0).data(), R.col(1).data()};
  double* yp[2] = {Y.col(0).data(), Y.col(1).data()};
  double* x1[1] = {X1.data()};
  // Both kernel sets (AVX2 lanes, and AVX-512 lanes where the CPU has them) apply that factor.
  std::vector<bool> sets = {false};
  if (lfdem::detail::FloatFactor::wide_half_kernels_supported()) sets.push_back(true);
  else std::printf("this CPU has no AVX-512: only the AVX2 half-precision passes are checked\n");
  for (bool wide : sets) {
    SCOPED_TRACE(wide ? "AVX-512 lanes" : "AVX2 lanes");
    half.set_wide_half_kernels(wide);
    ASSERT_EQ(half.wide_half_kernels(), wide);
    half.solve(2, b, xp);
    rounded.solve(2, b, rp);
    for (int q = 0; q < 2; ++q) {
      EXPECT_LT((X.col(q) - R.col(q)).norm(), 1e-12 * R.col(q).norm()) << "column " << q;
      const Eigen::VectorXd ref = chol.solve(B.col(q));
      const double err = (X.col(q) - ref).norm() / ref.norm();
      EXPECT_LT(err, 1e-2) << "column " << q;
      EXPECT_GT(err, 1e-6) << "column " << q << ": as close as single precision, not half";
    }
    half.solve(1, b, x1);
    EXPECT_EQ((X1.col(0) - X.col(0)).cwiseAbs().maxCoeff(), 0.0);  // one column as in two
    for (int threads : {2, 3}) {
      lfdem::detail::ThreadTeam team(threads);
      half.solve(2, b, yp, &team);
      EXPECT_EQ((X - Y).cwiseAbs().maxCoeff(), 0.0) << threads << " threads";
      // Compressed by the team (two halves of the supernodes at once): the same values.
      lfdem::detail::FloatFactor shared;
      ASSERT_TRUE(shared.load_structure(*chol.L));
      shared.load_values(*chol.L);
      ASSERT_TRUE(shared.compress(0, &team));
      shared.set_wide_half_kernels(wide);
      shared.solve(2, b, yp);
      EXPECT_EQ((X - Y).cwiseAbs().maxCoeff(), 0.0) << "compressed by " << threads << " threads";
    }
  }
  // A new factorisation replaces the half-precision copy.
  Symbolic sym(m);
  lfdem::detail::FloatFactor f;
  ASSERT_TRUE(f.load_structure(*sym.L));
  ASSERT_TRUE(f.factorize(sym.A));
  ASSERT_TRUE(f.compress());
  ASSERT_TRUE(f.factorize(sym.A));
  EXPECT_FALSE(f.compressed());
}

// A matrix positive definite in double but singular in single precision: particles 0 and 1
// form a block of their own, [(1 + 1e-9) I, -I; -I, (1 + 1e-9) I] (eigenvalues 1e-9 and 2), whose
// diagonal rounds to 1 in single precision, so that a pivot is exactly 0 there. factorize()
// says so instead of returning a factor, and the solver behind it counts the failure,
// factorises with CHOLMOD in double and solves directly.
TEST(FloatFactor, APivotLostInSinglePrecisionFallsBackToTheDoubleFactor) {
  const lfdem::test::Chain chain(120, {1, 2, 7});
  using Mat6 = lfdem::detail::SymBlockMatrix::Mat6;
  lfdem::detail::SymBlockMatrix m;
  m.set_pattern(chain.particles, chain.pairs);
  m.set_zero();
  std::vector<double> row_sum(chain.particles, 0);
  for (size_t k = 0; k < chain.pairs.size(); ++k) {
    const auto [i, j] = chain.pairs[k];
    if (i < 2) {  // particles 0 and 1 are coupled to each other only
      if (j == 1) m.add_pair_block(static_cast<int>(k), -Mat6::Identity());
      continue;
    }
    m.add_pair_block(static_cast<int>(k), chain.blocks[k]);
    row_sum[i] += chain.blocks[k].cwiseAbs().sum();
    row_sum[j] += chain.blocks[k].cwiseAbs().sum();
  }
  for (int i = 0; i < chain.particles; ++i)
    m.add_diagonal(i, (i < 2 ? 1 + 1e-9 : 1 + row_sum[i]) * Mat6::Identity());
  Symbolic sym(m);
  lfdem::detail::FloatFactor f;
  ASSERT_TRUE(f.load_structure(*sym.L));
  EXPECT_FALSE(f.factorize(sym.A));
  EXPECT_FALSE(f.ready());

  auto solver = lfdem::detail::make_cholmod_solver();
  std::string err;
  ASSERT_TRUE(solver->factor(m, true, &err)) << err;
  const Eigen::MatrixXd B = random_columns(m.dimension(), 2, 9);
  Eigen::MatrixXd X;
  ASSERT_TRUE(solver->solve(B, X, &err)) << err;
  EXPECT_EQ(solver->counters().float_pivot_failures, 1);
  EXPECT_EQ(solver->counters().cg_iterations, 0);  // the direct solve with the double factor
  const Eigen::MatrixXd A = m.to_dense();
  for (int q = 0; q < 2; ++q)
    EXPECT_LT((B.col(q) - A * X.col(q)).norm(), 1e-6 * B.col(q).norm()) << "column " << q;
}

TEST(FloatFactor, RefusesASimplicialFactor) {
  const lfdem::test::Chain chain;
  Cholmod chol(chain.at(0.0), CHOLMOD_SIMPLICIAL);
  lfdem::detail::FloatFactor f;
  EXPECT_FALSE(f.load_structure(*chol.L));
  EXPECT_FALSE(f.ready());
}

}  // namespace
