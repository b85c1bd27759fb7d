// The engine's stop request (run_control.hpp): polled every step, so advance() returns
// kInterrupted within one step of the request, and the generator's relaxation gives up between
// chunks; the factory reports a bad config as a value naming the field.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"

namespace {

lfdem::GenerateParams small_generate() {
  lfdem::GenerateParams g;
  g.particles = 30;
  g.phi = 0.5;
  g.size_ratio = 1.4;
  g.seed = 3;
  return g;
}

TEST(StopRequest, AdvanceReturnsInterruptedAfterTheStepThatSawIt) {
  lfdem::RunConfig cfg;
  cfg.target_strain = 1.0;
  cfg.output.every_strain = 1.0;  // one output point, hundreds of steps away
  auto made = lfdem::Simulation::create(cfg, lfdem::generate_bidisperse(small_generate()).value());
  ASSERT_TRUE(made.ok()) << made.error().message();
  lfdem::Simulation& sim = **made;
  const std::uint64_t rows = sim.export_state().output_index;  // the strain-0 row counts
  int polls = 0;
  sim.set_stop_request([&polls] { return ++polls > 3; });
  lfdem::Sample row;
  const lfdem::Status s = sim.advance(row);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, lfdem::ErrorCode::kInterrupted) << s.message();
  EXPECT_EQ(polls, 4);
  EXPECT_EQ(sim.live_progress().steps, 3u);  // three steps ran, the fourth was refused
  EXPECT_LT(sim.strain(), 1.0);
  EXPECT_EQ(sim.export_state().output_index, rows);  // no output point reached
}

TEST(StopRequest, GenerationStopsBetweenRelaxationChunks) {
  lfdem::GenerateParams g = small_generate();
  g.particles = 200;
  g.phi = 0.6;  // needs many chunks
  std::atomic<int> polls{0};
  const lfdem::Result<lfdem::Configuration> made =
      lfdem::generate_bidisperse(g, [&polls] { return ++polls >= 1; });
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.error().code, lfdem::ErrorCode::kInterrupted);
  EXPECT_EQ(polls.load(), 1);
}

TEST(SimulationFactory, ABadConfigIsAnErrorNamingTheField) {
  lfdem::RunConfig cfg;
  cfg.model.kn = -1;
  auto made = lfdem::Simulation::create(cfg, lfdem::generate_bidisperse(small_generate()).value());
  ASSERT_FALSE(made.ok());
  EXPECT_EQ(made.error().code, lfdem::ErrorCode::kInvalidArgument);
  EXPECT_EQ(made.error().field, "model.kn");
}

}  // namespace
