// Unit tests of the daemon's pieces that need no running process: flags, problem documents,
// batch-means statistics, metrics text, the OpenAPI document, the in-process Daemon.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "harness.hpp"
#include "lfdem/server/daemon.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/server/options.hpp"
#include "lfdem/server/problem.hpp"
#include "lfdem/server/routes.hpp"
#include "lfdem/server/steady_stats.hpp"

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
  EXPECT_TRUE(parse_flags({"--listen", "0.0.0.0:8080", "--allow-remote"}).error.empty());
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

TEST(SteadyStats, BatchMeansOfARamp) {
  std::vector<double> v;
  for (int i = 1; i <= 20; ++i) v.push_back(i);
  SteadyEstimate e = batch_means(v);
  EXPECT_EQ(e.samples, 20u);
  EXPECT_EQ(e.batches, 4u);  // 20 / kMinBatchSize
  EXPECT_DOUBLE_EQ(e.mean, 10.5);
  EXPECT_NEAR(e.std_error, std::sqrt((2 * 7.5 * 7.5 + 2 * 2.5 * 2.5) / 3.0 / 4.0), 1e-12);
}

TEST(SteadyStats, DiscardWindowAndCorrelatedNoise) {
  std::vector<double> strain, v;
  for (int i = 0; i < 10; ++i) {
    strain.push_back(0.01 * i);
    v.push_back(i < 5 ? 100.0 : 1.0);
  }
  SteadyEstimate e = steady_estimate(strain, v, 0.05);
  EXPECT_EQ(e.samples, 5u);
  EXPECT_DOUBLE_EQ(e.mean, 1.0);

  // AR(1) with strong correlation: the batch-means error must exceed the naive one.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 1);
  std::vector<double> x(2000);
  double prev = 0;
  for (auto& xi : x) xi = prev = 0.95 * prev + n(rng);
  double mean = 0, ss = 0;
  for (double xi : x) mean += xi / x.size();
  for (double xi : x) ss += (xi - mean) * (xi - mean);
  const double naive = std::sqrt(ss / (x.size() - 1) / x.size());
  SteadyEstimate c = batch_means(x);
  EXPECT_EQ(c.batches, kMaxBatches);
  EXPECT_GT(c.std_error, 2 * naive);
  EXPECT_TRUE(batch_means({}).samples == 0 && !batch_means({}).valid());
}

TEST(Metrics, PrometheusText) {
  Counters c;
  c.checkpoints_written = 3;
  std::string text = render_metrics(c, {{"queued", 2}, {"running", 1}}, 123.5, 1, 2);
  EXPECT_NE(text.find("lfdem_jobs{state=\"queued\"} 2"), std::string::npos);
  EXPECT_NE(text.find("lfdem_queue_length 2"), std::string::npos);
  EXPECT_NE(text.find("lfdem_steps_per_second 123.5"), std::string::npos);
  EXPECT_NE(text.find("# TYPE lfdem_checkpoints_written_total counter"), std::string::npos);
  EXPECT_NE(text.find("lfdem_checkpoints_written_total 3"), std::string::npos);
}

TEST(OpenApi, DescribesEveryRoute) {
  json doc = json::parse(openapi_document("9.9"));
  EXPECT_EQ(doc["openapi"].get<std::string>().substr(0, 2), "3.");
  const char* paths[] = {"/v1/jobs", "/v1/jobs/{id}", "/v1/jobs/{id}/timeseries",
                         "/v1/jobs/{id}/result", "/v1/jobs/{id}/files/{name}",
                         "/v1/jobs/{id}/cancel", "/v1/jobs/{id}/pause", "/v1/jobs/{id}/resume",
                         "/v1/jobs/{id}/extend", "/v1/jobs/{id}/events", "/healthz", "/metrics",
                         "/v1/openapi.json"};
  for (const char* p : paths) EXPECT_TRUE(doc["paths"].contains(p)) << p;
  EXPECT_TRUE(doc["paths"]["/v1/jobs"].contains("post"));
  EXPECT_TRUE(doc["paths"]["/v1/jobs"].contains("get"));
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
