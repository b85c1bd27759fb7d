// lfdem run's provenance, its closing summary and warnings, and the generator's advice when a
// box is too small: the real binary on real files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

#include "lfdem/store/file_attributes.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using lfdem::testing::Outcome;
using lfdem::testing::slurp;

class CliProvenance : public lfdem::testing::LfdemCliTest {
 protected:
  std::map<std::string, std::string> h5_provenance(const fs::path& file) {
    auto read = lfdem::store::read_provenance(file.string());
    EXPECT_TRUE(read.ok()) << file << ": " << read.status().to_string();
    std::map<std::string, std::string> out;
    if (read.ok())
      for (const auto& [k, v] : *read) out[k] = v;
    return out;
  }
};

// 24 particles to strain 0.03, a snapshot at every row; the discard window inside the run.
const char* kSpec = R"({"configuration": {"generate": {"particles": 24, "phi": 0.4, "size_ratio": 1.4,
                        "large_fraction": 0.5, "seed": 3}},
                        "control": {"stress": 2}, "strain": 0.03,
                        "output": {"every_strain": 0.005, "snapshot_every_strain": 0.005},
                        "analysis": {"discard_strain": 0.01}})";

TEST_F(CliProvenance, TwoRunsOfOneSpecGiveOneHashAndOneSeries) {
  write("spec.json", kSpec);
  const Outcome a = lfdem("run spec.json --out a");
  ASSERT_EQ(a.status, 0) << a.err;
  const Outcome b = lfdem("run spec.json --out b");
  ASSERT_EQ(b.status, 0) << b.err;
  const std::string series = slurp(dir_ / "a/timeseries.csv");
  ASSERT_GT(series.size(), 100u);
  EXPECT_EQ(series, slurp(dir_ / "b/timeseries.csv")) << "the same spec and seed gave two series";

  const json pa = json::parse(slurp(dir_ / "a/provenance.json"));
  // ordered_json keeps the file's order of names.
  const nlohmann::ordered_json order = nlohmann::ordered_json::parse(slurp(dir_ / "a/provenance.json"));
  const json pb = json::parse(slurp(dir_ / "b/provenance.json"));
  std::size_t i = 0;
  for (const auto& [name, value] : order.items()) {  // the seven names, in order
    ASSERT_LT(i, std::size(lfdem::store::kProvenanceNames));
    EXPECT_EQ(name, lfdem::store::kProvenanceNames[i++]);
    EXPECT_TRUE(value.is_string()) << name;
  }
  EXPECT_EQ(i, std::size(lfdem::store::kProvenanceNames));
  EXPECT_EQ(pa["spec_hash"], pb["spec_hash"]);
  EXPECT_EQ(pa["spec_hash"].get<std::string>().size(), 16u);
  EXPECT_NE(a.err.find("(spec " + pa["spec_hash"].get<std::string>() + ")"), std::string::npos) << a.err;
  EXPECT_EQ(pa["code_version"], pb["code_version"]);
  EXPECT_EQ(pa["executor"], "lfdem run");
  EXPECT_EQ(pa["job_id"], "");
  EXPECT_FALSE(pa["host"].get<std::string>().empty());
  EXPECT_EQ(pa["started_at"].get<std::string>().size(), 20u) << pa;  // 2026-12-23T22:15:04Z
  EXPECT_EQ(pa["finished_at"].get<std::string>().size(), 20u) << pa;
  // The build's version is the one --version prints: "lfdem 0.1.0 (git ...": the release leads.
  const Outcome v = lfdem("--version");
  const std::string release = v.out.substr(6, v.out.find(' ', 6) - 6);
  EXPECT_EQ(pa["code_version"].get<std::string>().rfind(release, 0), 0u) << pa << v.out;

  // snapshots.h5 carries the same provenance as root attributes.
  auto snap = h5_provenance(dir_ / "a/snapshots.h5");
  EXPECT_EQ(snap["spec_hash"], pa["spec_hash"].get<std::string>());
  EXPECT_EQ(snap["code_version"], pa["code_version"].get<std::string>());
  EXPECT_EQ(snap["executor"], "lfdem run");
  EXPECT_EQ(snap["finished_at"].size(), 20u);
  EXPECT_EQ(snap.size(), std::size(lfdem::store::kProvenanceNames));
}

TEST_F(CliProvenance, RunEndsWithASummaryAndShowsAnEta) {
  write("spec.json", kSpec);
  const Outcome r = lfdem("run spec.json --out o");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("  ETA "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("summary: 7 rows to strain 0.03, "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" steps, wall "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("steady state (strain >= 0.01, "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("  eta_r "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("  N1 "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("warning:"), std::string::npos) << r.err;
}

TEST_F(CliProvenance, ADiscardWindowBeyondTheRunIsSaidAtTheStart) {
  json spec = json::parse(kSpec);
  spec.erase("analysis");  // discard_strain 5 by default, the run ends at 0.03
  write("spec.json", spec.dump());
  const Outcome r = lfdem("run spec.json --out o");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string warning =
      "warning: analysis.discard_strain (5) >= the run's strain (0.03): every row falls in the "
      "discarded transient and the result will have no steady-state estimate; lower "
      "analysis.discard_strain or run longer\n";
  const auto at = r.err.find(warning);
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_LT(at, r.err.find("running to strain")) << "said before the run, not after";
  EXPECT_NE(r.err.find("steady state: no row at strain >= analysis.discard_strain (5)"),
            std::string::npos)
      << r.err;
}

TEST_F(CliProvenance, ABoxTooSmallSaysTheSmallestParticleCountThatFits) {
  const Outcome small = lfdem("generate --particles 4 --phi 0.3 --size-ratio 3 -o c.dat");
  ASSERT_EQ(small.status, 2) << small.err;
  const std::string says = "; the smallest that fits is ";
  const auto at = small.err.find(says);
  ASSERT_NE(at, std::string::npos) << small.err;
  const int n = std::stoi(small.err.substr(at + says.size()));
  ASSERT_GT(n, 4);
  EXPECT_EQ(lfdem("generate --particles " + std::to_string(n) + " --phi 0.3 --size-ratio 3 -o ok.dat").status, 0);
  EXPECT_EQ(lfdem("generate --particles " + std::to_string(n - 1) + " --phi 0.3 --size-ratio 3 -o no.dat").status, 2);
}

}  // namespace
