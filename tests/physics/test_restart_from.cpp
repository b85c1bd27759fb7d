// restart_from (state.hpp): a run started from another run's final state begins with that
// state's structure (contacts, gaps, pairs, stress under the same control) but with its own
// strain, time, steps, rows and MSD at zero, and it keeps running.
#include <gtest/gtest.h>

#include <cmath>

#include "../bidisperse.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"

namespace {

lfdem::RunConfig run(double stress, double strain, std::uint64_t seed) {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, stress};
  cfg.model.kn = 4000;
  cfg.model.kt = 2000;
  cfg.target_strain = strain;
  cfg.output.every_strain = 0.01;
  cfg.seed = seed;
  return cfg;
}

lfdem::Configuration configuration() {
  return lfdem::test::bidisperse(60, 0.55, 1.4, 6);
}

bool same(double a, double b) { return std::abs(a - b) <= 1e-10 * std::max(1.0, std::abs(b)); }

TEST(RestartFrom, StartsFromTheStateWithCountersAtZero) {
  const lfdem::Configuration conf = configuration();
  auto parent_owned = lfdem::Simulation::create(run(20.0, 0.1, 4), conf).value();
  lfdem::Simulation& parent = *parent_owned;
  lfdem::Sample last;
  while (!parent.finished()) ASSERT_TRUE(parent.advance(last).ok());
  ASSERT_GT(last.contacts_per_particle, 0) << "the case must carry contacts across";
  ASSERT_GT(last.msd_y_small, 0);
  const lfdem::EngineState end = parent.export_state();

  const lfdem::EngineState start = lfdem::restart_from(end, 9);
  EXPECT_EQ(start.positions, end.positions);
  EXPECT_EQ(start.radii, end.radii);
  EXPECT_EQ(start.box, end.box);
  EXPECT_EQ(start.lees_edwards_shift, end.lees_edwards_shift);
  EXPECT_EQ(start.pair_contact, end.pair_contact);
  EXPECT_EQ(start.pair_stretch, end.pair_stretch);
  EXPECT_EQ(start.strain, 0.0);
  EXPECT_EQ(start.time, 0.0);
  EXPECT_EQ(start.steps, 0u);
  EXPECT_EQ(start.output_index, 1u);
  for (double d : start.displacement) ASSERT_EQ(d, 0.0);
  // The generator is the one a fresh run with seed 9 starts with.
  auto fresh_owned = lfdem::Simulation::create(run(20.0, 0.1, 9), conf).value();
  lfdem::Simulation& fresh = *fresh_owned;
  EXPECT_EQ(start.rng_state, fresh.export_state().rng_state);

  // Same control: the strain-0 row repeats the parent's last row's state and stress.
  auto child_owned = lfdem::Simulation::create(run(20.0, 0.05, 9), start).value();
  lfdem::Simulation& child = *child_owned;
  lfdem::Sample first;
  ASSERT_TRUE(child.sample_now(first).ok());
  EXPECT_EQ(first.strain, 0.0);
  EXPECT_EQ(first.time, 0.0);
  EXPECT_EQ(first.steps, 0.0);
  EXPECT_EQ(first.msd_y_small, 0.0);
  EXPECT_EQ(first.msd_z_large, 0.0);
  EXPECT_TRUE(same(first.contacts_per_particle, last.contacts_per_particle));
  EXPECT_TRUE(same(first.frictional_contacts_per_particle, last.frictional_contacts_per_particle));
  EXPECT_TRUE(same(first.min_gap, last.min_gap));
  EXPECT_TRUE(same(first.pairs, last.pairs));
  EXPECT_TRUE(same(first.eta_r, last.eta_r)) << first.eta_r << " vs " << last.eta_r;
  EXPECT_TRUE(same(first.N1, last.N1));

  // And it runs on to its own strain, with rows counted from its own start.
  lfdem::Sample s;
  int rows = 0;
  while (!child.finished()) {
    ASSERT_TRUE(child.advance(s).ok());
    ++rows;
  }
  EXPECT_EQ(rows, 5);
  EXPECT_NEAR(s.strain, 0.05, 1e-12);
  EXPECT_EQ(child.export_state().output_index, 6u);
  EXPECT_GT(s.msd_y_small, 0);
}

}  // namespace
