// Stress and rate control describe the same physics: imposing the rate that stress control
// found gives back the imposed stress. Euler and predictor-corrector agree on a short run.
#include <gtest/gtest.h>

#include <cmath>

#include "../bidisperse.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/simulation.hpp"

namespace {

lfdem::Configuration configuration() {
  return lfdem::test::bidisperse(120, 0.52, 1.4, 8);
}

TEST(ControlModes, RateControlAtTheFoundRateGivesTheImposedStress) {
  const lfdem::Configuration conf = configuration();
  lfdem::RunConfig stress;
  stress.control = {lfdem::ControlMode::Stress, 3.0};
  auto a_owned = lfdem::Simulation::create(stress, conf).value();
  lfdem::Simulation& a = *a_owned;
  lfdem::Sample sa;
  ASSERT_TRUE(a.sample_now(sa).ok());

  lfdem::RunConfig rate = stress;
  rate.control = {lfdem::ControlMode::Rate, sa.shear_rate};
  auto b_owned = lfdem::Simulation::create(rate, conf).value();
  lfdem::Simulation& b = *b_owned;
  lfdem::Sample sb;
  ASSERT_TRUE(b.sample_now(sb).ok());
  EXPECT_NEAR(sb.shear_stress, 3.0, 1e-9);
  EXPECT_NEAR(sb.eta_r, sa.eta_r, 1e-9 * sa.eta_r);
  EXPECT_NEAR(sb.N2, sa.N2, 1e-9 * sa.eta_r);
  EXPECT_NEAR(sb.pressure, sa.pressure, 1e-9 * std::abs(sa.pressure) + 1e-12);
}

TEST(ControlModes, EulerAndPredictorCorrectorAgreeOnAShortRun) {
  const lfdem::Configuration conf = configuration();
  double eta[2];
  int k = 0;
  for (auto scheme : {lfdem::IntegrationScheme::PredictorCorrector, lfdem::IntegrationScheme::Euler}) {
    lfdem::RunConfig cfg;
    cfg.control = {lfdem::ControlMode::Stress, 3.0};
    cfg.integrator.scheme = scheme;
    cfg.target_strain = 0.02;
    auto sim_owned = lfdem::Simulation::create(cfg, conf).value();
    lfdem::Simulation& sim = *sim_owned;
    lfdem::Sample s;
    while (!sim.finished()) ASSERT_TRUE(sim.advance(s).ok());
    EXPECT_NEAR(s.strain, 0.02, 1e-12);
    eta[k++] = s.eta_r;
  }
  EXPECT_NEAR(eta[0], eta[1], 0.01 * eta[0]);
}

TEST(ControlModes, FixedTimeStepLandsOnTheOutputStrains) {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Rate, 1.0};
  cfg.integrator.fixed_dt = 3e-4;
  cfg.target_strain = 0.005;
  cfg.output.every_strain = 0.001;
  auto sim_owned = lfdem::Simulation::create(cfg, configuration()).value();
  lfdem::Simulation& sim = *sim_owned;
  lfdem::Sample s;
  for (int k = 1; k <= 5; ++k) {
    ASSERT_TRUE(sim.advance(s).ok());
    EXPECT_NEAR(s.strain, 0.001 * k, 1e-12);
    EXPECT_NEAR(s.time, 0.001 * k, 1e-12);  // rate 1: time equals strain
  }
  EXPECT_TRUE(sim.finished());
  // The live progress agrees with the last row.
  EXPECT_EQ(sim.live_progress().strain, s.strain);
  EXPECT_EQ(static_cast<double>(sim.live_progress().steps), s.steps);
}

}  // namespace
