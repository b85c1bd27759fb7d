// Test helper: the configuration lfdem::generate_bidisperse makes for N particles at volume
// fraction phi, size ratio delta and seed, the large particles' share of the volume at the
// generator's default (GenerateParams::large_fraction, 0.5). For the tests that need a
// generated packing and say only these four numbers.
#pragma once

#include <cstdint>

#include "lfdem/configuration.hpp"

namespace lfdem::test {

inline Configuration bidisperse(int n, double phi, double delta, std::uint64_t seed) {
  GenerateParams g;
  g.particles = n;
  g.phi = phi;
  g.size_ratio = delta;
  g.seed = seed;
  return generate_bidisperse(g).value();
}

}  // namespace lfdem::test
