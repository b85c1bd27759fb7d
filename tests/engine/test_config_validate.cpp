// check(RunConfig), check(GenerateParams) and default_kn: each rule names its field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "lfdem/config.hpp"

namespace lfdem {
namespace {

// The message must start with the field path followed by a space.
void expect_rejected(const RunConfig& cfg, const std::string& field) {
  const std::string e = check(cfg).message();
  EXPECT_EQ(e.rfind(field + " ", 0), 0u) << "expected '" << field << " ...', got '" << e << "'";
}

void expect_rejected(const GenerateParams& p, const std::string& field) {
  const std::string e = check(p).message();
  EXPECT_EQ(e.rfind(field + " ", 0), 0u) << "expected '" << field << " ...', got '" << e << "'";
}

TEST(ValidateRunConfig, DefaultsAreValid) { EXPECT_TRUE(check(RunConfig{}).ok()); }

TEST(ValidateRunConfig, EachRuleNamesItsField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    std::string field;
    std::function<void(RunConfig&)> spoil;
  };
  const Case cases[] = {
      {"model.friction", [](RunConfig& c) { c.model.friction = -1; }},
      {"model.debye_length", [](RunConfig& c) { c.model.debye_length = -0.1; }},
      {"model.repulsion_amplitude", [](RunConfig& c) { c.model.repulsion_amplitude = -1; }},
      {"model.lub_regularization", [](RunConfig& c) { c.model.lub_regularization = 0; }},
      {"model.lub_max_gap", [](RunConfig& c) { c.model.lub_max_gap = 0; }},
      {"model.kn", [](RunConfig& c) { c.model.kn = -1; }},
      {"model.kn", [nan](RunConfig& c) { c.model.kn = nan; }},
      {"model.kt", [](RunConfig& c) { c.model.kt = -1; }},
      {"model.contact_relaxation_time", [](RunConfig& c) { c.model.contact_relaxation_time = -1; }},
      {"model.drag", [](RunConfig& c) { c.model.drag = 0; }},
      {"control.stress", [](RunConfig& c) { c.control.value = 0; }},
      {"control.rate",
       [](RunConfig& c) {
         c.control.mode = ControlMode::Rate;
         c.control.value = -2;
       }},
      {"integrator.disp_max", [](RunConfig& c) { c.integrator.disp_max = 0; }},
      {"integrator.fixed_dt", [](RunConfig& c) { c.integrator.fixed_dt = -1e-4; }},
      {"integrator.initial_dt", [](RunConfig& c) { c.integrator.initial_dt = 0; }},
      {"output.every_strain", [](RunConfig& c) { c.output.every_strain = 0; }},
      {"strain", [](RunConfig& c) { c.target_strain = 0; }},
      {"strain", [](RunConfig& c) { c.target_strain = std::numeric_limits<double>::infinity(); }},
  };
  for (const Case& k : cases) {
    RunConfig cfg;
    k.spoil(cfg);
    expect_rejected(cfg, k.field);
  }
}

TEST(ValidateRunConfig, BoundaryValuesAccepted) {
  RunConfig cfg;
  cfg.model.friction = 0;
  cfg.model.debye_length = 0;
  cfg.model.kn = 0;
  cfg.model.kt = 0;
  cfg.model.contact_relaxation_time = 0;
  cfg.integrator.fixed_dt = 1e-4;
  EXPECT_TRUE(check(cfg).ok());
}

TEST(ValidateGenerate, EachRuleNamesItsField) {
  GenerateParams p;
  EXPECT_TRUE(check(p).ok());
  p.particles = 1;
  expect_rejected(p, "configuration.generate.particles");
  p = {};
  p.phi = 0.74;
  expect_rejected(p, "configuration.generate.phi");
  p.phi = 0;
  expect_rejected(p, "configuration.generate.phi");
  p = {};
  p.size_ratio = 0.9;
  expect_rejected(p, "configuration.generate.size_ratio");
  p = {};
  p.large_fraction = 1.1;
  expect_rejected(p, "configuration.generate.large_fraction");
  p.large_fraction = -0.1;
  expect_rejected(p, "configuration.generate.large_fraction");
  // Two particles of ratio 4 cannot fill a periodic box without touching their own images.
  p = {};
  p.particles = 2;
  p.size_ratio = 4;
  expect_rejected(p, "configuration.generate.particles");
  EXPECT_NE(check(p).message().find("box side"), std::string::npos);
}

TEST(DefaultKn, ScalesWithStressAboveFour) {
  EXPECT_DOUBLE_EQ(default_kn({ControlMode::Stress, 0.01}), 2000);
  EXPECT_DOUBLE_EQ(default_kn({ControlMode::Stress, 4}), 2000);
  EXPECT_DOUBLE_EQ(default_kn({ControlMode::Stress, 10}), 5000);
  EXPECT_DOUBLE_EQ(default_kn({ControlMode::Stress, 562}), 281000);
  EXPECT_DOUBLE_EQ(default_kn({ControlMode::Rate, 0.01}), 2000);
  EXPECT_DOUBLE_EQ(default_kn({ControlMode::Rate, 1}), 50000);
}

}  // namespace
}  // namespace lfdem

// The particle budget: the measured figure per particle up to the measured size, growing with
// the factor beyond it; max_particles() is the largest count whose budget fits in memory.
TEST(ParticleBudget, FollowsTheMeasuredFigureAndFitsMemory) {
  EXPECT_EQ(lfdem::particle_bytes(1000), 1000.0 * lfdem::kBytesPerParticle);
  const long long m = lfdem::kMemoryMeasuredAt;
  EXPECT_EQ(lfdem::particle_bytes(m), static_cast<double>(m) * lfdem::kBytesPerParticle);
  EXPECT_NEAR(lfdem::particle_bytes(8 * m) / (8.0 * m * lfdem::kBytesPerParticle),
              std::pow(8.0, lfdem::kFactorGrowth), 1e-12);
  const double memory = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGE_SIZE);
  const long long most = lfdem::max_particles();
  if (most < lfdem::kMaxParticlesCeiling) {
    EXPECT_LE(lfdem::particle_bytes(most), memory);
    EXPECT_GT(lfdem::particle_bytes(most + 1), memory);
  }
}
