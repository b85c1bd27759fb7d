// Runs the real lfdem binary: generate, run a tiny spec, and reject bad specs by field.
#include <gtest/gtest.h>

#include <cmath>

#include "lfdem/store/snapshot_file.hpp"
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

#include "lfdem/analysis/stop_rule.hpp"
#include "lfdem/configuration.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using lfdem::testing::Outcome;
using lfdem::testing::slurp;

class Cli : public lfdem::testing::LfdemCliTest {
 protected:
  // A generated 30-particle configuration and a spec running it to strain 0.02.
  json tiny_spec() {
    const Outcome g = lfdem(
        "generate --particles 30 --phi 0.3 --size-ratio 1.4 --large-fraction 0.5 --seed 2 -o conf.dat");
    EXPECT_EQ(g.status, 0) << g.err;
    return json::parse(R"({"configuration": {"file": "conf.dat"}, "control": {"stress": 5},
                           "strain": 0.02, "output": {"every_strain": 0.005}})");
  }

};

TEST_F(Cli, HelpAndVersion) {
  const Outcome v = lfdem("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out.rfind("lfdem ", 0), 0u) << v.out;
  const Outcome h = lfdem("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("lfdem run SPEC.json --out DIR"), std::string::npos);
  EXPECT_NE(lfdem("").status, 0);
  EXPECT_NE(lfdem("frobnicate").status, 0);
}

TEST_F(Cli, GenerateWritesAUsableConfiguration) {
  const Outcome g = lfdem(
      "generate --particles 300 --phi 0.55 --size-ratio 3 --large-fraction 0.5 --seed 4 -o c.dat");
  ASSERT_EQ(g.status, 0) << g.err;
  const lfdem::Configuration c = lfdem::read_text_configuration_file((dir_ / "c.dat").string());
  EXPECT_EQ(c.size(), 300);
  EXPECT_EQ(lfdem::check_configuration(c), "");
  const Outcome bad = lfdem("generate --particles 300 --phi 0.9 -o c2.dat");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--phi"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "c2.dat"));
  EXPECT_EQ(lfdem("generate --phi 0.5 -o c3.dat").status, 2);  // --particles missing
}

TEST_F(Cli, RunWritesTheContractColumnsFromStrainZero) {
  write("spec.json", tiny_spec().dump());
  const Outcome r = lfdem("run spec.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("eta_r"), std::string::npos) << r.err;  // the progress line

  std::ifstream csv(dir_ / "out/timeseries.csv");
  std::string header;
  std::getline(csv, header);
  const std::string contract =
      "strain,time,shear_rate,shear_stress,eta_r,eta_hydro,eta_contact,eta_repulsion,N1,N2,"
      "pressure,contacts_per_particle,frictional_contacts_per_particle,min_gap,dt,"
      "msd_y_small,msd_z_small,msd_y_large,msd_z_large";
  EXPECT_EQ(header.substr(0, contract.size()), contract);
  EXPECT_TRUE(header.size() == contract.size() || header[contract.size()] == ',') << header;
  std::vector<double> strains;
  for (std::string line; std::getline(csv, line);) strains.push_back(std::stod(line));
  ASSERT_EQ(strains.size(), 5u);
  EXPECT_EQ(strains.front(), 0.0);
  EXPECT_NEAR(strains.back(), 0.02, 1e-12);
  for (std::size_t i = 1; i < strains.size(); ++i) EXPECT_GT(strains[i], strains[i - 1]);

  // spec.json is the canonical spec: defaults filled in, the file made absolute.
  const json canonical = json::parse(slurp(dir_ / "out/spec.json"));
  EXPECT_TRUE(canonical["model"].contains("kn"));
  EXPECT_EQ(canonical["configuration"]["file"], (dir_ / "conf.dat").string());
}

TEST_F(Cli, BadSpecsExitBeforeRunningAndNameTheField) {
  const json good = tiny_spec();
  struct Case {
    std::string field;
    json spec;
  };
  std::vector<Case> cases;
  json d = good;
  d["model"] = {{"kn", -1}};
  cases.push_back({"model.kn", d});
  d = good;
  d["control"] = {{"stress", 1}, {"rate", 1}};
  cases.push_back({"control", d});
  d = good;
  d["modle"] = json::object();
  cases.push_back({"modle", d});
  d = good;
  d["configuration"] = {{"file", "missing.dat"}};
  cases.push_back({"configuration.file", d});
  d = good;
  d["configuration"] = {{"generate", {{"particles", 30}, {"phi", 0.8}}}};
  cases.push_back({"configuration.generate.phi", d});
  d = good;
  d["strain"] = "1";
  cases.push_back({"strain", d});
  for (const Case& c : cases) {
    write("bad.json", c.spec.dump());
    const Outcome r = lfdem("run bad.json --out badout");
    EXPECT_EQ(r.status, 2) << c.field << ": " << r.err;
    EXPECT_NE(r.err.find("error: " + c.field + ": "), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "badout")) << c.field;
  }
  write("broken.json", "{\"strain\": ");
  EXPECT_EQ(lfdem("run broken.json --out badout").status, 2);
  EXPECT_EQ(lfdem("run nonexistent.json --out badout").status, 2);
  EXPECT_EQ(lfdem("run bad.json").status, 2);  // --out missing
}

// lfdem fit-jamming on the paper's Table II (Chong et al., phi_J = 0.68 by the paper's method),
// from a CSV with extra columns and a comment; then malformed files, each named by line and
// column, with exit status 2.
TEST_F(Cli, FitJammingOfTableIIAndItsInputErrors) {
  write("chong.csv",
        "# Chong et al. in Table II of the seed paper\n"
        "delta,phi,zeta,eta_r\n"
        "3.2,0.550,0.75,13\n3.2,0.575,0.75,19\n3.2,0.585,0.75,20\n3.2,0.605,0.75,60\n"
        "3.2,0.615,0.75,70\n3.2,0.630,0.75,170\n3.2,0.650,0.75,700\n\n");
  const Outcome ok = lfdem("fit-jamming chong.csv");
  ASSERT_EQ(ok.status, 0) << ok.err;
  ASSERT_EQ(ok.out.rfind("phi_J = ", 0), 0u) << ok.out;
  const double phi_j = std::stod(ok.out.substr(8));
  EXPECT_NEAR(phi_j, 0.68, 0.01);
  EXPECT_NE(ok.out.find("+-"), std::string::npos);
  EXPECT_NE(ok.out.find("residual"), std::string::npos);
  std::istringstream lines(ok.out);
  int n = 0;
  for (std::string l; std::getline(lines, l);) ++n;
  EXPECT_EQ(n, 2 + 7);  // the fit, the table header, one line per point
  EXPECT_NE(ok.out.find("0.65"), std::string::npos);

  struct Bad {
    std::string text, says;
  };
  const Bad bad[] = {
      {"phi,eta\n0.5,20\n0.6,80\n", "bad.csv:1: the header has no column eta_r"},
      {"eta_r\n20\n80\n", "bad.csv:1: the header has no column phi"},
      {"phi,eta_r\n0.5,20\n0.55,x\n", "bad.csv:3: column eta_r: 'x' is not a finite number"},
      {"phi,eta_r\n0.5,20\n,40\n", "bad.csv:3: column phi: '' is not a finite number"},
      {"phi,eta_r\n0.5,20\n0.55,0.5\n", "bad.csv:3: column eta_r: eta_r must be"},
      {"phi,eta_r\n#\n1.5,20\n0.55,30\n", "bad.csv:3: column phi: phi must be"},
      {"phi,eta_r\n0.5,20\n0.55\n", "bad.csv:3: 1 cells, the header has 2"},
      {"phi,eta_r\n0.5,20\n0.55,30\n", "bad.csv: at least 3 points"},
      {"phi,eta_r,eta_r_se\n0.5,20,1\n0.55,30,0\n0.6,80,4\n", "bad.csv:3: column eta_r_se: eta_r_se must be"},
      {"phi,eta_r,eta_r_se\n0.5,20,1\n0.55,30,\n0.6,80,4\n", "bad.csv:3: column eta_r_se: eta_r_se is missing"},
      {"", "bad.csv: no header line"},
  };
  for (const Bad& b : bad) {
    write("bad.csv", b.text);
    const Outcome r = lfdem("fit-jamming bad.csv");
    EXPECT_EQ(r.status, 2) << b.text;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << b.text << " -> " << r.err;
    EXPECT_TRUE(r.out.empty()) << b.text;
  }
  EXPECT_EQ(lfdem("fit-jamming missing.csv").status, 2);
  EXPECT_EQ(lfdem("fit-jamming").status, 2);
  EXPECT_EQ(lfdem("fit-jamming chong.csv extra.csv").status, 2);
}

// lfdem fit-jamming reads a sweep table as lfdemctl sweep table --csv writes it: the rows in the
// window of measured stress (or rate) are the points, per phi; a failed row with a quoted error
// cell and a running row are left out; the same numbers as a plain phi,eta_r,eta_r_se file.
TEST_F(Cli, FitJammingReadsASweepTableInAStressOrRateWindow) {
  const std::string head =
      "point,control.stress,configuration.generate.phi,replica,replicas,job_id,state,strain,"
      "stopped,error,eta_r_mean,eta_r_std_error,eta_r_drift,shear_stress_mean,"
      "shear_stress_std_error,shear_rate_mean\n";
  std::string table = head;
  std::string plain = "phi,eta_r,eta_r_se\n";
  int point = 0;
  for (double phi : {0.45, 0.5, 0.55, 0.58})
    for (double stress : {1.0, 10.0}) {
      const double eta = std::pow(1 - phi / (stress < 5 ? 0.64 : 0.6), -2), se = 0.03 * eta;
      char row[400];
      std::snprintf(row, sizeof row, "%d,%g,%g,0,,j-%06d,completed,3,,,%.17g,%.17g,0,%g,0.01,%.17g\n",
                    point, stress, phi, point + 1, eta, se, stress, stress < 5 ? 0.1 : 1.0);
      table += row;
      if (stress < 5) {
        std::snprintf(row, sizeof row, "%g,%.17g,%.17g\n", phi, eta, se);
        plain += row;
      }
      ++point;
    }
  table += "8,1,0.6,0,,j-000009,failed,0.1,,\"diverged, at step 3\",,,,,,\n";
  table += "9,1,0.62,0,,j-000010,running,0.1,,,50,,,,,\n";
  write("table.csv", table);
  write("plain.csv", plain);
  const Outcome t = lfdem("fit-jamming table.csv --stress-min 0.5 --stress-max 2");
  ASSERT_EQ(t.status, 0) << t.err;
  const Outcome p = lfdem("fit-jamming plain.csv");
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_NEAR(std::stod(t.out.substr(8)), 0.64, 1e-6) << t.out;
  EXPECT_EQ(t.out.substr(0, 30), p.out.substr(0, 30));
  EXPECT_NE(t.out.find("4 points, sweep table, measured stress in [0.5, 2]"), std::string::npos)
      << t.out;
  EXPECT_NE(t.out.find("weights se"), std::string::npos);
  // The high-stress rows by their measured rate (1 here, 0.1 for the others).
  const Outcome r = lfdem("fit-jamming table.csv --rate-min 0.5 --rate-max 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NEAR(std::stod(r.out.substr(8)), 0.6, 1e-6) << r.out;
  const Outcome none = lfdem("fit-jamming table.csv --stress-min 20 --stress-max 30");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("no fitted row"), std::string::npos) << none.err;
  const Outcome both = lfdem("fit-jamming table.csv --stress-min 1 --rate-max 3");
  EXPECT_EQ(both.status, 2);
  EXPECT_NE(both.err.find("not both"), std::string::npos) << both.err;
  const Outcome unweighted = lfdem("fit-jamming table.csv --stress-max 2 --weights none");
  ASSERT_EQ(unweighted.status, 0) << unweighted.err;
  EXPECT_NE(unweighted.out.find("weights none"), std::string::npos);
  const Outcome free = lfdem("fit-jamming plain.csv --exponent fit");
  ASSERT_EQ(free.status, 0) << free.err;
  EXPECT_NE(free.out.find("alpha = 2.0000"), std::string::npos) << free.out;
  EXPECT_EQ(lfdem("fit-jamming plain.csv --exponent two").status, 2);
  EXPECT_EQ(lfdem("fit-jamming plain.csv --stress-min 1").status, 2);
}

// lfdem fit-wyart-cates on flow curves drawn from a known law recovers its four parameters.
TEST_F(Cli, FitWyartCatesRecoversAKnownLaw) {
  std::string text = "phi,sigma,eta_r,eta_r_se\n";
  for (double phi : {0.46, 0.5, 0.54, 0.56})
    for (double sigma : {0.1, 0.5, 1.0, 2.0, 5.0, 20.0, 100.0}) {
      const double f = std::exp(-std::pow(2.0 / sigma, 1.2));
      const double eta = std::pow(1 - phi / (f * 0.58 + (1 - f) * 0.64), -2);
      char row[200];
      std::snprintf(row, sizeof row, "%g,%g,%.17g,%.17g\n", phi, sigma, eta, 0.02 * eta);
      text += row;
    }
  write("wc.csv", text);
  const Outcome o = lfdem("fit-wyart-cates wc.csv");
  ASSERT_EQ(o.status, 0) << o.err;
  auto value = [&](const std::string& name) {
    const auto at = o.out.find("\n" + name + " ");
    EXPECT_NE(at, std::string::npos) << name << " in " << o.out;
    return std::stod(o.out.substr(o.out.find('=', at) + 1));
  };
  EXPECT_NEAR(value("phi_j0"), 0.64, 1e-5);
  EXPECT_NEAR(value("phi_jmu"), 0.58, 1e-5);
  EXPECT_NEAR(value("sigma_star"), 2.0, 1e-3);
  EXPECT_NEAR(value("beta"), 1.2, 1e-3);
  write("few.csv", "phi,sigma,eta_r\n0.5,1,20\n0.5,2,30\n");
  const Outcome few = lfdem("fit-wyart-cates few.csv");
  EXPECT_EQ(few.status, 2);
  EXPECT_NE(few.err.find("at least 5 points"), std::string::npos) << few.err;
  write("bad.csv", "phi,sigma,eta_r\n0.5,1,20\n0.5,-2,30\n0.5,1,20\n0.5,1,20\n0.5,1,20\n");
  const Outcome bad = lfdem("fit-wyart-cates bad.csv");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad.csv:3: column sigma"), std::string::npos) << bad.err;
}

// A cheap system whose eta_r converges to a few per cent within a few strain units.
json until_spec(double rel_error, double max_strain) {
  return json{{"configuration",
               {{"generate",
                 {{"particles", 30}, {"phi", 0.3}, {"size_ratio", 1.4}, {"large_fraction", 0.5},
                  {"seed", 3}}}}},
              {"control", {{"stress", 1.0}}},
              {"strain", 1.0},
              {"until", {{"rel_error", rel_error}, {"max_strain", max_strain}}},
              {"output", {{"every_strain", 0.1}}},
              {"analysis", {{"discard_strain", 0.2}}}};
}

// strain and eta_r columns of a timeseries.csv (columns 0 and 4 in sample_columns order).
void read_strain_eta(const fs::path& csv_path, std::vector<double>& strain, std::vector<double>& eta) {
  std::ifstream csv(csv_path);
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.rfind("strain,time,shear_rate,shear_stress,eta_r,", 0), 0u) << line;
  while (std::getline(csv, line)) {
    std::stringstream cells(line);
    std::string cell;
    for (int c = 0; c < 5 && std::getline(cells, cell, ','); ++c) {
      if (c == 0) strain.push_back(std::stod(cell));
      if (c == 4) eta.push_back(std::stod(cell));
    }
  }
}

// The rows end at the first one where the stopping rule says `expected`.
void expect_stops_at_first_point(const json& spec, const fs::path& csv,
                                 lfdem::analysis::StopDecision expected) {
  std::vector<double> strain, eta;
  read_strain_eta(csv, strain, eta);
  ASSERT_GE(strain.size(), 2u);
  lfdem::analysis::StopRule rule;
  rule.strain = spec["strain"].get<double>();
  rule.discard_strain = spec["analysis"]["discard_strain"].get<double>();
  rule.until = lfdem::analysis::Until{spec["until"]["rel_error"].get<double>(),
                                      spec["until"]["max_strain"].get<double>()};
  EXPECT_EQ(lfdem::analysis::decide_stop(rule, strain, eta), expected);
  for (std::size_t n = 1; n < strain.size(); ++n) {
    const std::vector<double> s(strain.begin(), strain.begin() + n), e(eta.begin(), eta.begin() + n);
    ASSERT_EQ(lfdem::analysis::decide_stop(rule, s, e), lfdem::analysis::StopDecision::kContinue)
        << "the rule already stopped at row " << n - 1 << " (strain " << strain[n - 1] << ")";
  }
}

TEST_F(Cli, UntilStopsWhenConvergedBeforeMaxStrain) {
  const json spec = until_spec(0.06, 20.0);
  write("until.json", spec.dump());
  const Outcome r = lfdem("run until.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("stopped: converged at strain"), std::string::npos) << r.err;
  std::vector<double> strain, eta;
  read_strain_eta(dir_ / "out/timeseries.csv", strain, eta);
  ASSERT_FALSE(strain.empty());
  EXPECT_GE(strain.back(), 1.0 - 1e-9);
  EXPECT_LT(strain.back(), 20.0);
  expect_stops_at_first_point(spec, dir_ / "out/timeseries.csv",
                              lfdem::analysis::StopDecision::kConverged);
  // spec.json keeps the spec's strain and the until block.
  const json canonical = json::parse(slurp(dir_ / "out/spec.json"));
  EXPECT_EQ(canonical["strain"], 1.0);
  EXPECT_EQ(canonical["until"]["max_strain"], 20.0);
}

TEST_F(Cli, UntilStopsAtMaxStrainWhenTheErrorIsNotReached) {
  const json spec = until_spec(0.001, 1.5);
  write("until.json", spec.dump());
  const Outcome r = lfdem("run until.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("stopped: max_strain at strain 1.5"), std::string::npos) << r.err;
  std::vector<double> strain, eta;
  read_strain_eta(dir_ / "out/timeseries.csv", strain, eta);
  ASSERT_EQ(strain.size(), 16u);
  EXPECT_NEAR(strain.back(), 1.5, 1e-12);
  expect_stops_at_first_point(spec, dir_ / "out/timeseries.csv",
                              lfdem::analysis::StopDecision::kMaxStrain);
}

TEST_F(Cli, FromJobAndBadUntilAreRefusedBeforeRunning) {
  struct Case {
    std::string field, says;
    json spec;
  };
  json from_job = tiny_spec();
  from_job["configuration"] = {{"from_job", "j-000001"}};
  json no_max = tiny_spec();
  no_max["until"] = {{"rel_error", 0.02}};
  json below = tiny_spec();
  below["until"] = {{"rel_error", 0.02}, {"max_strain", 0.01}};
  const Case cases[] = {{"configuration.from_job", "lfdemd", from_job},
                        {"until.max_strain", "is required", no_max},
                        {"until.max_strain", ">= strain", below}};
  for (const Case& c : cases) {
    write("bad.json", c.spec.dump());
    const Outcome r = lfdem("run bad.json --out badout");
    EXPECT_EQ(r.status, 2) << c.field << ": " << r.err;
    EXPECT_NE(r.err.find("error: " + c.field + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "badout")) << c.field;
  }
}

}  // namespace

// lfdem run --out DIR writes DIR/snapshots.h5 through the run driver: a frame at every
// multiple of output.snapshot_every_strain from 0, without pairs when snapshot_contacts is off;
// a spacing that is not a whole number of rows is refused naming the key.
TEST_F(Cli, RunWritesSnapshotsOnTheirSpacing) {
  json spec = tiny_spec();
  spec["output"]["snapshot_every_strain"] = 0.01;
  spec["output"]["snapshot_contacts"] = false;
  write("spec.json", spec.dump());
  const Outcome r = lfdem("run spec.json --out out");
  ASSERT_EQ(r.status, 0) << r.err;
  auto env = lfdem::store::make_posix_env();
  auto list = lfdem::store::list_snapshots(*env, (dir_ / "out").string());
  ASSERT_TRUE(list.ok()) << list.status().to_string();
  ASSERT_EQ(list->size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR((*list)[k].strain, 0.01 * k, 1e-12);
  auto last = lfdem::store::read_snapshot(*env, (dir_ / "out").string(), 2);
  ASSERT_TRUE(last.ok());
  EXPECT_EQ(last->particles(), 30u);
  EXPECT_EQ(last->pairs(), 0u);
  EXPECT_TRUE(fs::exists(dir_ / "out/snapshots.h5"));

  spec["output"]["snapshot_every_strain"] = 0.0075;
  write("bad.json", spec.dump());
  const Outcome bad = lfdem("run bad.json --out out2");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("output.snapshot_every_strain"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("multiple of output.every_strain"), std::string::npos) << bad.err;
}
