// The CHOLMOD solver's lagged factorisation and the matrix pattern skin: a reused factor
// still solves to the documented residual, the refactor bounds act, and a skin keeps the
// pattern (explicit zeros) without changing the matrix.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "../bidisperse.hpp"
#include "assembled.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"
#include "solver.hpp"
#include "thread_team.hpp"

namespace {

using lfdem::detail::SymBlockMatrix;

lfdem::RunConfig stress_run(double stress) {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, stress};
  cfg.model.kn = 2000;
  cfg.model.kt = 1000;
  cfg.target_strain = 0.02;
  cfg.output.every_strain = 0.02;
  return cfg;
}

// stress_run(1) with the given pattern skin.
lfdem::RunConfig skinned(double skin) {
  lfdem::RunConfig cfg = stress_run(1);
  cfg.solver.pattern_skin = skin;
  return cfg;
}

double relative_residual(const SymBlockMatrix& m, const Eigen::MatrixXd& B, const Eigen::MatrixXd& X) {
  const Eigen::MatrixXd A = m.to_dense();
  double worst = 0;
  for (Eigen::Index c = 0; c < B.cols(); ++c)
    worst = std::max(worst, (B.col(c) - A * X.col(c)).norm() / B.col(c).norm());
  return worst;
}

// A second matrix on the same pattern: every diagonal entry scaled up by 1 + s (still SPD).
SymBlockMatrix perturbed(const SymBlockMatrix& m, double s) {
  SymBlockMatrix p = m;
  for (int k = 0; k < m.dimension(); ++k) p.add_diagonal_entry(k, s * m.values()[m.column_pointers()[k]]);
  return p;
}

TEST(Solver, MultiplyMatchesTheDenseProduct) {
  const lfdem::test::Assembled sys(stress_run(1), lfdem::test::bidisperse(60, 0.55, 1.4, 3));
  const SymBlockMatrix& m = sys.matrix();
  for (int k = 1; k <= 5; ++k) {
    const Eigen::MatrixXd x = Eigen::MatrixXd::Random(m.dimension(), k);
    Eigen::MatrixXd y(m.dimension(), k);
    m.multiply(x.data(), y.data(), k);
    const Eigen::MatrixXd ref = m.to_dense() * x;
    EXPECT_LT((y - ref).norm(), 1e-13 * ref.norm()) << k << " columns";
  }
}

// CG's split product, with the pair blocks and with the assembly's pair terms, in each kernel
// the CPU has (portable, AVX2, AVX-512; the terms' kernel is AVX-512's, the others read the
// blocks made from the terms): each is the dense
// product of the stored blocks to rounding, for 1-4 columns, and the same with a team of any size. Every third pair is
// held in contact (dashpot blocks), and the pattern has the skin's zero blocks, which the terms
// skip.
TEST(Solver, SplitProductMatchesTheDenseProductInEitherKernel) {
  lfdem::test::Assembled sys(stress_run(1), lfdem::test::bidisperse(60, 0.55, 1.4, 3));
  for (size_t k = 0; k < sys.state.pairs.size(); k += 3) sys.state.pairs[k].contact = lfdem::detail::kStatic;
  sys.assembly.assemble(sys.state.particles, sys.state.pairs);
  ASSERT_TRUE(sys.matrix().has_pair_terms());
  ASSERT_GT(sys.matrix().row_indices().size(), 36 * sys.assembly.resisting_pairs().size() + 21 * 60)
      << "the pattern should hold skin blocks";
  const Eigen::MatrixXd dense = sys.matrix().to_dense();
  const int widest = SymBlockMatrix::widest_vector_product();
  if (widest < 2) std::printf("this CPU lacks AVX-512 (kernels up to %d checked)\n", widest);
  for (const bool terms : {true, false})
  for (int vector = 0; vector <= widest; ++vector) {
    SymBlockMatrix m = sys.matrix();
    if (!terms) m.drop_pair_terms();
    m.set_vector_product(vector);
    ASSERT_EQ(m.vector_product(), vector);
    for (int k = 1; k <= 4; ++k) {
      const Eigen::MatrixXd x = Eigen::MatrixXd::Random(m.dimension(), k);
      const Eigen::MatrixXd ref = dense * x;
      std::vector<double> work;
      Eigen::MatrixXd y(m.dimension(), k);
      m.multiply(x.data(), y.data(), k, nullptr, work);
      EXPECT_LT((y - ref).norm(), 1e-13 * ref.norm()) << k << " columns, vector lanes " << vector << ", terms " << terms;
      for (int size : {2, 3}) {
        lfdem::detail::ThreadTeam team(size);
        Eigen::MatrixXd yt(m.dimension(), k);
        m.multiply(x.data(), yt.data(), k, &team, work);
        EXPECT_TRUE(yt == y) << k << " columns, team " << size << ", vector lanes " << vector << ", terms " << terms;
      }
    }
  }
}

// Whatever the environment or an earlier caller set, making a solver leaves OpenBLAS at one
// thread (skipped where the process's BLAS is not OpenBLAS, or has no threads).
TEST(Solver, MakingASolverPinsOpenBlasToOneThread) {
  using Get = int (*)();
  using Set = void (*)(int);
  const auto get = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  const auto set = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (!get || !set) GTEST_SKIP() << "the BLAS of this process is not OpenBLAS";
  set(2);
  if (get() != 2) GTEST_SKIP() << "this OpenBLAS runs one thread only";
  const auto solver = lfdem::detail::make_cholmod_solver();
  EXPECT_EQ(get(), 1);
}

TEST(Solver, LaggedFactorSolvesTheNewMatrixToTheResidualBound) {
  const lfdem::test::Assembled sys(stress_run(1), lfdem::test::bidisperse(60, 0.55, 1.4, 3));
  const SymBlockMatrix& m0 = sys.matrix();
  const SymBlockMatrix m1 = perturbed(m0, 0.05);
  auto chol = lfdem::detail::make_cholmod_solver();
  std::string err;
  ASSERT_TRUE(chol->factor(m0, true, &err)) << err;
  ASSERT_TRUE(chol->factor(m1, false, &err)) << err;
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(m1.dimension(), 2);
  Eigen::MatrixXd X;
  ASSERT_TRUE(chol->solve(B, X, &err)) << err;
  EXPECT_EQ(chol->counters().factorisations, 1);  // m1 was not factorised
  EXPECT_GT(chol->counters().cg_iterations, 0);
  EXPECT_LE(relative_residual(m1, B, X), 1e-10);
  // The old factor alone would be far off: the iterations did the work.
  auto fresh = lfdem::detail::make_cholmod_solver();
  ASSERT_TRUE(fresh->factor(m0, true, &err));
  Eigen::MatrixXd X0;
  ASSERT_TRUE(fresh->solve(B, X0, &err));
  EXPECT_GT(relative_residual(m1, B, X0), 1e-4);
}

// A smooth sequence of matrices on one pattern, as the step loop makes: starting CG from the
// extrapolation of the last three solutions takes fewer iterations than starting from the last
// one, and every solve still meets the residual bound.
TEST(Solver, ExtrapolatedStartSavesIterationsOnASmoothSequence) {
  const lfdem::test::Assembled sys(stress_run(1), lfdem::test::bidisperse(60, 0.55, 1.4, 3));
  const SymBlockMatrix& m0 = sys.matrix();
  std::vector<SymBlockMatrix> seq;
  for (int t = 0; t < 8; ++t) seq.push_back(perturbed(m0, 0.01 * t));
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(m0.dimension(), 2);
  long iterations[2];
  for (int e = 0; e < 2; ++e) {
    lfdem::SolverParams params;
    params.extrapolate_guess = e == 1;
    params.refactor_iterations = 1000;  // keep the first factor throughout
    params.factor_speed_ratio = 0;      // (the cost rule too)
    auto chol = lfdem::detail::make_cholmod_solver(params);
    std::string err;
    for (size_t t = 0; t < seq.size(); ++t) {
      ASSERT_TRUE(chol->factor(seq[t], t == 0, &err)) << err;
      Eigen::MatrixXd X;
      ASSERT_TRUE(chol->solve(B, X, &err)) << err;
      EXPECT_LE(relative_residual(seq[t], B, X), 1e-10) << "t = " << t;
    }
    EXPECT_EQ(chol->counters().factorisations, 1);
    iterations[e] = chol->counters().cg_iterations;
  }
  EXPECT_LT(iterations[1], iterations[0]);
}

TEST(Solver, TooManyIterationsRefactorAtOnceAndExactlyWhenBound) {
  const lfdem::test::Assembled sys(stress_run(1), lfdem::test::bidisperse(60, 0.55, 1.4, 3));
  const SymBlockMatrix& m0 = sys.matrix();
  const SymBlockMatrix m1 = perturbed(m0, 0.5);
  lfdem::SolverParams p;
  p.refactor_iterations = 1;
  p.max_cg_iterations = 1;  // one iteration cannot reach 1e-10 on this change
  auto chol = lfdem::detail::make_cholmod_solver(p);
  std::string err;
  ASSERT_TRUE(chol->factor(m0, true, &err));
  ASSERT_TRUE(chol->factor(m1, false, &err));
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(m1.dimension(), 2);
  Eigen::MatrixXd X;
  ASSERT_TRUE(chol->solve(B, X, &err)) << err;
  EXPECT_EQ(chol->counters().factorisations, 2);  // gave up on CG and factorised m1
  EXPECT_LE(relative_residual(m1, B, X), 1e-10);

  // With lagging off, every factor() call factorises.
  p.lagged_factor = false;
  auto direct = lfdem::detail::make_cholmod_solver(p);
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(direct->factor(k % 2 ? m1 : m0, k == 0, &err));
  EXPECT_EQ(direct->counters().factorisations, 3);
  EXPECT_EQ(direct->counters().analyses, 1);

  // A solve above refactor_iterations makes the next factor() refactor; reset() does too.
  p = lfdem::SolverParams{};
  p.refactor_iterations = 1;
  auto lag = lfdem::detail::make_cholmod_solver(p);
  ASSERT_TRUE(lag->factor(m0, true, &err));
  ASSERT_TRUE(lag->factor(m1, false, &err));
  ASSERT_TRUE(lag->solve(B, X, &err));
  ASSERT_GT(lag->counters().cg_iterations, 1);
  EXPECT_EQ(lag->counters().factorisations, 1);
  ASSERT_TRUE(lag->factor(m1, false, &err));
  EXPECT_EQ(lag->counters().factorisations, 2);
  ASSERT_TRUE(lag->factor(m0, false, &err));
  EXPECT_EQ(lag->counters().factorisations, 2);  // lagging again
  lag->reset();
  ASSERT_TRUE(lag->factor(m0, false, &err));
  EXPECT_EQ(lag->counters().factorisations, 3);
}

TEST(Solver, PatternSkinAddsExplicitZerosOnly) {
  const lfdem::Configuration conf = lfdem::test::bidisperse(60, 0.55, 1.4, 7);
  const lfdem::test::Assembled a(skinned(0), conf), b(skinned(0.3), conf);
  const SymBlockMatrix& ma = a.matrix();
  const SymBlockMatrix& mb = b.matrix();
  EXPECT_GT(mb.row_indices().size(), ma.row_indices().size());
  EXPECT_EQ((ma.to_dense() - mb.to_dense()).norm(), 0.0);
}

TEST(Solver, PatternSkinMakesSymbolicAnalysesRarer) {
  // One output interval of 0.05 strain; without a skin every pair entering or leaving the
  // resisting set redoes the analysis.
  const lfdem::Configuration conf = lfdem::test::bidisperse(60, 0.55, 1.4, 5);
  int analyses[2];
  double eta[2];
  for (int k = 0; k < 2; ++k) {
    lfdem::RunConfig cfg = skinned(k == 0 ? 0.0 : 0.3);
    cfg.solver.lag_pattern_changes = false;  // every pattern change analyses at once
    cfg.target_strain = cfg.output.every_strain = 0.05;
    auto sim_owned = lfdem::Simulation::create(cfg, conf).value();
    lfdem::Simulation& sim = *sim_owned;
    lfdem::Sample s;
    ASSERT_TRUE(sim.advance(s).ok());
    ASSERT_GT(s.steps, 10);
    analyses[k] = static_cast<int>(sim.profile().analyses);
    eta[k] = s.eta_r;
  }
  EXPECT_GT(analyses[0], 3);
  EXPECT_LT(analyses[1], analyses[0]);
  EXPECT_NEAR(eta[0], eta[1], 1e-8 * std::abs(eta[0]));
}

// A new pattern (a wider one here, with other values) while the factor lags: the old factor
// still preconditions CG on the new matrix, to the same residual bound, and the new pattern is
// analysed only when the solver next refactorises, whatever pattern_changed says then.
TEST(Solver, APatternChangeKeepsTheLaggedFactorUntilTheNextRefactorisation) {
  const lfdem::Configuration conf = lfdem::test::bidisperse(60, 0.55, 1.4, 7);
  const lfdem::test::Assembled a(skinned(0), conf), b(skinned(0.3), conf);
  const SymBlockMatrix& m0 = a.matrix();
  const SymBlockMatrix m1 = perturbed(b.matrix(), 0.05);
  ASSERT_NE(m1.row_indices().size(), m0.row_indices().size());
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(m0.dimension(), 2);
  std::string err;
  Eigen::MatrixXd X;

  auto lag = lfdem::detail::make_cholmod_solver();
  ASSERT_TRUE(lag->factor(m0, true, &err)) << err;
  ASSERT_TRUE(lag->factor(m1, true, &err)) << err;
  EXPECT_EQ(lag->counters().analyses, 1);
  EXPECT_EQ(lag->counters().factorisations, 1);
  ASSERT_TRUE(lag->solve(B, X, &err)) << err;
  EXPECT_LE(relative_residual(m1, B, X), 1e-10);
  EXPECT_GT(lag->counters().cg_iterations, 0);
  lag->reset();  // the next factor() refactorises: on m1's pattern, analysed first
  ASSERT_TRUE(lag->factor(m1, false, &err)) << err;
  EXPECT_EQ(lag->counters().analyses, 2);
  EXPECT_EQ(lag->counters().factorisations, 2);
  ASSERT_TRUE(lag->solve(B, X, &err)) << err;
  EXPECT_LE(relative_residual(m1, B, X), 1e-10);

  lfdem::SolverParams at_once;
  at_once.lag_pattern_changes = false;
  auto eager = lfdem::detail::make_cholmod_solver(at_once);
  ASSERT_TRUE(eager->factor(m0, true, &err)) << err;
  ASSERT_TRUE(eager->factor(m1, true, &err)) << err;
  EXPECT_EQ(eager->counters().analyses, 2);
  EXPECT_EQ(eager->counters().factorisations, 2);
}

}  // namespace
