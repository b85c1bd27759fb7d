// Runs the real lfdem binary: generate, run a tiny spec, and reject bad specs by field.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/configuration.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Outcome {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string("lfdem_cli_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }

  Outcome lfdem(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string("cd '") + dir_.string() + "' && '" + LFDEM_BINARY + "' " +
                            args + " >'" + out.string() + "' 2>'" + err.string() + "'";
    const int raw = std::system(cmd.c_str());
    Outcome o;
    o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    o.out = slurp(out);
    o.err = slurp(err);
    return o;
  }

  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }

  // A generated 30-particle configuration and a spec running it to strain 0.02.
  json tiny_spec() {
    const Outcome g = lfdem(
        "generate --particles 30 --phi 0.3 --size-ratio 1.4 --large-fraction 0.5 --seed 2 -o conf.dat");
    EXPECT_EQ(g.status, 0) << g.err;
    return json::parse(R"({"configuration": {"file": "conf.dat"}, "control": {"stress": 5},
                           "strain": 0.02, "output": {"every_strain": 0.005}})");
  }

  fs::path dir_;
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
      {"phi,eta_r\n0.5,20\n0.55,x\n", "bad.csv:3: column eta_r: 'x' is not a number"},
      {"phi,eta_r\n0.5,20\n,40\n", "bad.csv:3: column phi: '' is not a number"},
      {"phi,eta_r\n0.5,20\n0.55,0.5\n", "bad.csv:3: column eta_r: eta_r must be"},
      {"phi,eta_r\n#\n1.5,20\n0.55,30\n", "bad.csv:3: column phi: phi must be"},
      {"phi,eta_r\n0.5,20\n0.55\n", "bad.csv:3: 1 cells, the header has 2"},
      {"phi,eta_r\n0.5,20\n", "bad.csv: at least 2 points"},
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

}  // namespace
