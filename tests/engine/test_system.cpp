// Identities of the assembled system (spec §13) and the solver against a dense reference.
#include <gtest/gtest.h>

#include <cmath>

#include "../bidisperse.hpp"
#include "assembled.hpp"
#include "force_balance.hpp"
#include "integrator.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"
#include "lubrication.hpp"
#include "pair_laws.hpp"
#include "sample_fill.hpp"
#include "sim_state.hpp"
#include "solver.hpp"
#include "sym_matrix.hpp"

namespace {

lfdem::RunConfig stress_run(double stress) {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, stress};
  cfg.model.kn = 2000;
  cfg.model.kt = 1000;
  cfg.target_strain = 0.05;
  cfg.output.every_strain = 0.01;
  return cfg;
}

// The matrix stores one triangle, so to_dense() is symmetric by construction; the symmetry that
// can fail is that of the pair laws: the upper half of a diagonal block is dropped when it is
// stored, and the (j, i) block is taken as the transpose of the (i, j) one. So for every pair
// of the system, the diagonal blocks must be symmetric and the law seen from j must give the
// transposed (i, j) block and the swapped diagonal blocks.
TEST(System, ResistanceMatrixIsSymmetricPositiveDefinite) {
  const lfdem::Configuration conf = lfdem::test::bidisperse(60, 0.55, 1.4, 7);
  const lfdem::test::Assembled sys(stress_run(1), conf);
  const std::vector<lfdem::detail::Pair>& pairs = sys.state.pairs;
  ASSERT_GT(pairs.size(), 40u);
  int checked = 0;
  for (const lfdem::detail::Pair& p : pairs) {
    if (!(p.xi > 0)) continue;
    const double ai = conf.radii[p.i], aj = conf.radii[p.j];
    const lfdem::detail::GapFactors g = lfdem::detail::lubrication_gap_factors(p.xi, 1e-3);
    const lfdem::detail::PairBlocks b =
        lfdem::detail::resistance_blocks(lfdem::detail::lubrication_resistance(ai, aj, g, true), p.n);
    const lfdem::detail::PairBlocks r =
        lfdem::detail::resistance_blocks(lfdem::detail::lubrication_resistance(aj, ai, g, true), -p.n);
    const double scale = b.ii.norm() + b.jj.norm();
    EXPECT_LT((b.ii - b.ii.transpose()).norm(), 1e-12 * scale) << p.i << "-" << p.j;
    EXPECT_LT((b.jj - b.jj.transpose()).norm(), 1e-12 * scale) << p.i << "-" << p.j;
    EXPECT_LT((r.ij - b.ij.transpose()).norm(), 1e-12 * scale) << p.i << "-" << p.j;
    EXPECT_LT((r.ii - b.jj).norm(), 1e-12 * scale) << p.i << "-" << p.j;
    ++checked;
  }
  EXPECT_GT(checked, 20);
  const lfdem::detail::SymBlockMatrix& M = sys.matrix();
  const Eigen::MatrixXd R = M.to_dense();
  // The product the solver uses reads the stored triangle on its own path.
  const Eigen::VectorXd x = Eigen::VectorXd::Random(M.dimension());
  Eigen::VectorXd y(M.dimension());
  M.multiply(x.data(), y.data());
  EXPECT_LT((y - R * x).norm(), 1e-12 * (R * x).norm());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(R);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0);
}

TEST(System, CholmodSolveMatchesDenseSolve) {
  const lfdem::test::Assembled sys(stress_run(1), lfdem::test::bidisperse(60, 0.55, 1.4, 3));
  const lfdem::detail::SymBlockMatrix& R = sys.matrix();
  auto chol = lfdem::detail::make_cholmod_solver();
  auto dense = lfdem::detail::make_dense_solver();
  std::string err;
  ASSERT_TRUE(chol->factor(R, true, &err)) << err;
  ASSERT_TRUE(dense->factor(R, true, &err)) << err;
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(R.dimension(), 3);
  Eigen::MatrixXd xc, xd;
  ASSERT_TRUE(chol->solve(B, xc, &err)) << err;
  ASSERT_TRUE(dense->solve(B, xd, &err)) << err;
  EXPECT_LT((xc - xd).norm(), 1e-9 * xd.norm());
  // Refactorising the same pattern reuses the symbolic analysis.
  ASSERT_TRUE(chol->factor(R, false, &err));
  EXPECT_EQ(chol->analyses(), 1);
}

// One run wired from the parts with a given solver: the integrator steps the state to each
// output strain, the force balance solves there split by source, and the sample is filled.
class PartsRun {
 public:
  PartsRun(const lfdem::RunConfig& cfg, const lfdem::Configuration& conf,
           std::unique_ptr<lfdem::detail::SymmetricSolver> solver)
      : cfg_(cfg),
        state_(lfdem::detail::state_from_configuration(cfg, conf)),
        balance_(cfg, nullptr, std::move(solver)),
        integrator_(cfg, state_) {}
  bool finished() const { return state_.strain >= cfg_.target_strain - 1e-12; }
  lfdem::Status advance(lfdem::Sample& out) {
    if (lfdem::Status s = integrator_.advance_to_output(state_, balance_, cfg_.target_strain); !s.ok())
      return s;
    lfdem::detail::Solution sol;
    if (lfdem::Status s = balance_.solve(state_, true, sol); !s.ok()) return s;
    lfdem::detail::fill_sample(cfg_.model, state_, balance_.assembly(), sol,
                               integrator_.mean_dt(state_), out);
    integrator_.clear_mean_dt();
    return lfdem::Status();
  }

 private:
  lfdem::RunConfig cfg_;
  lfdem::detail::SimState state_;
  lfdem::detail::ForceBalance balance_;
  lfdem::detail::Integrator integrator_;
};

TEST(System, CholmodAndDenseRunsGiveTheSameTimeSeries) {
  const lfdem::Configuration conf = lfdem::test::bidisperse(30, 0.5, 1.4, 11);
  lfdem::RunConfig cfg = stress_run(2);
  cfg.target_strain = 0.02;
  PartsRun a(cfg, conf, lfdem::detail::make_cholmod_solver(cfg.solver));
  PartsRun b(cfg, conf, lfdem::detail::make_dense_solver());
  lfdem::Sample sa, sb;
  while (!a.finished()) {
    ASSERT_TRUE(a.advance(sa).ok());
    ASSERT_TRUE(b.advance(sb).ok());
    EXPECT_NEAR(sa.eta_r, sb.eta_r, 1e-8 * std::abs(sb.eta_r));
    EXPECT_NEAR(sa.N2, sb.N2, 1e-7 * std::abs(sb.eta_r));
  }
}

TEST(System, SymbolicAnalysisIsReusedWhileThePatternHolds) {
  lfdem::RunConfig cfg = stress_run(1);
  cfg.target_strain = 0.01;
  cfg.output.every_strain = 0.01;
  auto sim_owned = lfdem::Simulation::create(cfg, lfdem::test::bidisperse(60, 0.5, 1.4, 5)).value();
  lfdem::Simulation& sim = *sim_owned;
  lfdem::Sample s;
  ASSERT_TRUE(sim.advance(s).ok());
  ASSERT_GT(s.steps, 5);
  // Two solves per step plus the sample; far fewer analyses than factorisations.
  EXPECT_LT(sim.profile().analyses, s.steps);
}

TEST(System, EmptyBoxHasSolventViscosity) {
  lfdem::Configuration c;
  c.box = {40, 40, 40};
  c.positions = {{5, 5, 5}, {25, 25, 25}};
  c.radii = {1, 1};
  for (auto mode : {lfdem::ControlMode::Stress, lfdem::ControlMode::Rate}) {
    lfdem::RunConfig cfg = stress_run(3);
    cfg.control.mode = mode;
    auto sim_owned = lfdem::Simulation::create(cfg, c).value();
    lfdem::Simulation& sim = *sim_owned;
    lfdem::Sample s;
    ASSERT_TRUE(sim.sample_now(s).ok());
    EXPECT_NEAR(s.eta_r, 1.0, 1e-12);
    EXPECT_NEAR(s.N1, 0.0, 1e-12);
    EXPECT_NEAR(s.pressure, 0.0, 1e-12);
    EXPECT_NEAR(s.eta_hydro, 1.0, 1e-12);
  }
}

TEST(System, StressControlImposesTheStress) {
  auto sim_owned = lfdem::Simulation::create(stress_run(4), lfdem::test::bidisperse(60, 0.55, 1.4, 2)).value();
  lfdem::Simulation& sim = *sim_owned;
  lfdem::Sample s;
  ASSERT_TRUE(sim.sample_now(s).ok());
  EXPECT_NEAR(s.shear_stress, 4.0, 1e-9);
  EXPECT_NEAR(s.eta_r * s.shear_rate, 4.0, 1e-9);  // eta_r = (sigma/sigma0)/(rate/rate0)
  EXPECT_GT(s.eta_r, 1.0);
}

// eta_r is the sum of its parts by definition; what can go wrong is a stress put in the wrong
// part. A generated configuration has no contacts, so at strain 0 the contact and dashpot parts
// are exactly zero and the repulsion part is not; with repulsion off it is exactly zero too.
TEST(System, EtaPartsComeFromTheirSources) {
  const lfdem::Configuration conf = lfdem::test::bidisperse(60, 0.55, 1.4, 2);
  lfdem::Sample s;
  {
    auto sim_owned = lfdem::Simulation::create(stress_run(4), conf).value();
    lfdem::Simulation& sim = *sim_owned;
    ASSERT_TRUE(sim.sample_now(s).ok());
  }
  ASSERT_EQ(s.contacts_per_particle, 0.0);
  EXPECT_EQ(s.eta_contact, 0.0);
  EXPECT_EQ(s.eta_dashpot, 0.0);
  EXPECT_GT(std::abs(s.eta_repulsion), 1e-3 * s.eta_r);
  EXPECT_GT(s.eta_hydro, 1.0);
  lfdem::RunConfig cfg = stress_run(4);
  cfg.control.mode = lfdem::ControlMode::Rate;
  cfg.model.repulsion_amplitude = 0;
  auto sim_owned = lfdem::Simulation::create(cfg, conf).value();
  lfdem::Simulation& sim = *sim_owned;
  ASSERT_TRUE(sim.sample_now(s).ok());
  EXPECT_EQ(s.eta_repulsion, 0.0);
  EXPECT_EQ(s.eta_contact, 0.0);
  EXPECT_NEAR(s.eta_hydro, s.eta_r, 1e-12 * s.eta_r);
}

TEST(System, RateControlIsLinearInTheRateWithoutStaticForces) {
  // With repulsion off and no contacts, the stress is purely hydrodynamic: eta_r does not depend
  // on the imposed rate.
  const lfdem::Configuration conf = lfdem::test::bidisperse(40, 0.45, 1.4, 9);
  double eta[2];
  int k = 0;
  for (double rate : {0.5, 5.0}) {
    lfdem::RunConfig cfg = stress_run(1);
    cfg.control = {lfdem::ControlMode::Rate, rate};
    cfg.model.debye_length = 0;
    auto sim_owned = lfdem::Simulation::create(cfg, conf).value();
    lfdem::Simulation& sim = *sim_owned;
    lfdem::Sample s;
    ASSERT_TRUE(sim.sample_now(s).ok());
    EXPECT_NEAR(s.shear_rate, rate, 1e-15);
    EXPECT_NEAR(s.eta_repulsion, 0, 1e-12);
    eta[k++] = s.eta_r;
  }
  EXPECT_NEAR(eta[0], eta[1], 1e-9 * eta[1]);
}

}  // namespace
