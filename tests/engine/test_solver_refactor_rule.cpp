// The CHOLMOD solver's cost rule for refactoring (SolverParams::factor_speed_ratio) on a
// drifting sequence of matrices with one pattern, as the step loop makes: the rule's two ends
// (a factorisation deemed free is redone as soon as the solves grow dearer, one deemed dear never), a
// schedule in between that refactors some of the time, every solve at the residual bound, and
// the same schedule from the same matrices.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "chain_matrix.hpp"
#include "solver.hpp"
#include "sym_matrix.hpp"

namespace {

using lfdem::detail::SymBlockMatrix;
using lfdem::test::Chain;

double relative_residual(const SymBlockMatrix& m, const Eigen::MatrixXd& B, const Eigen::MatrixXd& X) {
  Eigen::MatrixXd AX(B.rows(), B.cols());
  m.multiply(X.data(), AX.data(), static_cast<int>(X.cols()));
  double worst = 0;
  for (Eigen::Index c = 0; c < B.cols(); ++c)
    worst = std::max(worst, (B.col(c) - AX.col(c)).norm() / B.col(c).norm());
  return worst;
}

// Runs the solver over `steps` matrices 0.02 apart, two right-hand sides each, and returns its
// counters; every solve must meet the bound.
lfdem::detail::SolverCounters run(const Chain& chain, double ratio, int steps,
                                  bool float_factorisation = true) {
  lfdem::SolverParams p;
  p.float_factorisation = float_factorisation;
  p.factor_speed_ratio = ratio;
  p.refactor_iterations = 1000;  // only the cost rule refactors
  p.max_cg_iterations = 1000;
  auto solver = lfdem::detail::make_cholmod_solver(p);
  Eigen::MatrixXd B(6 * chain.particles, 2);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Eigen::Index k = 0; k < B.size(); ++k) B.data()[k] = u(rng);
  std::vector<SymBlockMatrix> kept(1);
  std::string err;
  for (int s = 0; s < steps; ++s) {
    kept[0] = chain.at(0.02 * s);
    EXPECT_TRUE(solver->factor(kept[0], s == 0, &err)) << err;
    Eigen::MatrixXd X;
    EXPECT_TRUE(solver->solve(B, X, &err)) << err;
    EXPECT_LE(relative_residual(kept[0], B, X), 1e-10) << "ratio " << ratio << ", step " << s;
  }
  return solver->counters();
}

// Free, with CHOLMOD's double factorisation: every CG solve costs more than the direct solve
// after a factorisation, so each one is followed by a factorisation; solves alternate direct,
// CG, direct, ... With the single-precision factorisation every solve is CG, the first after a
// factorisation too, and the rule (on the mean of the last two solves) first finds the latest
// solves dearer than the mean since the factorisation after the third: 12 solves, 4
// factorisations.
TEST(SolverRefactorRule, AFreeFactorisationIsRedoneAfterEveryCGSolve) {
  const Chain chain;
  const auto d = run(chain, 1e9, 12, /*float_factorisation=*/false);
  EXPECT_EQ(d.factorisations, 6);
  EXPECT_GE(d.cg_iterations, 6);
  const auto f = run(chain, 1e9, 12);
  EXPECT_EQ(f.factorisations, 4);
  EXPECT_GE(f.cg_iterations, 12);
}

TEST(SolverRefactorRule, ADearFactorisationIsKeptAndOffMeansOff) {
  const Chain chain;
  for (double ratio : {1e-9, 0.0}) {
    const auto c = run(chain, ratio, 12);
    EXPECT_EQ(c.factorisations, 1) << "ratio " << ratio;
    EXPECT_GT(c.cg_iterations, 11) << "ratio " << ratio;
  }
}

// Between the ends the rule refactors when the iterations of the aging factor have grown past
// the mean cost per solve: the dearer a factorisation (the smaller the ratio), the fewer of them
// and the more iterations; between the ends some factorisations, fewer than the CG solves. On
// the same matrices the schedule is the same (it depends on the matrices only, which exact
// continuation relies on).
TEST(SolverRefactorRule, DearerFactorisationsAreRarerAndTheScheduleIsDeterministic) {
  const Chain chain;
  const int steps = 60;
  long last_factorisations = steps / 2, last_iterations = -1;
  bool between = false;
  for (double ratio : {1e9, 1.0, 0.1, 0.03, 0.01, 1e-9}) {
    const auto c = run(chain, ratio, steps);
    EXPECT_LE(c.factorisations, last_factorisations) << "ratio " << ratio;
    EXPECT_GE(c.cg_iterations, last_iterations) << "ratio " << ratio;
    if (c.factorisations > 1 && c.factorisations < steps / 2) between = true;
    last_factorisations = c.factorisations;
    last_iterations = c.cg_iterations;
    const auto again = run(chain, ratio, steps);
    EXPECT_EQ(again.factorisations, c.factorisations) << "ratio " << ratio;
    EXPECT_EQ(again.cg_iterations, c.cg_iterations) << "ratio " << ratio;
  }
  EXPECT_EQ(last_factorisations, 1);
  EXPECT_TRUE(between) << "no ratio gave a schedule between the ends";
}

}  // namespace
