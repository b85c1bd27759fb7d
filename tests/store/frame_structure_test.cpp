// The frame adapter of the structure measures: species split by the frame's own arrays.
#include "lfdem/store/frame_structure.hpp"

#include <gtest/gtest.h>

namespace lfdem::store {
namespace {

TEST(FrameStructure, LargeParticlesInPlanesAndContactsByType) {
  Frame f;
  f.Lx = f.Ly = 20;
  f.Lz = 24;
  // 8 large particles (radius 3) in 4 planes 6 apart; 12 small ones spread uniformly.
  for (int i = 0; i < 20; ++i) {
    const bool large = i < 8;
    const double z = large ? 1.0 + 6.0 * (i % 4) : 2.0 * i - 16.0 + 0.37 * (i % 5);
    f.position.insert(f.position.end(), {1.0 * i, 0.5 * i, z});
    f.radius.push_back(large ? 3.0 : 1.0);
    f.species.push_back(large ? 1 : 0);
  }
  // Contacts: large-large, small-large twice, small-small; one pair in range but not touching.
  const int pairs[5][3] = {{0, 1, 1}, {0, 10, 2}, {3, 12, 1}, {10, 11, 1}, {12, 13, 0}};
  for (const auto& p : pairs) {
    f.pair_i.push_back(p[0]);
    f.pair_j.push_back(p[1]);
    f.contact_state.push_back(p[2]);
  }
  const FrameStructure s = frame_structure(f);
  EXPECT_NEAR(s.large.psi, 1.0, 1e-12);
  EXPECT_NEAR(s.large.spacing, 6.0, 1e-12);
  EXPECT_EQ(s.large.count, 8u);
  EXPECT_EQ(s.small.count, 12u);
  EXPECT_LT(s.small.psi, 0.9);
  EXPECT_DOUBLE_EQ(s.contacts.ll, 2.0 / 20);
  EXPECT_DOUBLE_EQ(s.contacts.sl, 4.0 / 20);
  EXPECT_DOUBLE_EQ(s.contacts.ss, 2.0 / 20);
  const auto scalars = structure_scalars(s);
  ASSERT_EQ(scalars.size(), 11u);
  EXPECT_STREQ(scalars[1].name, "psi_large");
  EXPECT_EQ(scalars[1].value, s.large.psi);
}

}  // namespace
}  // namespace lfdem::store
