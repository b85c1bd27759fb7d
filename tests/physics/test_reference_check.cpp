// The reference code's own regression case (LF_DEM check, "-s 5r"), expressed as the committed
// spec tests/data/lfdem_check_stress5.json, against the reference output in ../shared.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../shared_data.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/simulation.hpp"

namespace {

const std::string kRefDir = (lfdem::testing::shared_dir() / "reference/lfdem-check").string();
const std::string kRefData = kRefDir + "/data_D3N200VF0.45Bidi1.4_0.5Cubic_1_repulsive_stress_stress5r.dat";

// Rows of the reference data_ file (old column layout, listed in its header): 1 time,
// 2 strain, 3 shear rate, 4 viscosity, 11 N1, 12 N2, 13 pressure, 16 min gap.
std::vector<std::vector<double>> read_reference() {
  std::ifstream in(kRefData);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<double> row;
    double v;
    while (ls >> v) row.push_back(v);
    if (row.size() >= 16) rows.push_back(row);
  }
  return rows;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(ReferenceCheck, Stress5MatchesTheReferenceCode) {
  LFDEM_REQUIRE_SHARED_FILE(kRefData);
  const auto ref = read_reference();
  ASSERT_EQ(ref.size(), 11u);

  const auto spec = lfdem::load_run_spec_file(std::string(LFDEM_SOURCE_DIR) + "/tests/data/lfdem_check_stress5.json");
  ASSERT_TRUE(spec.ok()) << spec.error().message();
  const auto conf = lfdem::build_configuration(*spec);
  ASSERT_TRUE(conf.ok()) << conf.error().message();
  ASSERT_EQ(conf->size(), 200);
  auto sim_owned = lfdem::Simulation::create(spec->run, *conf).value();
  lfdem::Simulation& sim = *sim_owned;
  std::vector<lfdem::Sample> rows(1);
  ASSERT_TRUE(sim.sample_now(rows[0]).ok());
  while (!sim.finished()) {
    lfdem::Sample s;
    const lfdem::Status st = sim.advance(s);
    ASSERT_TRUE(st.ok()) << st.message();
    rows.push_back(s);
  }
  ASSERT_EQ(rows.size(), ref.size());

  // Strain 0: every quantity within 0.5 %.
  const lfdem::Sample& s0 = rows[0];
  EXPECT_LT(rel(s0.shear_rate, ref[0][2]), 5e-3);
  EXPECT_LT(rel(s0.eta_r, ref[0][3]), 5e-3);
  EXPECT_LT(rel(s0.N1, ref[0][10]), 5e-3);
  EXPECT_LT(rel(s0.N2, ref[0][11]), 5e-3);
  EXPECT_LT(rel(s0.pressure, ref[0][12]), 5e-3);
  EXPECT_LT(rel(s0.min_gap, ref[0][15]), 5e-3);
  // Over the 0.01 strain units: the eta_r series within 1 %, at the reference's strains.
  for (size_t k = 0; k < ref.size(); ++k) {
    EXPECT_NEAR(rows[k].strain, ref[k][1], 1e-9) << "row " << k;
    EXPECT_LT(rel(rows[k].eta_r, ref[k][3]), 1e-2) << "row " << k << " strain " << ref[k][1];
    EXPECT_LT(rel(rows[k].shear_rate, ref[k][2]), 1e-2) << "row " << k;
    if (k > 0) EXPECT_LT(rel(rows[k].time, ref[k][0]), 1e-2) << "row " << k;
  }
  // The agreement is in fact at the reference file's print precision (6 digits, measured
  // <= 4.5e-6 relative); guard it at 2e-5 so that any drift in the physics shows.
  for (size_t k = 0; k < ref.size(); ++k) {
    EXPECT_LT(rel(rows[k].shear_rate, ref[k][2]), 2e-5) << "row " << k;
    EXPECT_LT(rel(rows[k].eta_r, ref[k][3]), 2e-5) << "row " << k;
    EXPECT_LT(rel(rows[k].N1, ref[k][10]), 2e-5) << "row " << k;
    EXPECT_LT(rel(rows[k].N2, ref[k][11]), 2e-5) << "row " << k;
    EXPECT_LT(rel(rows[k].pressure, ref[k][12]), 2e-5) << "row " << k;
    EXPECT_LT(rel(rows[k].min_gap, ref[k][15]), 2e-5) << "row " << k;
  }
}

}  // namespace
