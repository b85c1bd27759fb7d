// Export, restore into a fresh engine and continue: the same numbers as an uninterrupted run.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../bidisperse.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"

namespace {

lfdem::Configuration frictional_configuration() {
  return lfdem::test::bidisperse(80, 0.56, 1.4, 4);
}

lfdem::RunConfig run(double strain) {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, 20.0};  // enough for frictional contacts
  cfg.model.kn = 4000;
  cfg.model.kt = 2000;
  cfg.target_strain = strain;
  cfg.output.every_strain = 0.01;
  return cfg;
}

void expect_same(const lfdem::Sample& a, const lfdem::Sample& b) {
  for (const auto& col : lfdem::sample_columns()) {
    const double x = a.*col.member, y = b.*col.member;
    EXPECT_LE(std::abs(x - y), 1e-10 * std::max(1.0, std::abs(y))) << col.name << " at strain " << b.strain;
  }
}

TEST(Continuation, RestoredRunMatchesUninterruptedRun) {
  const lfdem::Configuration conf = frictional_configuration();
  std::vector<lfdem::Sample> straight;
  {
    auto sim_owned = lfdem::Simulation::create(run(0.2), conf).value();
    lfdem::Simulation& sim = *sim_owned;
    lfdem::Sample s;
    while (!sim.finished()) {
      ASSERT_TRUE(sim.advance(s).ok());
      straight.push_back(s);
    }
  }
  ASSERT_EQ(straight.size(), 20u);
  double contacts = 0;
  for (const auto& s : straight) contacts = std::max(contacts, s.frictional_contacts_per_particle);
  EXPECT_GT(contacts, 0) << "the case must exercise contact state across the restore";

  std::vector<lfdem::Sample> split;
  lfdem::EngineState state;
  {
    auto first_owned = lfdem::Simulation::create(run(0.1), conf).value();
    lfdem::Simulation& first = *first_owned;
    lfdem::Sample s;
    while (!first.finished()) {
      ASSERT_TRUE(first.advance(s).ok());
      split.push_back(s);
    }
    state = first.export_state();
  }
  // The strain-0 row plus ten output rows lie at or before the exported strain.
  EXPECT_EQ(state.output_index, 11u);
  auto second_owned = lfdem::Simulation::create(run(0.2), state).value();
  lfdem::Simulation& second = *second_owned;
  EXPECT_NEAR(second.strain(), 0.1, 1e-12);
  lfdem::Sample s;
  while (!second.finished()) {
    ASSERT_TRUE(second.advance(s).ok());
    split.push_back(s);
  }
  ASSERT_EQ(split.size(), straight.size());
  for (size_t k = 0; k < split.size(); ++k) expect_same(split[k], straight[k]);
}

TEST(Continuation, RejectsInconsistentState) {
  auto sim_owned = lfdem::Simulation::create(run(0.01), frictional_configuration()).value();
  lfdem::Simulation& sim = *sim_owned;
  lfdem::EngineState st = sim.export_state();
  st.positions.pop_back();
  EXPECT_FALSE(lfdem::Simulation::create(run(0.02), st).ok());
  st = sim.export_state();
  st.version = 99;
  EXPECT_FALSE(lfdem::Simulation::create(run(0.02), st).ok());
}

}  // namespace
