// GET /v1/contract's document is built from the daemon's own tables, and its clients keep no
// copy of those facts: lfdemctl's sources (client/src) and the dashboard's (server/web) hold
// no route path, no job state name, and name columns and spec keys only through the contract
// (the dashboard's column("...") and specKey("...") calls, checked here against the tables).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "lfdem/sample.hpp"
#include "lfdem/server/contract.hpp"
#include "lfdem/server/route_table.hpp"
#include "lfdem/store/job_lifecycle.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct Source {
  std::string path;  // relative to the checkout
  std::string text;
};

// The client's and the dashboard's sources.
std::vector<Source> client_sources() {
  std::vector<Source> out;
  for (const char* dir : {"client/src", "server/web"}) {
    for (const auto& e : fs::directory_iterator(fs::path(LFDEM_SOURCE_DIR) / dir)) {
      const std::string ext = e.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp" && ext != ".js" && ext != ".html") continue;
      std::ifstream in(e.path());
      std::stringstream ss;
      ss << in.rdbuf();
      out.push_back({std::string(dir) + "/" + e.path().filename().string(), ss.str()});
    }
  }
  return out;
}

// Every string literal ("..." or '...') of a source, with its line.
std::vector<std::pair<int, std::string>> literals(const std::string& text) {
  std::vector<std::pair<int, std::string>> out;
  static const std::regex lit(R"re("([^"\\\n]*)"|'([^'\\\n]*)')re");
  std::istringstream lines(text);
  std::string line;
  for (int n = 1; std::getline(lines, line); ++n) {
    const std::string code = line.substr(0, line.find("// "));  // comments may quote freely
    for (auto it = std::sregex_iterator(code.begin(), code.end(), lit);
         it != std::sregex_iterator(); ++it)
      out.emplace_back(n, (*it)[1].matched ? (*it)[1].str() : (*it)[2].str());
  }
  return out;
}

// The arguments of every call fn("...") in the dashboard's scripts.
std::set<std::string> call_arguments(const std::string& fn) {
  std::set<std::string> out;
  const std::regex call("\\b" + fn + R"re(\("([^"]+)"\))re");
  for (const Source& s : client_sources())
    for (auto it = std::sregex_iterator(s.text.begin(), s.text.end(), call);
         it != std::sregex_iterator(); ++it)
      out.insert((*it)[1]);
  return out;
}

TEST(Contract, HasExactlyItsFourKeysFromTheTables) {
  const ordered_json doc = lfdem::server::contract_document();
  std::vector<std::string> keys;
  for (const auto& [k, v] : doc.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"routes", "job_states", "columns", "spec_keys"}));

  const auto& rows = lfdem::server::route_table();
  ASSERT_EQ(doc["routes"].size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(doc["routes"][i]["path"], rows[i].path);
    EXPECT_EQ(doc["routes"][i]["method"], rows[i].method);
    EXPECT_EQ(doc["routes"][i]["operation_id"], rows[i].operation_id);
  }
  const auto& states = lfdem::store::all_job_states();
  ASSERT_EQ(doc["job_states"].size(), states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    const auto& s = doc["job_states"][i];
    EXPECT_EQ(s["name"], lfdem::store::job_state_name(states[i]));
    EXPECT_EQ(s["follower_stops"], lfdem::store::follower_stops(states[i]));
    std::size_t moves = 0;
    for (const auto& t : lfdem::store::job_transitions()) moves += t.from == states[i];
    EXPECT_EQ(s["transitions"].size(), moves) << s.dump();
  }
  const auto& cols = lfdem::sample_columns();
  ASSERT_EQ(doc["columns"].size(), cols.size());
  for (std::size_t i = 0; i < cols.size(); ++i) EXPECT_EQ(doc["columns"][i]["name"], cols[i].name);
  EXPECT_EQ(doc["spec_keys"], lfdem::server::contract_spec_keys());
}

TEST(Contract, TheSpecKeysAreTheParsersLeaves) {
  const auto keys = lfdem::server::contract_spec_keys();
  const std::set<std::string> have(keys.begin(), keys.end());
  for (const char* k : {"control.stress", "control.rate", "strain", "model.friction",
                        "configuration.generate.phi", "until.max_strain", "integrator.fixed_dt"})
    EXPECT_TRUE(have.count(k)) << k;
  for (const std::string& k : keys) EXPECT_NE(k.back(), '.') << k;
}

TEST(Contract, ClientsHoldNoRoutePath) {
  std::set<std::string> prefixes;
  for (const auto& r : lfdem::server::route_table()) {
    const std::string p = r.path;
    // The API's paths ("/v1", "/healthz", "/metrics"); the page may name its own files.
    if (std::string(r.tag) != "dashboard") prefixes.insert(p.substr(0, p.find('/', 1)));
  }
  for (const Source& s : client_sources())
    for (const auto& [line, lit] : literals(s.text))
      for (const std::string& p : prefixes)
        // The contract's own path is the one the dashboard must know to read the rest.
        if (lit.rfind(p + "/", 0) == 0 || lit == p)
          if (!(s.path == "server/web/lfdem.js" && lit == "/v1/contract"))
            ADD_FAILURE() << s.path << ":" << line << " names route path " << lit
                          << ": take it from the contract";
}

TEST(Contract, ClientsHoldNoJobStateName) {
  const auto names = lfdem::store::job_state_names();
  const std::set<std::string> states(names.begin(), names.end());
  for (const Source& s : client_sources())
    for (const auto& [line, lit] : literals(s.text))
      if (states.count(lit))
        ADD_FAILURE() << s.path << ":" << line << " names job state \"" << lit
                      << "\": ask the contract's job_states (follower_stops, follow)";
}

TEST(Contract, TheDashboardsColumnsAndSpecKeysAreTheTables) {
  std::set<std::string> columns;
  for (const auto& c : lfdem::sample_columns()) columns.insert(c.name);
  const auto used_columns = call_arguments("column");
  EXPECT_FALSE(used_columns.empty()) << "the job page checks its columns with column(...)";
  for (const std::string& c : used_columns)
    EXPECT_TRUE(columns.count(c)) << "the dashboard draws column " << c
                                  << ", which sample_columns() does not have";
  const auto keys = lfdem::server::contract_spec_keys();
  const std::set<std::string> spec(keys.begin(), keys.end());
  const auto used_keys = call_arguments("specKey");
  EXPECT_FALSE(used_keys.empty()) << "the sweep page checks its spec keys with specKey(...)";
  for (const std::string& k : used_keys)
    EXPECT_TRUE(spec.count(k)) << "the dashboard uses spec key " << k << ", unknown to the spec";
}

}  // namespace
