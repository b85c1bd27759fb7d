// Two simulations on two threads give exactly the numbers they give alone: no shared mutable
// state in the engine, and a BLAS that is safe for concurrent factorisations.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "../bidisperse.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"

namespace {

std::vector<lfdem::Sample> run(const lfdem::Configuration& conf, double stress) {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, stress};
  cfg.target_strain = 0.01;
  cfg.output.every_strain = 0.002;
  auto sim_owned = lfdem::Simulation::create(cfg, conf).value();
  lfdem::Simulation& sim = *sim_owned;
  std::vector<lfdem::Sample> rows;
  lfdem::Sample s;
  while (!sim.finished()) {
    // A failed step fails the test: two runs failing at the same step would otherwise agree.
    const lfdem::Status st = sim.advance(s);
    if (!st.ok()) {
      ADD_FAILURE() << "stress " << stress << ": at strain " << sim.strain() << ": " << st.message();
      break;
    }
    rows.push_back(s);
  }
  return rows;
}

TEST(Concurrency, ParallelRunsEqualSequentialRuns) {
  // Large particles (delta = 3) make big supernodes, so the BLAS is really exercised.
  const lfdem::Configuration conf = lfdem::test::bidisperse(200, 0.57, 3, 1);
  const auto alone_a = run(conf, 0.5), alone_b = run(conf, 50);
  std::vector<lfdem::Sample> par_a, par_b;
  std::thread ta([&] { par_a = run(conf, 0.5); });
  std::thread tb([&] { par_b = run(conf, 50); });
  ta.join();
  tb.join();
  ASSERT_EQ(par_a.size(), 5u);
  ASSERT_EQ(par_b.size(), 5u);
  ASSERT_EQ(par_a.size(), alone_a.size());
  ASSERT_EQ(par_b.size(), alone_b.size());
  for (size_t k = 0; k < par_a.size(); ++k) {
    EXPECT_EQ(par_a[k].eta_r, alone_a[k].eta_r) << k;
    EXPECT_EQ(par_b[k].eta_r, alone_b[k].eta_r) << k;
    EXPECT_EQ(par_b[k].N2, alone_b[k].N2) << k;
  }
}

}  // namespace
