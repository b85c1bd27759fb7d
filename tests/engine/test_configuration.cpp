// Configurations: §9 counts, the generator, the text format and the usability check.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

#include "../shared_data.hpp"
#include "lfdem/configuration.hpp"
#include "relax_cell_grid.hpp"

namespace lfdem {
namespace {

constexpr double kPi = 3.14159265358979323846;

double volume_fraction(const Configuration& c) {
  double v = 0;
  for (double a : c.radii) v += 4 * kPi / 3 * a * a * a;
  return v / (c.box[0] * c.box[1] * c.box[2]);
}

GenerateParams params(int n, double phi, double delta, double zeta, std::uint64_t seed = 1) {
  GenerateParams p;
  p.particles = n;
  p.phi = phi;
  p.size_ratio = delta;
  p.large_fraction = zeta;
  p.seed = seed;
  return p;
}

struct CountCase {
  double delta, zeta;
  int small, large;
  double side;  // at phi = 0.57
};

TEST(SpeciesCounts, MatchesTheTableOfSection9) {
  const CountCase table[] = {
      {3, 0.15, 994, 6, 20.40},  {3, 0.50, 964, 36, 24.23}, {3, 0.85, 827, 173, 34.31},
      {4, 0.15, 997, 3, 20.60},  {4, 0.50, 985, 15, 24.27}, {4, 0.85, 919, 81, 35.53},
  };
  for (const CountCase& t : table) {
    const SpeciesCounts c = species_counts(params(1000, 0.57, t.delta, t.zeta));
    EXPECT_EQ(c.small, t.small) << "delta " << t.delta << " zeta " << t.zeta;
    EXPECT_EQ(c.large, t.large) << "delta " << t.delta << " zeta " << t.zeta;
    EXPECT_NEAR(c.box_side, t.side, 0.005) << "delta " << t.delta << " zeta " << t.zeta;
  }
  const SpeciesCounts bidi = species_counts(params(1000, 0.57, 1.4, 0.5));
  EXPECT_EQ(bidi.small, 733);
  EXPECT_EQ(bidi.large, 267);
  const SpeciesCounts reg = species_counts(params(200, 0.45, 1.4, 0.5));
  EXPECT_EQ(reg.small, 147);
  EXPECT_EQ(reg.large, 53);
  EXPECT_NEAR(reg.box_side, 13.9626, 5e-5);
}

TEST(SpeciesCounts, MonodisperseLimits) {
  EXPECT_EQ(species_counts(params(100, 0.5, 3, 0)).large, 0);
  EXPECT_EQ(species_counts(params(100, 0.5, 3, 1)).small, 0);
}

TEST(Generate, NoOverlapsAndRequestedPhi) {
  const GenerateParams p = params(200, 0.45, 1.4, 0.5, 7);
  const Configuration c = generate_bidisperse(p).value();
  ASSERT_EQ(c.size(), 200);
  EXPECT_EQ(check_configuration(c), "");
  EXPECT_NEAR(volume_fraction(c), 0.45, 1e-12);
  const SpeciesCounts counts = species_counts(p);
  int large = 0;
  for (double a : c.radii) large += a == 1.4;
  EXPECT_EQ(large, counts.large);
}

TEST(Generate, DeterministicInSeed) {
  const Configuration a = generate_bidisperse(params(60, 0.4, 2, 0.5, 3)).value();
  const Configuration b = generate_bidisperse(params(60, 0.4, 2, 0.5, 3)).value();
  const Configuration c = generate_bidisperse(params(60, 0.4, 2, 0.5, 4)).value();
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_NE(a.positions, c.positions);
}

TEST(Generate, DensePaperSystems) {
  // The paper's systems: N = 1000 at the dense end of its range, both size ratios. (Its speed
  // is reported by lfdem_bench, not asserted here.)
  for (const double delta : {3.0, 4.0}) {
    const Configuration c = generate_bidisperse(params(1000, 0.60, delta, 0.5, 11)).value();
    EXPECT_EQ(check_configuration(c), "") << "delta " << delta;
    EXPECT_NEAR(volume_fraction(c), 0.60, 1e-12);
  }
}

TEST(Generate, RejectsInvalidParams) {
  // An Error naming the parameter, never an exception (issue 15: the engine does not throw).
  const Result<Configuration> one = generate_bidisperse(params(1, 0.5, 1.4, 0.5));
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(one.error().field, "configuration.generate.particles");
  const Result<Configuration> dense = generate_bidisperse(params(100, 0.8, 1.4, 0.5));
  ASSERT_FALSE(dense.ok());
  EXPECT_EQ(dense.error().field, "configuration.generate.phi");
}

TEST(TextFormat, RoundTripIsExact) {
  Configuration c = generate_bidisperse(params(40, 0.3, 1.4, 0.5, 5)).value();
  c.lees_edwards_shift = 1.2345678901234567;
  std::stringstream s;
  write_text_configuration(s, c);
  const Configuration r = read_text_configuration(s);
  EXPECT_EQ(r.positions, c.positions);
  EXPECT_EQ(r.radii, c.radii);
  EXPECT_EQ(r.box, c.box);
  EXPECT_EQ(r.lees_edwards_shift, c.lees_edwards_shift);
}

TEST(TextFormat, ReadsTheReferenceFile) {
  const std::filesystem::path path =
      lfdem::testing::shared_dir() / "reference/lfdem-check/D3N200VF0.45Bidi1.4_0.5Cubic_1.dat";
  LFDEM_REQUIRE_SHARED_FILE(path);
  const Configuration c = read_text_configuration_file(path.string());
  ASSERT_EQ(c.size(), 200);
  int small = 0, large = 0;
  for (double a : c.radii) (a == 1.0 ? small : large) += 1;
  EXPECT_EQ(small, 147);
  EXPECT_EQ(large, 53);
  for (double side : c.box) EXPECT_DOUBLE_EQ(side, 13.9626);
  EXPECT_EQ(c.lees_edwards_shift, 0.0);
  EXPECT_EQ(check_configuration(c), "");
}

// Expects the reader to fail with a message mentioning both `line` and `reason`.
void expect_read_error(const std::string& text, const std::string& line,
                       const std::string& reason) {
  std::istringstream in(text);
  try {
    read_text_configuration(in);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(line), std::string::npos) << what;
    EXPECT_NE(what.find(reason), std::string::npos) << what;
  }
}

const std::string kHeader = "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 1 1 0.1 10 10 10 0.05 0.05 0\n";

TEST(TextFormat, ReaderErrorsNameLineAndReason) {
  expect_read_error("", "line 1", "missing header");
  expect_read_error("1 2 3 1\n", "line 1", "missing header");
  expect_read_error("# np1 np2 lx\n# 1 1 10\n", "line 1", "header must be");
  expect_read_error("# np1 np2 vf lx ly lz vf1 vf2 disp\n", "line 2", "header values");
  expect_read_error("# np1 np2 vf lx ly lz vf1 vf2 disp\n# 1 1 0.1 10 10\n", "line 2",
                    "expected 9 header values");
  expect_read_error("# np1 np2 vf lx ly lz vf1 vf2 disp\n# 1 1 0.1 10 -1 10 0.05 0.05 0\n",
                    "line 2", "bad box");
  expect_read_error("# np1 np2 vf lx ly lz vf1 vf2 disp\n# 1.5 1 0.1 10 10 10 0.05 0.05 0\n",
                    "line 2", "np1 must be a non-negative integer");
  expect_read_error(kHeader + "1 1 1 1\n", "line 3", "file ends after 1 particles");
  expect_read_error(kHeader + "1 1 1 1\n5 5 5 1\n6 6 6 1\n", "line 5", "more particle lines");
  expect_read_error(kHeader + "1 1 1 1\n5 five 5 1\n", "line 4", "y is not a finite number");
  expect_read_error(kHeader + "1 1 1 1\n5 5 5\n", "line 4", "expected 4 values");
  expect_read_error(kHeader + "1 1 1 1\n5 5 5 0\n", "line 4", "non-positive radius");
  expect_read_error(kHeader + "1 1 1 1\n5 5 5 nan\n", "line 4", "not a finite number");
}

TEST(TextFormat, FileErrorsNameThePath) {
  try {
    read_text_configuration_file("/nonexistent/conf.dat");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/conf.dat"), std::string::npos);
  }
}

Configuration two_particles(double x1, double x2) {
  Configuration c;
  c.box = {10, 10, 10};
  c.positions = {{x1, 5, 5}, {x2, 5, 5}};
  c.radii = {1, 1};
  return c;
}

TEST(CheckConfiguration, FindsOverlapsAndStrayParticles) {
  EXPECT_EQ(check_configuration(two_particles(2, 5)), "");
  EXPECT_NE(check_configuration(two_particles(2, 3.5)).find("particles 0 and 1 overlap"),
            std::string::npos);
  // Across the periodic boundary in x.
  EXPECT_NE(check_configuration(two_particles(0.5, 9.5)).find("overlap"), std::string::npos);
  EXPECT_NE(check_configuration(two_particles(2, 10)).find("outside the box"), std::string::npos);
  EXPECT_NE(check_configuration(two_particles(-0.1, 5)).find("outside the box"),
            std::string::npos);
  Configuration c = two_particles(2, 5);
  c.radii[1] = 0;
  EXPECT_NE(check_configuration(c).find("non-positive radius"), std::string::npos);
  c = two_particles(2, 5);
  c.radii = {3, 3};
  EXPECT_NE(check_configuration(c).find("two largest diameters"), std::string::npos);
}

TEST(CheckConfiguration, HonoursLeesEdwardsShiftAcrossZ) {
  // Particle 0 near the top, particle 1 near the bottom; the image of 1 across z sits at
  // x + shift. Use a box with many cells so the cell search, not a fallback, is exercised.
  Configuration c;
  c.box = {30, 30, 30};
  c.positions = {{10, 5, 29.5}, {3, 5, 0.5}};
  c.radii = {1, 1};
  c.lees_edwards_shift = 0;
  EXPECT_EQ(check_configuration(c), "");
  c.lees_edwards_shift = 7.5;  // image of 1 at x = 10.5, z = 30.5: distance ~1.1 < 2
  EXPECT_NE(check_configuration(c).find("overlap"), std::string::npos);
  c.lees_edwards_shift = 30;
  EXPECT_NE(check_configuration(c).find("Lees-Edwards shift"), std::string::npos);
}

// Brute-force overlap test with the spec §2.3 minimum image, for comparison.
bool overlaps_all_pairs(const Configuration& c) {
  for (int i = 0; i < c.size(); ++i) {
    for (int j = i + 1; j < c.size(); ++j) {
      double d[3];
      for (int k = 0; k < 3; ++k) d[k] = c.positions[j][k] - c.positions[i][k];
      if (d[2] > c.box[2] / 2) {
        d[2] -= c.box[2];
        d[0] -= c.lees_edwards_shift;
      } else if (d[2] < -c.box[2] / 2) {
        d[2] += c.box[2];
        d[0] += c.lees_edwards_shift;
      }
      for (int k = 0; k < 2; ++k) d[k] -= c.box[k] * std::round(d[k] / c.box[k]);
      const double sum = c.radii[i] + c.radii[j];
      if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < sum * sum) return true;
    }
  }
  return false;
}

TEST(CheckConfiguration, CellSearchAgreesWithAllPairs) {
  // A large box (many cells) of small particles: a shift changes which pairs touch across z.
  Configuration c = generate_bidisperse(params(3000, 0.45, 1.4, 0.5, 2)).value();
  ASSERT_EQ(check_configuration(c), "");
  int overlapping = 0;
  for (int s = 0; s < 40; ++s) {
    c.lees_edwards_shift = c.box[0] * s / 40.0;
    const bool brute = overlaps_all_pairs(c);
    overlapping += brute;
    EXPECT_EQ(check_configuration(c).empty(), !brute) << "shift " << c.lees_edwards_shift;
  }
  EXPECT_GT(overlapping, 0);  // otherwise the comparison proves nothing
  // One particle moved onto another is found wherever it is.
  c.lees_edwards_shift = 0;
  c.positions[123] = c.positions[2321];
  c.positions[123][1] = std::fmod(c.positions[123][1] + 0.5, c.box[1]);
  EXPECT_NE(check_configuration(c).find("overlap"), std::string::npos);
}

}  // namespace
}  // namespace lfdem

// Found by fuzz/configuration_text: a header with 0 particles made check_configuration build a
// relaxation grid of 1024^3 cells (4 GB) because the reach (2 a_max) was 0.
namespace lfdem {
TEST(TextFormat, EmptyConfigurationDoesNotAllocateAHugeGrid) {
  std::istringstream in("# np1 np2 vf lx ly lz vf1 vf2 disp\n# -0 0 01 25 50 05 +.05 01 1\n");
  const Configuration c = read_text_configuration(in);
  EXPECT_TRUE(c.radii.empty());
  (void)check_configuration(c);
  detail::RelaxCellGrid grid;
  grid.build(c.positions, c.box, 0, 0.0);
  EXPECT_LE(grid.cell_count(), 64);
  const std::vector<detail::Vec3> one{{1, 1, 1}};
  grid.build(one, {1e6, 1e6, 1e6}, 0, 1e-3);  // tiny reach in a huge box
  EXPECT_LE(grid.cell_count(), 8 + 64);
  int pairs = 0;
  grid.for_each_candidate([&](int, int) { ++pairs; });
  EXPECT_EQ(pairs, 0);
}
}  // namespace lfdem
