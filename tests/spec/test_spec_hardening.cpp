// Issue 9 at the spec library: configuration files read within bounds and never quoted, the
// file policy of SpecParseOptions, configuration.inline, the ranges a run can meet, and the
// {field, reason} value that validation hands on unchanged.
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "lfdem/bounded_file.hpp"
#include "lfdem/run_spec.hpp"
#include "minimal_spec.hpp"

namespace lfdem {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using spec_test::minimal;

std::string configuration_text() {
  GenerateParams g;
  g.particles = 30;
  g.phi = 0.4;
  g.size_ratio = 1.4;
  std::ostringstream out;
  write_text_configuration(out, generate_bidisperse(g).value());
  return out.str();
}

Error error_of(const json& d, const SpecParseOptions& opts = {}) {
  const Result<RunSpec> r = parse_run_spec(d, opts);
  EXPECT_FALSE(r.ok()) << d.dump().substr(0, 200);
  return r.error();
}

class SpecFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lfdem-spec-hardening-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "root");
  }
  void TearDown() override { fs::remove_all(dir_); }
  json with_file(const std::string& path) const {
    json d = minimal();
    d["configuration"] = {{"file", path}};
    return d;
  }
  fs::path dir_;
};

TEST_F(SpecFiles, DevZeroAndFifosAreRefusedWithoutBeingRead) {
  EXPECT_EQ(error_of(with_file("/dev/zero")).reason.find("is not a regular file"), 0u);
  ASSERT_EQ(mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  const Error e = error_of(with_file((dir_ / "fifo").string()));
  EXPECT_EQ(e.field, "configuration.file");
  EXPECT_NE(e.reason.find("is not a regular file"), std::string::npos) << e.message();
}

TEST_F(SpecFiles, MessagesGiveTheLineAndReasonButNeverTheContent) {
  std::ofstream(dir_ / "a.dat") << "# SECRET=abc123\n";
  std::ofstream(dir_ / "b.dat") << "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 1 1 0.1 10 10 10 0.05 0.05 0\n"
                                << "1 1 1 1\nSECRET=abc123 2 2 1\n";
  for (const char* name : {"a.dat", "b.dat"}) {
    const Error e = error_of(with_file((dir_ / name).string()));
    EXPECT_EQ(e.message().find("abc123"), std::string::npos) << e.message();
    EXPECT_NE(e.reason.find("line "), std::string::npos) << e.message();
  }
  json d = minimal();
  d["configuration"] = {{"inline", "# SECRET=abc123\n"}};
  const Error e = error_of(d);
  EXPECT_EQ(e.field, "configuration.inline");
  EXPECT_EQ(e.message().find("abc123"), std::string::npos) << e.message();
  EXPECT_NE(e.reason.find("line 1"), std::string::npos) << e.message();
}

TEST_F(SpecFiles, RestrictedFilesNeedARootAndStayInsideIt) {
  std::ofstream(dir_ / "root" / "good.dat") << configuration_text();
  std::ofstream(dir_ / "outside.dat") << configuration_text();
  fs::create_symlink(dir_ / "outside.dat", dir_ / "root" / "link.dat");
  SpecParseOptions none;
  none.restrict_files = true;
  const Error no_root = error_of(with_file((dir_ / "root" / "good.dat").string()), none);
  EXPECT_EQ(no_root.field, "configuration.file");
  EXPECT_NE(no_root.reason.find("--config-root"), std::string::npos);
  EXPECT_EQ(error_of(with_file("/nonexistent"), none).message(), no_root.message());

  SpecParseOptions rooted = none;
  rooted.file_root = (dir_ / "root").string();
  EXPECT_TRUE(parse_run_spec(with_file((dir_ / "root" / "good.dat").string()), rooted).ok());
  const Error outside = error_of(with_file((dir_ / "outside.dat").string()), rooted);
  for (const std::string p : {(dir_ / "root" / "link.dat").string(), std::string("/etc/shadow"),
                              (dir_ / "root" / ".." / "outside.dat").string(),
                              (dir_ / "missing.dat").string(), std::string("/dev/zero")})
    EXPECT_EQ(error_of(with_file(p), rooted).message(), outside.message()) << p;
  // Unrestricted (the lfdem command), the same file outside is read.
  EXPECT_TRUE(parse_run_spec(with_file((dir_ / "outside.dat").string())).ok());
}

TEST_F(SpecFiles, AFileLargerThanTheBoundIsRefused) {
  { std::ofstream big(dir_ / "big.dat"); }
  fs::resize_file(dir_ / "big.dat", kMaxConfigurationBytes + 1);
  const Error e = error_of(with_file((dir_ / "big.dat").string()));
  EXPECT_NE(e.reason.find("is larger than"), std::string::npos) << e.message();
  const BoundedRead small = read_bounded_regular_file((dir_ / "big.dat").string(), 10);
  EXPECT_FALSE(small.ok);
  EXPECT_TRUE(small.content.empty());
}

TEST(SpecInline, ParsesRoundTripsAndHashesByContent) {
  const std::string text = configuration_text();
  json d = minimal();
  d["configuration"] = {{"inline", text}};
  const Result<RunSpec> r = parse_run_spec(d);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->configuration.kind, ConfigurationSource::Kind::Inline);
  EXPECT_EQ(r->canonical["configuration"]["inline"], text);
  const Result<RunSpec> again = parse_run_spec(r->canonical);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(spec_hash(*again), spec_hash(*r));
  const Result<Configuration> c = build_configuration(*r);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->size(), 30);
  d["configuration"]["inline"] = text + "\n";  // the same particles, other bytes
  EXPECT_TRUE(parse_run_spec(d).ok());
  d["configuration"] = {{"inline", text}, {"generate", minimal()["configuration"]["generate"]}};
  EXPECT_EQ(error_of(d).field, "configuration");
}

TEST(SpecRanges, RunsThatCouldNeverFinishAreRefused) {
  struct Case {
    std::function<void(json&)> edit;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](json& d) { d["strain"] = 1e300; }, "strain"},
      {[](json& d) { d["strain"] = kMaxStrain * 1.01; }, "strain"},
      {[](json& d) { d["output"] = {{"every_strain", 1e-12}}; }, "output.every_strain"},
      {[](json& d) { d["strain"] = 1000; d["output"] = {{"every_strain", 1e-4}}; },
       "output.every_strain"},
      {[](json& d) { d["integrator"] = {{"fixed_dt", 1e-300}}; }, "integrator.fixed_dt"},
      {[](json& d) { d["integrator"] = {{"fixed_dt", 10.0}}; }, "integrator.fixed_dt"},
      {[](json& d) { d["until"] = {{"rel_error", 0.1}, {"max_strain", 1e300}}; }, "until.max_strain"},
      {[](json& d) { d["until"] = {{"rel_error", 0.1}, {"max_strain", 2000}};
                     d["output"] = {{"every_strain", 1e-3}}; }, "output.every_strain"},
      {[](json& d) { d["output"] = {{"checkpoint_every_strain", 1e-9}}; },
       "output.checkpoint_every_strain"},
      // Controls where the strain per step is too small to reach an output point (issue 14).
      {[](json& d) { d["control"] = {{"rate", 1e-8}}; }, "control.rate"},
      {[](json& d) { d["control"] = {{"rate", 1e-300}}; }, "control.rate"},
      {[](json& d) { d["control"] = {{"stress", 1e-8}}; }, "control.stress"},
      {[](json& d) { d["control"] = {{"stress", 1e300}}; }, "control.stress"},
  };
  for (const Case& c : cases) {
    json d = minimal();
    c.edit(d);
    const Error e = error_of(d);
    EXPECT_EQ(e.field, c.field) << e.message() << " for " << d.dump();
  }
  // The limits themselves are accepted.
  json d = minimal();
  d["strain"] = kMaxStrain;
  d["output"] = {{"every_strain", kMaxStrain / kMaxRowsPerRun}, {"checkpoint_every_strain", 1}};
  EXPECT_TRUE(parse_run_spec(d).ok()) << parse_run_spec(d).error().message();
  d = minimal();
  d["integrator"] = {{"fixed_dt", kMinFixedDt}};
  EXPECT_TRUE(parse_run_spec(d).ok());
  for (const double v : {kMinControlValue, kMaxControlValue}) {
    d = minimal();
    d["control"] = {{"rate", v}};
    EXPECT_TRUE(parse_run_spec(d).ok()) << parse_run_spec(d).error().message();
  }
  d = minimal();
  d["control"] = {{"rate", 1e-8}};
  EXPECT_NE(error_of(d).reason.find("cannot progress"), std::string::npos) << error_of(d).reason;
}

TEST(SpecRanges, TheParticleLimitIsTheRealOneAndTheCountIsQuotedExactly) {
  json d = minimal();
  d["configuration"]["generate"]["particles"] = 1099511627776LL;  // 2^40
  const Error e = error_of(d);
  EXPECT_EQ(e.field, "configuration.generate.particles");
  EXPECT_NE(e.reason.find("(got 1099511627776)"), std::string::npos) << e.message();
  EXPECT_NE(e.reason.find("[2, " + std::to_string(max_particles()) + "]"), std::string::npos);
  EXPECT_LE(max_particles(), kMaxParticlesCeiling);
  EXPECT_GE(max_particles(), 2);
  d["configuration"]["generate"]["particles"] = max_particles() + 1;
  EXPECT_EQ(error_of(d).field, "configuration.generate.particles");
}

TEST(SpecErrors, ValidationErrorsKeepFieldAndReasonApart) {
  // A field whose reason holds spaces and dots, and check()'s message for the same rule:
  // the value is passed on, not rebuilt by splitting text.
  json d = minimal();
  d["model"] = {{"lub_regularization", -1}};
  const Error e = error_of(d);
  EXPECT_EQ(e.field, "model.lub_regularization");
  EXPECT_EQ(e.reason, "must be > 0 (got -1)");
  RunConfig cfg;
  cfg.model.lub_regularization = -1;
  ASSERT_FALSE(check(cfg).ok());
  EXPECT_EQ(check(cfg).error().field, e.field);
  EXPECT_EQ(check(cfg).message(), e.message());
}

TEST(SpecDefaults, TheSpecDefaultsAreTheNamedConstants) {
  const Result<RunSpec> r = parse_run_spec(minimal());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->canonical["output"]["checkpoint_every_strain"], kDefaultCheckpointEveryStrain);
  EXPECT_EQ(r->canonical["analysis"]["discard_strain"], kDefaultDiscardStrain);
}

TEST(SpecModelKeys, EveryModelKeyIsReadAndWrittenBack) {
  // Each key of the canonical model block, changed, parses back to the same canonical value:
  // the reader and the writer share one key list.
  const Result<RunSpec> base = parse_run_spec(minimal());
  ASSERT_TRUE(base.ok());
  const json model = base->canonical["model"];
  EXPECT_EQ(model.size(), 10u);
  for (const auto& item : model.items()) {
    json d = minimal();
    json v = item.value();
    if (v.is_number()) v = v.get<double>() * 1.5 + 0.25;
    else if (item.key() == "lubrication") v = "normal";
    else v = "YH";
    d["model"] = {{item.key(), v}};
    const Result<RunSpec> r = parse_run_spec(d);
    ASSERT_TRUE(r.ok()) << item.key() << ": " << r.error().message();
    EXPECT_EQ(r->canonical["model"][item.key()], v) << item.key();
    EXPECT_NE(spec_hash(*r), spec_hash(*base)) << item.key();
  }
  json d = minimal();
  d["model"] = {{"stiffness", 1}};
  const Error e = error_of(d);
  EXPECT_EQ(e.field, "model.stiffness");
  for (const auto& item : model.items())
    EXPECT_NE(e.reason.find(item.key()), std::string::npos) << item.key();
}

}  // namespace
}  // namespace lfdem
