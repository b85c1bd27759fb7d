// Unit tests of the daemon's pieces that need no running process: flags, problem documents,
// batch-means statistics, metrics text, the OpenAPI document, the in-process Daemon.
#include <gtest/gtest.h>

#include <set>

#include <algorithm>
#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "harness.hpp"
#include "lfdem/server/daemon.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/server/options.hpp"
#include "lfdem/server/problem.hpp"
#include "lfdem/server/route_table.hpp"
#include "lfdem/server/routes.hpp"
#include "lfdem/server/result_quantities.hpp"
#include "lfdem/sample.hpp"

namespace lfdem::server {
namespace {

using nlohmann::json;

TEST(Flags, DefaultsAndOverrides) {
  auto d = parse_flags({});
  ASSERT_TRUE(d.error.empty()) << d.error;
  EXPECT_EQ(d.options.data_dir, "./lfdem-data");
  EXPECT_EQ(d.options.host, "127.0.0.1");
  EXPECT_EQ(d.options.port, 8080);
  EXPECT_GE(d.options.workers, 1);

  auto o = parse_flags({"--data-dir", "/x", "--listen", "127.0.0.1:9001", "--workers", "3",
                        "--token-file", "/t"});
  ASSERT_TRUE(o.error.empty()) << o.error;
  EXPECT_EQ(o.options.data_dir, "/x");
  EXPECT_EQ(o.options.port, 9001);
  EXPECT_EQ(o.options.workers, 3);
  EXPECT_EQ(o.options.token_file, "/t");
}

TEST(Flags, RefusesBadValuesAndRemoteBinding) {
  EXPECT_FALSE(parse_flags({"--workers", "-1"}).error.empty());
  EXPECT_GE(parse_flags({"--workers", "0"}).options.workers, 1);  // 0 = one per core
  EXPECT_FALSE(parse_flags({"--listen", "nonsense"}).error.empty());
  EXPECT_FALSE(parse_flags({"--bogus"}).error.empty());
  EXPECT_FALSE(parse_flags({"--listen", "0.0.0.0:8080"}).error.empty());
  EXPECT_TRUE(parse_flags({"--listen", "0.0.0.0:8080", "--allow-remote", "--token-file", "/t"})
                  .error.empty());
  // A remote daemon without a token would be open to anyone who reaches it (issue 9).
  EXPECT_NE(parse_flags({"--listen", "0.0.0.0:8080", "--allow-remote"}).error.find("--token-file"),
            std::string::npos);
  EXPECT_TRUE(parse_flags({"--listen", "[::1]:8080"}).error.empty());
  EXPECT_FALSE(parse_flags({"--max-watchers", "16", "--http-threads", "16"}).error.empty());
}

TEST(ProblemJson, NamesTheField) {
  json j = Problem::bad_request("model.kn must be >= 0", "model.kn").to_json();
  EXPECT_EQ(j["status"], 400);
  EXPECT_EQ(j["field"], "model.kn");
  EXPECT_EQ(j["title"], "Invalid field");
  EXPECT_TRUE(j["type"].get<std::string>().find("invalid-field") != std::string::npos);
  EXPECT_FALSE(Problem::not_found("x").to_json().contains("field"));
}

// The /result list names real time-series columns, reads the right member, and is the one the
// estimates are keyed by; estimate_json has exactly the contract's keys and nulls what a short
// window cannot define.
TEST(ResultQuantities, EveryQuantityIsAColumnAndItsEstimateHasTheContractKeys) {
  ASSERT_EQ(result_quantities().size(), 8u);
  EXPECT_STREQ(result_quantities().front().name, "eta_r");
  std::vector<Sample> rows(400);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 1);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].strain = 0.05 * static_cast<double>(i);
    rows[i].eta_r = 30 + noise(rng);
    rows[i].N2 = -5 + noise(rng);
  }
  std::size_t samples = 0;
  const json q = quantity_estimates(rows, 5.0, &samples);
  EXPECT_EQ(samples, 300u);  // strain 5.00 .. 19.95
  ASSERT_EQ(q.size(), result_quantities().size());
  for (const ResultQuantity& rq : result_quantities()) {
    bool is_column = false;
    for (const auto& c : sample_columns())
      if (std::string(c.name) == rq.name) is_column = c.member == rq.member;
    EXPECT_TRUE(is_column) << rq.name;
    ASSERT_TRUE(q.contains(rq.name)) << rq.name;
    std::vector<std::string> keys;
    for (auto it = q[rq.name].begin(); it != q[rq.name].end(); ++it) keys.push_back(it.key());
    std::vector<std::string> want = estimate_fields();
    std::sort(keys.begin(), keys.end());
    std::sort(want.begin(), want.end());
    EXPECT_EQ(keys, want) << rq.name;
  }
  EXPECT_NEAR(q["eta_r"]["mean"].get<double>(), 30, 0.3);
  EXPECT_NEAR(q["N2"]["mean"].get<double>(), -5, 0.3);
  EXPECT_EQ(q["eta_r"]["samples"], 300);
  EXPECT_TRUE(q["eta_r"]["std_error"].is_number());
  EXPECT_EQ(q["eta_r"]["drift"], false);
  EXPECT_LE(q["eta_r"]["block_size"].get<std::size_t>() * q["eta_r"]["blocks"].get<std::size_t>(),
            300u);
  EXPECT_GE(q["eta_r"]["blocks"].get<std::size_t>(), 8u);

  // Three rows in the window: a mean, but no error, block size, blocks or drift.
  rows.resize(103);
  const json s = quantity_estimates(rows, 5.0);
  EXPECT_EQ(s["eta_r"]["samples"], 3);
  EXPECT_TRUE(s["eta_r"]["mean"].is_number());
  for (const char* k : {"std_error", "block_size", "blocks", "drift"})
    EXPECT_TRUE(s["eta_r"][k].is_null()) << k;
  EXPECT_EQ(s["eta_r"]["plateau"], false);
  // No rows in the window: no mean either.
  rows.resize(50);
  EXPECT_TRUE(quantity_estimates(rows, 5.0)["eta_r"]["mean"].is_null());
}

TEST(Metrics, PrometheusText) {
  Counters c;
  c.checkpoints_written = 3;
  std::string text = render_metrics(c, {{store::JobState::kQueued, 2}, {store::JobState::kRunning, 1}}, 123.5, 1, 2);
  EXPECT_NE(text.find("lfdem_jobs{state=\"queued\"} 2"), std::string::npos);
  EXPECT_NE(text.find("lfdem_queue_length 2"), std::string::npos);
  EXPECT_NE(text.find("lfdem_steps_per_second 123.5"), std::string::npos);
  EXPECT_NE(text.find("# TYPE lfdem_checkpoints_written_total counter"), std::string::npos);
  EXPECT_NE(text.find("lfdem_checkpoints_written_total 3"), std::string::npos);
}

TEST(OpenApi, DescribesEveryRoute) {
  json doc = json::parse(openapi_document("9.9"));
  EXPECT_EQ(doc["openapi"].get<std::string>().substr(0, 2), "3.");
  // The document's operations are exactly the rows of route_table(), the list install_routes
  // registers (it throws on a row without a handler), not a list kept by this test.
  std::set<std::string> in_doc, in_table, ids;
  for (const auto& [path, ops] : doc["paths"].items())
    for (const auto& [method, op] : ops.items()) {
      in_doc.insert(method + " " + path);
      EXPECT_TRUE(ids.insert(op.value("operationId", "")).second) << method << " " << path;
    }
  for (const auto& row : lfdem::server::route_table()) {
    std::string m = row.method;
    std::transform(m.begin(), m.end(), m.begin(), ::tolower);
    in_table.insert(m + " " + row.path);
    const json& op = doc["paths"][row.path][m];
    EXPECT_EQ(op.value("operationId", ""), row.operation_id);
    // Token rows say so; /healthz and the dashboard's files are explicitly open.
    EXPECT_EQ(op["security"].empty(), row.access != lfdem::server::Access::kToken) << row.path;
    bool has_4xx = false;
    for (const auto& [code, r] : op["responses"].items()) has_4xx = has_4xx || code[0] == '4';
    EXPECT_TRUE(has_4xx) << row.path;
  }
  EXPECT_EQ(in_doc, in_table);
  EXPECT_GT(in_table.size(), 20u);
  // Every $ref resolves.
  std::function<void(const json&)> check = [&](const json& j) {
    if (j.is_object()) {
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (it.key() == "$ref") {
          std::string name = it.value().get<std::string>().substr(std::string("#/components/schemas/").size());
          EXPECT_TRUE(doc["components"]["schemas"].contains(name)) << name;
        } else {
          check(it.value());
        }
      }
    } else if (j.is_array()) {
      for (const auto& e : j) check(e);
    }
  };
  check(doc);
}

TEST(InProcessDaemon, ServesHealthAndStopsCleanly) {
  lfdem::testing::TempDir dir;
  ServerOptions o;
  o.data_dir = dir.file("data");
  o.port = 0;
  o.workers = 1;
  std::vector<std::string> lines;
  auto d = Daemon::create(o, [&](const std::string& l) { lines.push_back(l); });
  ASSERT_TRUE(d.ok()) << d.problem().detail;
  ASSERT_TRUE(d.value()->start().ok());
  // A second daemon on the same data directory is refused.
  auto second = Daemon::create(o, [](const std::string&) {});
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.problem().detail.find("already using"), std::string::npos);
  lfdem::testing::Http http(d.value()->port());
  auto r = http.get("/healthz");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.json()["status"], "ok");
  auto missing = http.get("/v1/jobs/j-999999");
  EXPECT_EQ(missing.status, 404);
  EXPECT_EQ(missing.content_type, "application/problem+json");
  d.value()->stop();
  EXPECT_EQ(http.get("/healthz").status, 0);
}

}  // namespace
}  // namespace lfdem::server
