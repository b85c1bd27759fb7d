// The fact "spec keys and defaults" has one table
// (engine/include/lfdem/spec_keys.def): every key it lists round-trips through
// parse -> canonical -> parse, the README's defaults table is the one the table
// generates, and the OpenAPI schema, the contract's key list and the help
// summary hold every key. A key added to the table needs no edit here.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "lfdem/run_spec.hpp"
#include "lfdem/spec_docs.hpp"
#include "lfdem/spec_keys.hpp"
#include "minimal_spec.hpp"

namespace lfdem {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const json *find_path(const json &doc, const std::string &path) {
  const json *node = &doc;
  std::stringstream parts(path);
  for (std::string part; std::getline(parts, part, '.');) {
    if (!node->is_object() || !node->contains(part))
      return nullptr;
    node = &(*node)[part];
  }
  return node;
}

json &make_path(json &doc, const std::string &path) {
  json *node = &doc;
  std::stringstream parts(path);
  for (std::string part; std::getline(parts, part, '.');)
    node = &(*node)[part];
  return *node;
}

std::string section_of(const std::string &path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? std::string() : path.substr(0, dot);
}

class SpecTable : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lfdem-spec-table-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    GenerateParams g;
    g.particles = 30;
    g.phi = 0.4;
    g.size_ratio = 1.4;
    std::ostringstream text;
    write_text_configuration(text, generate_bidisperse(g).value());
    conf_text_ = text.str();
    std::ofstream(dir_ / "conf.dat") << conf_text_;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A valid value for the key other than the minimal spec's (or the default),
  // chosen from the row's type and rule alone.
  json value_for(const KeyInfo &k, const json &base) const {
    const std::string path = k.path;
    const json *was = find_path(base, path);
    switch (k.type) {
    case KeyType::kEnum: {
      const std::string now =
          was ? was->get<std::string>() : k.rule.names.names[0];
      int i = 0;
      while (i < k.rule.names.count && now != k.rule.names.names[i])
        ++i;
      return k.rule.names.names[(i + 1) % k.rule.names.count];
    }
    case KeyType::kUnsigned:
      return (was ? was->get<std::uint64_t>() : 0) + 7;
    case KeyType::kInteger:
      return (was ? was->get<std::int64_t>() : 0) + 10;
    case KeyType::kString:
      if (path == "configuration.file")
        return (dir_ / "conf.dat").string();
      if (path == "configuration.inline")
        return conf_text_;
      return "j-000001";
    case KeyType::kBool:
      return !(was && was->get<bool>());
    case KeyType::kNumber:
      break;
    }
    if (k.rule.interval)
      return k.rule.lo + 0.3 * (k.rule.hi - k.rule.lo);
    if (was && was->is_number() && was->get<double>() != 0)
      return was->get<double>() * 1.25;
    return k.rule.lower != KeyRule::Bound::kNone ? k.rule.lo + 1 : 1.0;
  }

  // The minimal spec with `path` set to v: a choice's section holds that key
  // alone (with from_job for from_strain), and the required keys of its section
  // get values too.
  json spec_with(const KeyInfo &k, const json &v, const json &base) const {
    json d = spec_test::minimal();
    const std::string section = section_of(k.path);
    if (k.dflt.kind == KeyDefault::Kind::kChoice || section == "configuration")
      make_path(d, section) = json::object();
    if (std::string(k.path) == "configuration.from_strain")
      d["configuration"]["from_job"] = "j-000001";
    for (const KeyInfo &other : key_table()) {
      if (other.in_spec() && section_of(other.path) == section &&
          other.dflt.kind == KeyDefault::Kind::kRequired &&
          !find_path(d, other.path))
        make_path(d, other.path) = value_for(other, base);
    }
    make_path(d, k.path) = v;
    return d;
  }

  fs::path dir_;
  std::string conf_text_;
};

TEST_F(SpecTable, EveryKeyRoundTripsThroughTheCanonicalForm) {
  const auto base = parse_run_spec(spec_test::minimal());
  ASSERT_TRUE(base.ok());
  int keys = 0;
  for (const KeyInfo &k : key_table()) {
    if (!k.in_spec())
      continue;
    ++keys;
    const json v = value_for(k, base->canonical);
    const json d = spec_with(k, v, base->canonical);
    const auto r = parse_run_spec(d);
    ASSERT_TRUE(r.ok()) << k.path << " = " << v.dump() << ": "
                        << r.error().message();
    const json *written = find_path(r->canonical, k.path);
    ASSERT_NE(written, nullptr)
        << k.path << " is missing from " << r->canonical.dump();
    EXPECT_EQ(*written, v) << k.path;
    const auto again = parse_run_spec(r->canonical);
    ASSERT_TRUE(again.ok()) << k.path << ": " << again.error().message();
    EXPECT_EQ(again->canonical, r->canonical) << k.path;
    EXPECT_EQ(spec_hash(*again), spec_hash(*r)) << k.path;
  }
  EXPECT_GT(keys, 30);
}

TEST_F(SpecTable, EngineRowsAreNotSpecKeys) {
  for (const KeyInfo &k : key_table()) {
    if (k.in_spec())
      continue;
    json d = spec_test::minimal();
    make_path(d, k.path) = 1;
    const auto r = parse_run_spec(d);
    ASSERT_FALSE(r.ok()) << k.path;
    EXPECT_NE(r.error().reason.find("not a known key"), std::string::npos)
        << r.error().message();
  }
}

// The README's table between its markers is exactly the generated one. On a
// difference the message holds the table to paste.
TEST(SpecDocs, TheReadmeDefaultsTableIsTheTables) {
  std::ifstream in(fs::path(LFDEM_SOURCE_DIR) / "README.md");
  ASSERT_TRUE(in) << "README.md";
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  const std::string begin =
      "<!-- spec-defaults:begin (generated from spec_keys.def; "
      "tests/spec/test_spec_table.cpp) -->\n";
  const std::string end = "<!-- spec-defaults:end -->";
  const auto a = text.find(begin);
  const auto b = text.find(end);
  ASSERT_NE(a, std::string::npos) << "README.md lacks " << begin;
  ASSERT_NE(b, std::string::npos) << "README.md lacks " << end;
  const std::string table = text.substr(a + begin.size(), b - a - begin.size());
  EXPECT_EQ(table, spec_defaults_markdown())
      << "README.md's table should read:\n"
      << spec_defaults_markdown();
}

TEST(SpecDocs, SchemaSummaryAndContractHoldEveryKey) {
  const json schema = run_spec_schema();
  const std::string summary = spec_summary();
  const std::vector<SpecKeyPath> paths = spec_key_paths();
  std::size_t i = 0;
  for (const KeyInfo &k : key_table()) {
    const std::string path = k.path;
    std::string schema_path;
    std::stringstream parts(path);
    const json *node = &schema;
    for (std::string part; std::getline(parts, part, '.');) {
      ASSERT_TRUE(node->contains("properties") || !k.in_spec()) << path;
      if (!node->contains("properties") ||
          !(*node)["properties"].contains(part)) {
        node = nullptr;
        break;
      }
      node = &(*node)["properties"][part];
    }
    if (!k.in_spec()) {
      EXPECT_EQ(node, nullptr) << path << " is an engine row";
      EXPECT_EQ(summary.find(path + " "), std::string::npos) << path;
      continue;
    }
    ASSERT_NE(node, nullptr) << path << " is not in the OpenAPI schema";
    EXPECT_FALSE((*node)["description"].get<std::string>().empty()) << path;
    EXPECT_NE(summary.find("  " + path + " "), std::string::npos) << path;
    ASSERT_LT(i, paths.size());
    EXPECT_EQ(paths[i].path, path);
    EXPECT_EQ(paths[i].type, key_type_name(k.type));
    ++i;
  }
  EXPECT_EQ(i, paths.size());
  EXPECT_EQ(spec_keys_json().size(), paths.size());
}

// The schema's defaults are what the parser fills in.
TEST(SpecDocs, SchemaDefaultsAreTheParsersDefaults) {
  const auto r = parse_run_spec(spec_test::minimal());
  ASSERT_TRUE(r.ok());
  const json schema = run_spec_schema();
  for (const std::string section :
       {"model", "integrator", "output", "analysis"}) {
    for (const auto &item :
         schema["properties"][section]["properties"].items()) {
      if (!item.value().contains("default"))
        continue;
      EXPECT_EQ(item.value()["default"], r->canonical[section][item.key()])
          << section << "." << item.key();
    }
  }
}

} // namespace
} // namespace lfdem
