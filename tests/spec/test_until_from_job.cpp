// The run spec's "until" block and its "configuration.from_job" source: parsing, the canonical
// form and hash, the stopping rule handed to the runners, and rejections naming the field.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>

#include "lfdem/run_spec.hpp"

namespace lfdem {
namespace {

using nlohmann::json;

json minimal() {
  return json::parse(R"({
    "configuration": {"generate": {"particles": 30, "phi": 0.4, "size_ratio": 1.4,
                                   "large_fraction": 0.5, "seed": 9}},
    "control": {"stress": 2.0},
    "strain": 0.5,
    "analysis": {"discard_strain": 0.1}
  })");
}

RunSpec parse_ok(const json& doc) {
  const Result<RunSpec> r = parse_run_spec(doc);
  EXPECT_TRUE(r.ok()) << r.error().message();
  return r.ok() ? *r : RunSpec{};
}

TEST(RunSpecUntil, AbsentLeavesAFixedStrainRunAndItsHash) {
  const RunSpec s = parse_ok(minimal());
  EXPECT_FALSE(s.until.has_value());
  EXPECT_DOUBLE_EQ(s.strain, 0.5);
  EXPECT_DOUBLE_EQ(s.run.target_strain, 0.5);
  EXPECT_FALSE(s.canonical.contains("until"));
  const analysis::StopRule rule = s.stop_rule();
  EXPECT_DOUBLE_EQ(rule.strain, 0.5);
  EXPECT_DOUBLE_EQ(rule.discard_strain, 0.1);
  EXPECT_FALSE(rule.until.has_value());
  EXPECT_DOUBLE_EQ(rule.engine_target(), 0.5);
}

TEST(RunSpecUntil, ParsedIntoTheRuleAndTheEngineTarget) {
  json d = minimal();
  d["until"] = {{"rel_error", 0.02}, {"max_strain", 60}};
  const RunSpec s = parse_ok(d);
  ASSERT_TRUE(s.until.has_value());
  EXPECT_DOUBLE_EQ(s.until->rel_error, 0.02);
  EXPECT_DOUBLE_EQ(s.until->max_strain, 60);
  EXPECT_DOUBLE_EQ(s.strain, 0.5);
  EXPECT_DOUBLE_EQ(s.run.target_strain, 60);  // the engine runs to max_strain at most
  EXPECT_EQ(s.canonical["strain"], 0.5);     // the spec's own strain stays in the document
  EXPECT_EQ(s.canonical["until"], json({{"rel_error", 0.02}, {"max_strain", 60.0}}));
  const analysis::StopRule rule = s.stop_rule();
  ASSERT_TRUE(rule.until.has_value());
  EXPECT_DOUBLE_EQ(rule.strain, 0.5);
  EXPECT_DOUBLE_EQ(rule.until->rel_error, 0.02);
  EXPECT_DOUBLE_EQ(rule.engine_target(), 60);
  // Canonical is a fixed point; until changes the hash.
  const RunSpec again = parse_ok(s.canonical);
  EXPECT_EQ(again.canonical, s.canonical);
  EXPECT_DOUBLE_EQ(again.run.target_strain, 60);
  EXPECT_NE(spec_hash(s), spec_hash(parse_ok(minimal())));
  // max_strain equal to strain is allowed (the rule may still stop converged there).
  d["until"]["max_strain"] = 0.5;
  EXPECT_DOUBLE_EQ(parse_ok(d).run.target_strain, 0.5);
}

TEST(RunSpecFromJob, ParsedAndCanonical) {
  json d = minimal();
  d["configuration"] = {{"from_job", "j-000004"}};
  const RunSpec s = parse_ok(d);
  EXPECT_EQ(s.configuration.kind, ConfigurationSource::Kind::FromJob);
  EXPECT_EQ(s.configuration.from_job, "j-000004");
  EXPECT_FALSE(s.configuration.from_strain.has_value());
  EXPECT_EQ(s.canonical["configuration"], json({{"from_job", "j-000004"}}));
  EXPECT_EQ(s.run.seed, 1u);
  EXPECT_EQ(parse_ok(s.canonical).canonical, s.canonical);

  d["configuration"]["from_strain"] = 2.5;
  const RunSpec pinned = parse_ok(d);
  ASSERT_TRUE(pinned.configuration.from_strain.has_value());
  EXPECT_DOUBLE_EQ(*pinned.configuration.from_strain, 2.5);
  EXPECT_EQ(pinned.canonical["configuration"]["from_strain"], 2.5);
  EXPECT_NE(spec_hash(pinned), spec_hash(s));  // a different parent state, a different run
}

TEST(RunSpecFromJob, BuildConfigurationRefusesItNamingTheField) {
  json d = minimal();
  d["configuration"] = {{"from_job", "j-000004"}};
  const Result<Configuration> c = build_configuration(parse_ok(d));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().field, "configuration.from_job");
  EXPECT_NE(c.error().reason.find("lfdemd"), std::string::npos) << c.error().reason;
  EXPECT_NE(c.error().reason.find("j-000004"), std::string::npos) << c.error().reason;
}

TEST(RunSpecFromJob, ConfigurationRadiiAreTheGeneratorsWithoutRelaxing) {
  for (const double zeta : {0.0, 0.5, 1.0}) {
    json d = minimal();
    d["configuration"]["generate"]["large_fraction"] = zeta;
    const RunSpec s = parse_ok(d);
    const Result<std::vector<double>> radii = configuration_radii(s);
    ASSERT_TRUE(radii.ok()) << radii.error().message();
    EXPECT_EQ(*radii, generate_bidisperse(s.configuration.generate).value().radii) << "zeta " << zeta;
  }
  json d = minimal();
  d["configuration"] = {{"from_job", "j-000004"}};
  const Result<std::vector<double>> none = configuration_radii(parse_ok(d));
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().field, "configuration.from_job");
}

struct Rejection {
  std::string field;
  std::string says;  // a piece of the reason
  std::function<void(json&)> spoil;
};

TEST(RunSpecRunsFeatures, EveryRejectionNamesTheFieldAndWhy) {
  const Rejection cases[] = {
      {"until", "must be an object", [](json& d) { d["until"] = 0.02; }},
      {"until.rel_error", "is required", [](json& d) { d["until"] = {{"max_strain", 5}}; }},
      {"until.max_strain", "is required", [](json& d) { d["until"] = {{"rel_error", 0.1}}; }},
      {"until.rel_error", "(0, 1)", [](json& d) { d["until"] = {{"rel_error", 0}, {"max_strain", 5}}; }},
      {"until.rel_error", "(0, 1)", [](json& d) { d["until"] = {{"rel_error", 1}, {"max_strain", 5}}; }},
      {"until.rel_error", "(0, 1)", [](json& d) { d["until"] = {{"rel_error", -0.1}, {"max_strain", 5}}; }},
      {"until.rel_error", "must be a number", [](json& d) { d["until"] = {{"rel_error", "2%"}, {"max_strain", 5}}; }},
      {"until.max_strain", ">= strain", [](json& d) { d["until"] = {{"rel_error", 0.1}, {"max_strain", 0.4}}; }},
      {"until.max_strain", "must be a number", [](json& d) { d["until"] = {{"rel_error", 0.1}, {"max_strain", nullptr}}; }},
      {"until.max_strain", "finite", [](json& d) { d["until"] = {{"rel_error", 0.1}, {"max_strain", std::numeric_limits<double>::infinity()}}; }},
      {"until.tolerance", "not a known key", [](json& d) { d["until"] = {{"rel_error", 0.1}, {"max_strain", 5}, {"tolerance", 1}}; }},
      {"configuration", "exactly one", [](json& d) { d["configuration"]["from_job"] = "j-000001"; }},
      {"configuration", "exactly one", [](json& d) { d["configuration"] = {{"from_job", "j-1"}, {"file", "/x.dat"}}; }},
      {"configuration.from_job", "non-empty", [](json& d) { d["configuration"] = {{"from_job", ""}}; }},
      {"configuration.from_job", "non-empty", [](json& d) { d["configuration"] = {{"from_job", 4}}; }},
      {"configuration.from_job", "job id", [](json& d) { d["configuration"] = {{"from_job", "../j-1"}}; }},
      {"configuration.from_job", "job id", [](json& d) { d["configuration"] = {{"from_job", std::string(101, 'j')}}; }},
      {"configuration.from_strain", "only allowed with", [](json& d) { d["configuration"]["from_strain"] = 1.0; }},
      {"configuration.from_strain", ">= 0", [](json& d) { d["configuration"] = {{"from_job", "j-1"}, {"from_strain", -1}}; }},
      {"configuration.from_strain", "must be a number", [](json& d) { d["configuration"] = {{"from_job", "j-1"}, {"from_strain", "end"}}; }},
  };
  for (const Rejection& c : cases) {
    json d = minimal();
    c.spoil(d);
    const Result<RunSpec> r = parse_run_spec(d);
    ASSERT_FALSE(r.ok()) << "accepted: " << d.dump();
    EXPECT_EQ(r.error().field, c.field) << r.error().message() << "\n  for " << d.dump();
    EXPECT_EQ(r.error().message().rfind(c.field + " ", 0), 0u) << r.error().message();
    EXPECT_NE(r.error().reason.find(c.says), std::string::npos)
        << "'" << r.error().reason << "' does not say '" << c.says << "'";
  }
}

}  // namespace
}  // namespace lfdem
