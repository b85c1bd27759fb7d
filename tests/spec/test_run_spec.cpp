// The run spec: defaults, canonical form and hash, file configurations, and rejections that
// name the offending field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "../shared_data.hpp"
#include "lfdem/run_spec.hpp"
#include "minimal_spec.hpp"

namespace lfdem {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using spec_test::minimal;

RunSpec parse_ok(const json& doc, const SpecParseOptions& opts = {}) {
  const Result<RunSpec> r = parse_run_spec(doc, opts);
  EXPECT_TRUE(r.ok()) << r.error().message();
  return r.ok() ? *r : RunSpec{};
}

TEST(RunSpec, DefaultsFilledIn) {
  const RunSpec s = parse_ok(minimal());
  EXPECT_EQ(s.configuration.kind, ConfigurationSource::Kind::Generate);
  EXPECT_EQ(s.configuration.generate.particles, 30);
  EXPECT_EQ(s.configuration.generate.seed, 9u);
  EXPECT_EQ(s.run.seed, 9u);  // the generate seed when no top-level seed
  EXPECT_EQ(s.run.control.mode, ControlMode::Stress);
  EXPECT_DOUBLE_EQ(s.run.control.value, 2.0);
  EXPECT_DOUBLE_EQ(s.run.target_strain, 0.5);
  EXPECT_DOUBLE_EQ(s.run.model.kn, default_kn(s.run.control));
  EXPECT_DOUBLE_EQ(s.run.model.kt, s.run.model.kn / 2);
  EXPECT_EQ(s.run.model.lubrication, LubricationModel::Tangential);
  EXPECT_EQ(s.run.integrator.scheme, IntegrationScheme::PredictorCorrector);
  EXPECT_DOUBLE_EQ(s.run.integrator.disp_max, 1e-3);
  EXPECT_DOUBLE_EQ(s.run.output.every_strain, 0.01);
  EXPECT_DOUBLE_EQ(s.checkpoint_every_strain, 1.0);
  EXPECT_DOUBLE_EQ(s.discard_strain, 5.0);
  EXPECT_EQ(s.canonical["model"]["kn"], s.run.model.kn);
  EXPECT_EQ(s.canonical["seed"], 9u);
}

TEST(RunSpec, StiffnessRules) {
  json d = minimal();
  d["control"] = {{"stress", 100.0}};
  EXPECT_DOUBLE_EQ(parse_ok(d).run.model.kn, 50000);
  d["model"] = {{"kn", 3000}};
  const RunSpec s = parse_ok(d);
  EXPECT_DOUBLE_EQ(s.run.model.kn, 3000);
  EXPECT_DOUBLE_EQ(s.run.model.kt, 1500);
  d["model"] = {{"kn", 3000}, {"kt", 10}, {"rotlet_stress", "YH"}, {"lubrication", "normal"}};
  const RunSpec t = parse_ok(d);
  EXPECT_DOUBLE_EQ(t.run.model.kt, 10);
  EXPECT_EQ(t.run.model.rotlet_stress, RotletStressCoefficient::YH);
  EXPECT_EQ(t.run.model.lubrication, LubricationModel::Normal);
}

TEST(RunSpec, RateControlFixedDtAndSeed) {
  json d = minimal();
  d["control"] = {{"rate", 0.5}};
  d["integrator"] = {{"scheme", "euler"}, {"fixed_dt", 1e-4}};
  d["seed"] = 77;
  const RunSpec s = parse_ok(d);
  EXPECT_EQ(s.run.control.mode, ControlMode::Rate);
  EXPECT_EQ(s.run.integrator.scheme, IntegrationScheme::Euler);
  EXPECT_DOUBLE_EQ(s.run.integrator.fixed_dt, 1e-4);
  EXPECT_EQ(s.run.seed, 77u);
  EXPECT_FALSE(s.canonical["integrator"].contains("disp_max"));
}

TEST(RunSpec, CanonicalIsAFixedPointAndHashIsStable) {
  json d = minimal();
  d["name"] = "my run";
  SpecParseOptions opts;
  opts.extra_top_level_keys = {"name", "priority"};
  const RunSpec a = parse_ok(d, opts);
  EXPECT_FALSE(a.canonical.contains("name"));
  const RunSpec b = parse_ok(a.canonical);
  EXPECT_EQ(a.canonical, b.canonical);
  EXPECT_EQ(spec_hash(a), spec_hash(b));
  EXPECT_EQ(spec_hash(a).size(), 16u);
  // Same physics, spelled out: same hash. Different physics: different hash.
  json explicit_doc = minimal();
  explicit_doc["model"] = {{"friction", 1.0}};
  EXPECT_EQ(spec_hash(parse_ok(explicit_doc)), spec_hash(a));
  json other = minimal();
  other["strain"] = 0.6;
  EXPECT_NE(spec_hash(parse_ok(other)), spec_hash(a));
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
}

TEST(RunSpec, ExtraKeysOnlyWhenAllowed) {
  json d = minimal();
  d["priority"] = 3;
  const Result<RunSpec> r = parse_run_spec(d);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "priority");
  SpecParseOptions opts;
  opts.extra_top_level_keys = {"priority"};
  EXPECT_TRUE(parse_run_spec(d, opts).ok());
}

struct Rejection {
  std::string field;
  std::function<void(json&)> spoil;
};

TEST(RunSpec, EveryRejectionNamesTheField) {
  const Rejection cases[] = {
      {"spec", [](json& d) { d = json::array(); }},
      {"bogus", [](json& d) { d["bogus"] = 1; }},
      {"configuration", [](json& d) { d.erase("configuration"); }},
      {"configuration", [](json& d) { d["configuration"]["file"] = "x.dat"; }},
      {"configuration", [](json& d) { d["configuration"] = json::object(); }},
      {"configuration.extra", [](json& d) { d["configuration"]["extra"] = 1; }},
      {"configuration.generate.particles", [](json& d) { d["configuration"]["generate"]["particles"] = 1; }},
      {"configuration.generate.particles", [](json& d) { d["configuration"]["generate"]["particles"] = 30.5; }},
      {"configuration.generate.particles", [](json& d) { d["configuration"]["generate"].erase("particles"); }},
      {"configuration.generate.phi", [](json& d) { d["configuration"]["generate"]["phi"] = 0.75; }},
      {"configuration.generate.phi", [](json& d) { d["configuration"]["generate"]["phi"] = "0.5"; }},
      {"configuration.generate.size_ratio", [](json& d) { d["configuration"]["generate"]["size_ratio"] = 0.5; }},
      {"configuration.generate.large_fraction", [](json& d) { d["configuration"]["generate"]["large_fraction"] = 2; }},
      {"configuration.generate.seed", [](json& d) { d["configuration"]["generate"]["seed"] = -1; }},
      {"configuration.generate.typo", [](json& d) { d["configuration"]["generate"]["typo"] = 1; }},
      {"configuration.file", [](json& d) { d["configuration"] = {{"file", 3}}; }},
      {"configuration.file", [](json& d) { d["configuration"] = {{"file", "/nonexistent/c.dat"}}; }},
      {"control", [](json& d) { d.erase("control"); }},
      {"control", [](json& d) { d["control"] = {{"stress", 1}, {"rate", 1}}; }},
      {"control", [](json& d) { d["control"] = json::object(); }},
      {"control", [](json& d) { d["control"] = 5; }},
      {"control.stress", [](json& d) { d["control"] = {{"stress", -1}}; }},
      {"control.rate", [](json& d) { d["control"] = {{"rate", 0}}; }},
      {"control.strain", [](json& d) { d["control"]["strain"] = 1; }},
      {"strain", [](json& d) { d.erase("strain"); }},
      {"strain", [](json& d) { d["strain"] = 0; }},
      {"strain", [](json& d) { d["strain"] = true; }},
      {"seed", [](json& d) { d["seed"] = 1.5; }},
      {"model", [](json& d) { d["model"] = json::array(); }},
      {"model.kn", [](json& d) { d["model"] = {{"kn", -1}}; }},
      {"model.kt", [](json& d) { d["model"] = {{"kt", -1}}; }},
      {"model.friction", [](json& d) { d["model"] = {{"friction", -0.5}}; }},
      {"model.debye_length", [](json& d) { d["model"] = {{"debye_length", -1}}; }},
      {"model.lubrication", [](json& d) { d["model"] = {{"lubrication", "full"}}; }},
      {"model.lubrication", [](json& d) { d["model"] = {{"lubrication", 2}}; }},
      {"model.lub_regularization", [](json& d) { d["model"] = {{"lub_regularization", 0}}; }},
      {"model.lub_max_gap", [](json& d) { d["model"] = {{"lub_max_gap", -1}}; }},
      {"model.contact_relaxation_time", [](json& d) { d["model"] = {{"contact_relaxation_time", -1}}; }},
      {"model.drag", [](json& d) { d["model"] = {{"drag", 0}}; }},
      {"model.rotlet_stress", [](json& d) { d["model"] = {{"rotlet_stress", "ym"}}; }},
      {"model.repulsion_amplitude", [](json& d) { d["model"] = {{"repulsion_amplitude", 1}}; }},
      {"integrator", [](json& d) { d["integrator"] = {{"disp_max", 1e-3}, {"fixed_dt", 1e-4}}; }},
      {"integrator.scheme", [](json& d) { d["integrator"] = {{"scheme", "rk4"}}; }},
      {"integrator.disp_max", [](json& d) { d["integrator"] = {{"disp_max", 0}}; }},
      {"integrator.fixed_dt", [](json& d) { d["integrator"] = {{"fixed_dt", 0}}; }},
      {"integrator.dt", [](json& d) { d["integrator"] = {{"dt", 1e-4}}; }},
      {"output.every_strain", [](json& d) { d["output"] = {{"every_strain", 0}}; }},
      {"output.checkpoint_every_strain", [](json& d) { d["output"] = {{"checkpoint_every_strain", -1}}; }},
      {"output.par", [](json& d) { d["output"] = {{"par", true}}; }},
      {"analysis.discard_strain", [](json& d) { d["analysis"] = {{"discard_strain", -1}}; }},
      {"analysis.window", [](json& d) { d["analysis"] = {{"window", 1}}; }},
  };
  for (const Rejection& c : cases) {
    json d = minimal();
    c.spoil(d);
    const Result<RunSpec> r = parse_run_spec(d);
    ASSERT_FALSE(r.ok()) << "accepted: " << d.dump();
    EXPECT_EQ(r.error().field, c.field) << r.error().message() << "\n  for " << d.dump();
    EXPECT_EQ(r.error().message().rfind(c.field + " ", 0), 0u) << r.error().message();
    EXPECT_FALSE(r.error().reason.empty());
  }
}

TEST(RunSpec, InvalidJsonText) {
  const Result<RunSpec> r = parse_run_spec_text("{\"strain\": ");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "spec");
}

class SpecFiles : public ::testing::Test {
 protected:
  // A directory of each test's own: ctest runs the tests as processes of their own, two at a
  // time, and one test's SetUp once removed the shared directory under another.
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("lfdem_spec_test_" + std::string(info->name()) + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "confs");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  fs::path dir_;
};

TEST_F(SpecFiles, RelativeFileResolvesAgainstTheSpecDirectory) {
  write(dir_ / "confs/ok.dat",
        "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 2 0 0.01 10 10 10 0.01 0 0\n1 1 1 1\n5 5 5 1\n");
  json d = minimal();
  d["configuration"] = {{"file", "confs/ok.dat"}};
  write(dir_ / "spec.json", d.dump());
  const Result<RunSpec> r = load_run_spec_file((dir_ / "spec.json").string());
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->configuration.file, (dir_ / "confs/ok.dat").lexically_normal().string());
  EXPECT_EQ(r->run.seed, 1u);
  const Result<Configuration> c = build_configuration(*r);
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c->size(), 2);
}

TEST_F(SpecFiles, BadConfigurationFilesAreRejectedAtParseTime) {
  write(dir_ / "overlap.dat",
        "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 2 0 0.01 10 10 10 0.01 0 0\n1 1 1 1\n2 1 1 1\n");
  write(dir_ / "short.dat", "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 2 0 0.01 10 10 10 0.01 0 0\n1 1 1 1\n");
  for (const std::string name : {"overlap.dat", "short.dat", "missing.dat"}) {
    json d = minimal();
    d["configuration"] = {{"file", name}};
    SpecParseOptions opts;
    opts.base_dir = dir_.string();
    const Result<RunSpec> r = parse_run_spec(d, opts);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(r.error().field, "configuration.file") << r.error().message();
    EXPECT_NE(r.error().message().find(name), std::string::npos) << r.error().message();
  }
}

// configuration.file is the spec's own path made absolute and lexically normal: symbolic links
// on the way are kept, not resolved, so the path is compared as written and the file by
// identity (a symlinked ../shared once failed a comparison against weakly_canonical).
void expect_names(const std::string& parsed, const fs::path& spec_file, const std::string& relative,
                  const fs::path& file) {
  EXPECT_EQ(fs::path(parsed), (fs::absolute(spec_file).parent_path() / relative).lexically_normal());
  EXPECT_TRUE(fs::equivalent(parsed, file)) << parsed << " is not " << file;
}

TEST_F(SpecFiles, SymlinkedDirectoryIsKeptInThePath) {
  fs::create_directories(dir_ / "real");
  fs::create_directories(dir_ / "clone/tests");
  write(dir_ / "real/conf.dat",
        "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 2 0 0.01 10 10 10 0.01 0 0\n1 1 1 1\n5 5 5 1\n");
  fs::create_directory_symlink(dir_ / "real", dir_ / "shared");
  json d = minimal();
  d["configuration"] = {{"file", "../../shared/conf.dat"}};
  write(dir_ / "clone/tests/spec.json", d.dump());
  const Result<RunSpec> r = load_run_spec_file((dir_ / "clone/tests/spec.json").string());
  ASSERT_TRUE(r.ok()) << r.error().message();
  expect_names(r->configuration.file, dir_ / "clone/tests/spec.json", "../../shared/conf.dat",
               dir_ / "shared/conf.dat");
}

TEST(RunSpec, ReferenceRegressionSpecParses) {
  const fs::path spec = fs::path(LFDEM_SOURCE_DIR) / "tests/data/lfdem_check_stress5.json";
  const fs::path conf =
      lfdem::testing::shared_dir() / "reference/lfdem-check/D3N200VF0.45Bidi1.4_0.5Cubic_1.dat";
  LFDEM_REQUIRE_SHARED_FILE(conf);
  const Result<RunSpec> r = load_run_spec_file(spec.string());
  ASSERT_TRUE(r.ok()) << r.error().message();
  const RunSpec& s = *r;
  const json written = json::parse(std::ifstream(spec));
  expect_names(s.configuration.file, spec, written["configuration"]["file"].get<std::string>(), conf);
  EXPECT_DOUBLE_EQ(s.run.control.value, 5);
  EXPECT_DOUBLE_EQ(s.run.model.kn, 5000);
  EXPECT_DOUBLE_EQ(s.run.model.kt, 2500);
  EXPECT_DOUBLE_EQ(s.run.model.debye_length, 0.02);
  EXPECT_DOUBLE_EQ(s.run.model.contact_relaxation_time, 2e-3);
  EXPECT_DOUBLE_EQ(s.run.model.drag, 1e-8);
  EXPECT_DOUBLE_EQ(s.run.target_strain, 0.01);
  EXPECT_DOUBLE_EQ(s.run.output.every_strain, 0.001);
  const Result<Configuration> c = build_configuration(s);
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c->size(), 200);
}

// The spec's generate block must reach the generator field by field: the configuration built
// from minimal() (30 particles, phi 0.4, size ratio 1.4, large fraction 0.5, seed 9) is checked
// against those numbers as written here, not against the parsed spec.
TEST(RunSpec, GeneratedConfigurationFollowsTheSpec) {
  const Result<Configuration> c = build_configuration(parse_ok(minimal()));
  ASSERT_TRUE(c.ok()) << c.error().message();
  const Configuration& conf = *c;
  ASSERT_EQ(conf.size(), 30);
  EXPECT_EQ(check_configuration(conf), "");
  const double small = *std::min_element(conf.radii.begin(), conf.radii.end());
  const double large = *std::max_element(conf.radii.begin(), conf.radii.end());
  EXPECT_NEAR(large / small, 1.4, 1e-12);
  double solid = 0, large_solid = 0;
  for (double a : conf.radii) {
    solid += 4.0 / 3.0 * M_PI * a * a * a;
    if (a == large) large_solid += 4.0 / 3.0 * M_PI * a * a * a;
  }
  const double volume = conf.box[0] * conf.box[1] * conf.box[2];
  EXPECT_NEAR(solid / volume, 0.4, 0.02);
  EXPECT_NEAR(large_solid / solid, 0.5, 0.1);
  // The seed is honoured: the same seed repeats the configuration, another one changes it.
  json other = minimal();
  other["configuration"]["generate"]["seed"] = 10;
  const Result<Configuration> again = build_configuration(parse_ok(minimal()));
  const Result<Configuration> moved = build_configuration(parse_ok(other));
  ASSERT_TRUE(again.ok() && moved.ok());
  EXPECT_EQ(again->positions, conf.positions);
  EXPECT_NE(moved->positions, conf.positions);
}

}  // namespace
}  // namespace lfdem
