// Test helper: a synthetic symmetric positive definite block matrix family on one pattern, the
// shape the step loop produces (6x6 blocks, one per particle and per pair), for solver tests
// that need no simulation.
#pragma once

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "sym_matrix.hpp"

namespace lfdem::test {

// A particle chain with second and seventh neighbours, every pair block a random coupling and
// every diagonal block dominant, so the matrix is symmetric positive definite.
struct Chain {
  using SymBlockMatrix = detail::SymBlockMatrix;
  using Mat6 = SymBlockMatrix::Mat6;
  int particles = 120;
  std::vector<std::pair<int, int>> pairs;
  std::vector<Mat6> blocks;
  // Particle i is coupled to i + d for each d of offsets (the widest sets the factor's band).
  explicit Chain(int n = 120, std::vector<int> offsets = {1, 2, 7}) : particles(n) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < particles; ++i)
      for (int d : offsets)
        if (i + d < particles) pairs.emplace_back(i, i + d);
    std::sort(pairs.begin(), pairs.end());
    for (size_t k = 0; k < pairs.size(); ++k) {
      Mat6 b;
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) b(r, c) = u(rng);
      blocks.push_back(b);
    }
  }
  // The matrix at "time" t: pair couplings scaled by 1 + t * (k mod 5) / 4, so the matrices
  // drift apart as t grows, not just by a common factor.
  SymBlockMatrix at(double t) const {
    SymBlockMatrix m;
    m.set_pattern(particles, pairs);
    m.set_zero();
    std::vector<double> row_sum(particles, 0);
    for (size_t k = 0; k < pairs.size(); ++k) {
      const double s = 1 + t * static_cast<double>(k % 5) / 4;
      m.add_pair_block(static_cast<int>(k), s * blocks[k]);
      const double a = s * blocks[k].cwiseAbs().sum();
      row_sum[pairs[k].first] += a;
      row_sum[pairs[k].second] += a;
    }
    for (int i = 0; i < particles; ++i) m.add_diagonal(i, (1 + row_sum[i]) * Mat6::Identity());
    return m;
  }
};

// The pairs of a periodic side^3 lattice of particles, each with its three forward neighbours:
// sorted, i < j. Its matrices have wide separators (600 columns at the root for side 10).
inline std::vector<std::pair<int, int>> lattice_pairs(int side) {
  auto at = [&](int i, int j, int k) { return ((i % side) * side + (j % side)) * side + (k % side); };
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        const int a = at(i, j, k);
        for (int b : {at(i + 1, j, k), at(i, j + 1, k), at(i, j, k + 1)})
          pairs.emplace_back(std::min(a, b), std::max(a, b));
      }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace lfdem::test
