// The route lists outside the code agree with route_table(): server/README.md's HTTP API table
// (parsed here) names exactly its (method, path) pairs, and openapi_dump prints the document
// that the `lint` test hands to redocly.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "lfdem/server/route_table.hpp"
#include "lfdem/server/routes.hpp"
#include "lfdem/spec_docs.hpp"

namespace {

// "`POST /v1/jobs/{id}/cancel`, `/pause`" -> {"POST /v1/jobs/{id}/cancel", "POST
// /v1/jobs/{id}/pause"}: a bare "/x" repeats the previous method with its last segment
// replaced; a query string is dropped; other backticked text (a body) is not a route.
std::set<std::string> routes_in_cell(const std::string& cell) {
  std::set<std::string> out;
  std::string method, path;
  static const std::regex code("`([^`]*)`");
  for (auto it = std::sregex_iterator(cell.begin(), cell.end(), code);
       it != std::sregex_iterator(); ++it) {
    std::string item = (*it)[1];
    const auto q = item.find('?');
    if (q != std::string::npos) item.erase(q);
    if (item.rfind("GET /", 0) == 0 || item.rfind("POST /", 0) == 0) {
      method = item.substr(0, item.find(' '));
      path = item.substr(item.find(' ') + 1);
    } else if (!method.empty() && item.size() > 1 && item[0] == '/' &&
               item.find('/', 1) == std::string::npos) {
      path = path.substr(0, path.rfind('/')) + item;
    } else {
      continue;
    }
    out.insert(method + " " + path);
  }
  return out;
}

TEST(RouteDocs, ServerReadmeTableNamesExactlyTheRouteTable) {
  std::ifstream in(std::string(LFDEM_SOURCE_DIR) + "/server/README.md");
  ASSERT_TRUE(in) << "server/README.md not found under " << LFDEM_SOURCE_DIR;
  std::set<std::string> readme;
  std::string line;
  bool in_api = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_api = line.rfind("## HTTP API", 0) == 0;
    if (!in_api || line.rfind("| `", 0) != 0) continue;
    const std::string cell = line.substr(1, line.find(" | ", 1));
    for (const auto& r : routes_in_cell(cell)) readme.insert(r);
  }
  std::set<std::string> table;
  for (const auto& row : lfdem::server::route_table())
    table.insert(std::string(row.method) + " " + row.path);
  EXPECT_EQ(readme, table);
}

TEST(RouteDocs, CellParserReadsTheReadmeForms) {
  EXPECT_EQ(routes_in_cell("`POST /v1/jobs/{id}/cancel`, `/pause`"),
            (std::set<std::string>{"POST /v1/jobs/{id}/cancel", "POST /v1/jobs/{id}/pause"}));
  EXPECT_EQ(routes_in_cell("`GET /v1/jobs?state=&limit=`"), std::set<std::string>{"GET /v1/jobs"});
  EXPECT_EQ(routes_in_cell("`POST /v1/jobs/{id}/extend` `{\"strain\": S}`"),
            std::set<std::string>{"POST /v1/jobs/{id}/extend"});
}

}  // namespace

// The fact "spec keys and defaults": the served RunSpec schema is the one lfdem_spec generates
// from spec_keys.def, with only the daemon's own submit keys added.
TEST(RouteDocs, TheServedRunSpecSchemaIsTheTables) {
  nlohmann::json served = nlohmann::json::parse(lfdem::server::openapi_document("test"))["components"]["schemas"]["RunSpec"];
  for (const char* daemon_key : {"name", "priority"}) {
    ASSERT_TRUE(served["properties"].contains(daemon_key)) << daemon_key;
    served["properties"].erase(daemon_key);
  }
  EXPECT_EQ(served, lfdem::run_spec_schema());
}

// The licence is one fact in three places: LICENSE, the OpenAPI info and CITATION.cff; and
// CITATION.cff's version is the project's.
TEST(RouteDocs, TheLicenceAndCitationAreTheRepositorys) {
  const std::string root = LFDEM_SOURCE_DIR;
  std::ifstream licence(root + "/LICENSE");
  ASSERT_TRUE(licence) << "LICENSE not found under " << root;
  std::string first;
  std::getline(licence, first);
  EXPECT_EQ(first, "BSD 3-Clause License");
  const auto info = nlohmann::json::parse(lfdem::server::openapi_document("test"))["info"];
  EXPECT_EQ(info["license"]["name"], "BSD-3-Clause");
  std::ifstream cff(root + "/CITATION.cff");
  ASSERT_TRUE(cff) << "CITATION.cff not found under " << root;
  std::set<std::string> lines;
  for (std::string line; std::getline(cff, line);) lines.insert(line);
  EXPECT_TRUE(lines.count("license: BSD-3-Clause"));
  EXPECT_TRUE(lines.count(std::string("version: \"") + LFDEM_PROJECT_VERSION + "\""))
      << "CITATION.cff's version is not CMake's project version " << LFDEM_PROJECT_VERSION;
  EXPECT_TRUE(lines.count("    title: \"Shear thickening in dense bidisperse suspensions\""));
}
