// The lagged factorisation (reused Cholesky factor + CG at relative residual 1e-10) and the
// pattern skin must not change the physics: over 0.05 strain at N = 200 in the paper's system
// the run agrees with one that factorises afresh before every solve, to 1e-6.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"

namespace {

struct Trajectory {
  std::vector<lfdem::Sample> rows;
  lfdem::EngineState end;
  lfdem::EngineProfile profile;
};

Trajectory run(const lfdem::SolverParams& solver) {
  lfdem::GenerateParams g;  // phi = 0.57, delta = 3, zeta = 0.5
  g.particles = 200;
  g.seed = 3;
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, 10.0};
  cfg.model.kn = lfdem::default_kn(cfg.control);
  cfg.model.kt = cfg.model.kn / 2;
  cfg.target_strain = 0.05;
  cfg.output.every_strain = 0.01;
  cfg.solver = solver;
  auto sim_owned = lfdem::Simulation::create(cfg, lfdem::generate_bidisperse(g).value()).value();
  lfdem::Simulation& sim = *sim_owned;
  Trajectory t;
  t.rows.resize(1);
  EXPECT_TRUE(sim.sample_now(t.rows[0]).ok());
  while (!sim.finished()) {
    lfdem::Sample s;
    const lfdem::Status st = sim.advance(s);
    EXPECT_TRUE(st.ok()) << st.message();
    if (!st.ok()) break;
    t.rows.push_back(s);
  }
  t.end = sim.export_state();
  t.profile = sim.profile();
  return t;
}

TEST(LaggedSolver, TrajectoryMatchesAFreshFactorisationEverySolve) {
  lfdem::SolverParams direct;
  direct.lagged_factor = false;
  direct.pattern_skin = 0;
  const Trajectory ref = run(direct);
  const Trajectory lag = run(lfdem::SolverParams{});

  // The reference really factorised at every solve; the default really reused factors.
  EXPECT_EQ(ref.profile.factorisations, ref.profile.solves);
  EXPECT_EQ(ref.profile.cg_iterations, 0);
  EXPECT_LT(lag.profile.factorisations, ref.profile.solves / 4);
  EXPECT_LT(lag.profile.analyses, ref.profile.analyses);
  EXPECT_GT(lag.profile.cg_iterations, lag.profile.solves);
  ASSERT_GT(ref.profile.steps, 100u);
  EXPECT_EQ(lag.profile.steps, ref.profile.steps);

  ASSERT_EQ(lag.rows.size(), ref.rows.size());
  ASSERT_EQ(lag.rows.size(), 6u);
  for (size_t k = 0; k < ref.rows.size(); ++k)
    for (const auto& col : lfdem::sample_columns()) {
      const double x = lag.rows[k].*col.member, y = ref.rows[k].*col.member;
      EXPECT_LE(std::abs(x - y), 1e-6 * std::max(1.0, std::abs(y))) << col.name << " at row " << k;
    }
  // Every particle's unwrapped displacement, in a_s.
  ASSERT_EQ(lag.end.displacement.size(), ref.end.displacement.size());
  double worst = 0;
  for (size_t k = 0; k < ref.end.displacement.size(); ++k)
    worst = std::max(worst, std::abs(lag.end.displacement[k] - ref.end.displacement[k]));
  EXPECT_LE(worst, 1e-6);
  // Contact states are discrete: they must all agree.
  EXPECT_EQ(lag.end.pair_contact, ref.end.pair_contact);
}

}  // namespace
