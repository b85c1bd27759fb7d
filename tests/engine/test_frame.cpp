// The snapshot frame read through the engine's face: positions equal to the exported state's
// to the last bit, and pair forces that balance the drag on every particle, which is the
// force balance the engine solved.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../bidisperse.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"

namespace {

lfdem::RunConfig frictional_run(double strain) {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, 20.0};
  cfg.model.kn = 4000;
  cfg.model.kt = 2000;
  cfg.target_strain = strain;
  cfg.output.every_strain = 0.02;
  return cfg;
}

lfdem::Configuration dense_configuration() {
  return lfdem::test::bidisperse(80, 0.56, 1.4, 4);
}

// Net force of the pairs and the drag on each particle, and the largest pair force seen.
double worst_imbalance(const lfdem::Frame& f, double drag_coefficient, double* scale) {
  const std::size_t N = f.particles();
  std::vector<double> net(3 * N, 0.0);
  *scale = 0;
  for (std::size_t k = 0; k < f.pairs(); ++k) {
    const double* n = &f.normal[3 * k];
    double F[3];
    for (int c = 0; c < 3; ++c) {
      F[c] = (f.lubrication_normal[k] + f.contact_normal[k] + f.repulsion_normal[k]) * n[c] +
             f.lubrication_tangential[3 * k + c] + f.contact_tangential[3 * k + c];
      net[3 * f.pair_i[k] + c] += F[c];
      net[3 * f.pair_j[k] + c] -= F[c];
      *scale = std::max(*scale, std::fabs(F[c]));
    }
  }
  double worst = 0;
  for (std::size_t i = 0; i < N; ++i) {
    // Stokes drag on the non-affine velocity, in the frame's force unit (6 pi internal).
    const double u[3] = {f.velocity[3 * i] - f.shear_rate * f.position[3 * i + 2], f.velocity[3 * i + 1],
                         f.velocity[3 * i + 2]};
    for (int c = 0; c < 3; ++c) {
      const double drag = 6 * M_PI * drag_coefficient * f.radius[i] * u[c];
      worst = std::max(worst, std::fabs(net[3 * i + c] - drag));
    }
  }
  return worst;
}

TEST(Frame, EmptyBeforeTheFirstRow) {
  auto sim_owned = lfdem::Simulation::create(frictional_run(0.04), dense_configuration()).value();
  lfdem::Simulation& sim = *sim_owned;
  EXPECT_EQ(sim.frame().particles(), 0u);
}

TEST(Frame, PositionsAreTheExportedStatesToTheLastBit) {
  auto sim_owned = lfdem::Simulation::create(frictional_run(0.04), dense_configuration()).value();
  lfdem::Simulation& sim = *sim_owned;
  lfdem::Sample s;
  ASSERT_TRUE(sim.advance(s).ok());
  const lfdem::Frame f = sim.frame();
  const lfdem::EngineState st = sim.export_state();
  ASSERT_EQ(f.position.size(), st.positions.size());
  for (std::size_t k = 0; k < f.position.size(); ++k) ASSERT_EQ(f.position[k], st.positions[k]) << k;
  EXPECT_EQ(f.strain, s.strain);
  EXPECT_EQ(f.shear_rate, s.shear_rate);
  EXPECT_EQ(f.particles(), 80u);
  EXPECT_EQ(f.normal.size(), 3 * f.pairs());
  for (const auto& field : lfdem::frame_pair_fields())
    EXPECT_EQ((f.*field.member).size(), field.width * f.pairs()) << field.name;
  for (const auto& field : lfdem::frame_particle_fields())
    EXPECT_EQ((f.*field.member).size(), field.width * f.particles()) << field.name;
}

TEST(Frame, PairForcesBalanceTheDragOnEveryParticle) {
  const lfdem::RunConfig cfg = frictional_run(0.1);
  auto sim_owned = lfdem::Simulation::create(cfg, dense_configuration()).value();
  lfdem::Simulation& sim = *sim_owned;
  lfdem::Sample s;
  int frames_with_contacts = 0;
  while (!sim.finished()) {
    ASSERT_TRUE(sim.advance(s).ok());
    const lfdem::Frame f = sim.frame();
    double scale = 0;
    const double worst = worst_imbalance(f, cfg.model.drag, &scale);
    ASSERT_GT(scale, 0);
    // The solver's acceptance is a relative residual of 1e-10 on the whole right-hand side.
    EXPECT_LT(worst, 1e-7 * scale) << "strain " << f.strain;
    int contacts = 0, lubricated = 0;
    for (std::size_t k = 0; k < f.pairs(); ++k) {
      contacts += f.contact_state[k] != 0;
      lubricated += f.lubrication_normal[k] != 0;
      if (f.contact_state[k] == 0) EXPECT_EQ(f.contact_normal[k], 0);
      else EXPECT_EQ(f.lubrication_normal[k], 0);
    }
    EXPECT_GT(lubricated, 0);
    frames_with_contacts += contacts > 0;
  }
  EXPECT_GT(frames_with_contacts, 0) << "the case must exercise contact forces";
}

// The balance above is as good as the solve behind it: with a fresh factorisation before every
// solve (no CG on a lagged factor, so the engine's residual is round-off) the frame's forces
// balance to round-off too, far inside the 1e-10 acceptance of the lagged solves. Forces the
// frame recomputed in some other way (another drag, a stale velocity) would not.
TEST(Frame, DirectSolvesBalanceToRoundOff) {
  double worst_relative[2] = {0, 0};  // lagged (default), direct
  for (int direct = 0; direct < 2; ++direct) {
    lfdem::RunConfig cfg = frictional_run(0.06);
    cfg.solver.lagged_factor = direct == 0;
    auto sim_owned = lfdem::Simulation::create(cfg, dense_configuration()).value();
    lfdem::Simulation& sim = *sim_owned;
    lfdem::Sample s;
    while (!sim.finished()) {
      ASSERT_TRUE(sim.advance(s).ok());
      double scale = 0;
      const double worst = worst_imbalance(sim.frame(), cfg.model.drag, &scale);
      ASSERT_GT(scale, 0);
      worst_relative[direct] = std::max(worst_relative[direct], worst / scale);
    }
  }
  std::printf("[figure] worst |net pair force - drag| / max pair force: lagged %.3g, direct %.3g\n",
              worst_relative[0], worst_relative[1]);
  EXPECT_LT(worst_relative[1], 1e-11);
  EXPECT_LT(worst_relative[0], 1e-7);
}

TEST(Frame, BreakingTheBalanceIsSeen) {
  // The check above can fail: dropping one source leaves an imbalance far above tolerance.
  const lfdem::RunConfig cfg = frictional_run(0.02);
  auto sim_owned = lfdem::Simulation::create(cfg, dense_configuration()).value();
  lfdem::Simulation& sim = *sim_owned;
  lfdem::Sample s;
  ASSERT_TRUE(sim.advance(s).ok());
  lfdem::Frame f = sim.frame();
  for (double& v : f.repulsion_normal) v = 0;
  double scale = 0;
  EXPECT_GT(worst_imbalance(f, cfg.model.drag, &scale), 1e-4 * scale);
}

}  // namespace
