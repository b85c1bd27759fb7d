// Shared by the checkpoint tests: an EngineState with every field set to something distinct,
// and a field-by-field comparison.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "lfdem/state.hpp"

namespace lfdem::store::testing {

// A state with every field set to something distinct, N particles and P pairs.
inline EngineState sample_state(double strain, std::size_t n = 5, std::size_t p = 3) {
  EngineState s;
  for (std::size_t i = 0; i < 3 * n; ++i) {
    s.positions.push_back(0.1 * static_cast<double>(i) + strain);
    s.displacement.push_back(-0.01 * static_cast<double>(i) - strain);
  }
  for (std::size_t i = 0; i < n; ++i) s.radii.push_back(i % 2 ? 1.4 : 1.0);
  s.box = {10.5, 11.25, 12.125};
  s.lees_edwards_shift = 3.75 + strain;
  s.strain = strain;
  s.time = 2 * strain + 1e-17;
  s.dt = 1.5e-4;
  s.shear_rate = 0.987654321;
  s.max_contact_velocity = 4.2e-3;
  s.steps = 123456789012ULL;
  s.output_index = 101;
  for (std::size_t k = 0; k < p; ++k) {
    s.pair_i.push_back(static_cast<std::int32_t>(k));
    s.pair_j.push_back(static_cast<std::int32_t>(k + 1));
    s.pair_contact.push_back(static_cast<std::int32_t>(k % 3));
    for (int d = 0; d < 3; ++d) s.pair_stretch.push_back(1e-3 * (static_cast<double>(k) + d));
  }
  s.rng_state = "1 2 3 18446744073709551615 " + std::string(3000, '7');
  return s;
}

inline void expect_same(const EngineState& a, const EngineState& b) {
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.radii, b.radii);
  EXPECT_EQ(a.displacement, b.displacement);
  EXPECT_EQ(a.box, b.box);
  EXPECT_EQ(a.lees_edwards_shift, b.lees_edwards_shift);
  EXPECT_EQ(a.strain, b.strain);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.shear_rate, b.shear_rate);
  EXPECT_EQ(a.max_contact_velocity, b.max_contact_velocity);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.output_index, b.output_index);
  EXPECT_EQ(a.pair_i, b.pair_i);
  EXPECT_EQ(a.pair_j, b.pair_j);
  EXPECT_EQ(a.pair_contact, b.pair_contact);
  EXPECT_EQ(a.pair_stretch, b.pair_stretch);
  EXPECT_EQ(a.rng_state, b.rng_state);
}

}  // namespace lfdem::store::testing
