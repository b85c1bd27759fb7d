// End-to-end: chained sweeps (ramps) through the real lfdemd on a loopback port. An up-down
// chain runs its points one after another, each from the previous point's final state, and
// gives series equal to the last bit to the same points submitted one by one with from_job on a
// second daemon; a cancelled link stops the rest of its chain with the reason; a kill -9 while
// a chain runs leaves its waiting links in the store, and the restarted daemon submits them;
// bad chains are 400s naming the field, with nothing stored.
#include <gtest/gtest.h>

#include <thread>

#include "harness.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using std::chrono::seconds;

json chain_base(double strain) { return small_spec(strain, 1.0, 30, 5); }

json wait_for(Http& http, const std::string& path, const std::function<bool(const json&)>& pred,
              seconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  json doc;
  while (std::chrono::steady_clock::now() < until) {
    doc = http.get(path).json();
    if (pred(doc)) return doc;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return doc;
}

// Every link submitted or stopped and every point's job closed.
bool chain_closed(const json& sweep) {
  if (!sweep.contains("chain") || !sweep["chain"].is_object()) return false;
  if (sweep["chain"]["waiting"] != 0) return false;
  for (const auto& p : sweep["points"])
    if (p["state"] != "completed" && p["state"] != "failed" && p["state"] != "cancelled")
      return false;
  return true;
}

std::vector<std::vector<double>> series(Http& http, const std::string& job) {
  return rows_of(http.get("/v1/jobs/" + job + "/timeseries").json());
}

class ChainsE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
    http_ = std::make_unique<Http>(daemon_->port());
  }
  json sweep(const std::string& id) { return http_->get("/v1/sweeps/" + id).json(); }

  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<Http> http_;
};

TEST_F(ChainsE2E, UpDownRunsInOrderAndEqualsFromJobOneByOne) {
  const json body{{"name", "loop"},
                  {"base", chain_base(0.1)},
                  {"axes", {{"control.stress", {2.0, 0.5, 5.0}}}},
                  {"chain", {{"axis", "control.stress"}, {"order", "up-down"}}}};
  HttpReply r = http_->post_json("/v1/sweeps", body);
  ASSERT_EQ(r.status, 202) << r.body;
  const json first = r.json();
  const std::string id = first["id"];
  // Numbered in run order: 0.5 2 5 2 0.5; only the first point has a job yet.
  ASSERT_EQ(first["point_count"], 5) << first.dump();
  ASSERT_EQ(first["chain"]["links"].size(), 5u);
  const std::vector<double> run = {0.5, 2.0, 5.0, 2.0, 0.5};
  for (int i = 0; i < 5; ++i) {
    const json& l = first["chain"]["links"][i];
    EXPECT_EQ(l["index"], i);
    EXPECT_EQ(l["step"], i);
    EXPECT_EQ(l["values"]["control.stress"].get<double>(), run[i]);
    EXPECT_EQ(l["state"], i == 0 ? "submitted" : "waiting");
  }
  EXPECT_EQ(first["points"].size(), 1u);
  EXPECT_NE(first["state"], "completed");

  const json done = wait_for(*http_, "/v1/sweeps/" + id, chain_closed, seconds(300));
  ASSERT_TRUE(chain_closed(done)) << done.dump() << daemon_->log();
  ASSERT_EQ(done["points"].size(), 5u);
  EXPECT_EQ(done["state"], "completed") << done.dump();
  std::vector<std::string> jobs;
  for (const auto& p : done["points"]) {
    EXPECT_EQ(p["state"], "completed") << done.dump();
    jobs.push_back(p["job_id"]);
  }
  for (std::size_t i = 1; i < jobs.size(); ++i) {
    const json spec = http_->get("/v1/jobs/" + jobs[i]).json()["spec"];
    EXPECT_EQ(spec["configuration"]["from_job"], jobs[i - 1]) << spec.dump();
    EXPECT_EQ(spec["control"]["stress"].get<double>(), run[i]);
  }
  // The table has one row per point, as any sweep.
  const json table = http_->get("/v1/sweeps/" + id + "/table").json();
  EXPECT_EQ(table["rows"].size(), 5u) << table.dump();

  // The same points one by one with from_job, on a daemon of its own (no reuse by spec hash).
  TempDir other;
  DaemonProcess d2(other.file("data"));
  ASSERT_TRUE(d2.start()) << d2.log();
  Http h2(d2.port());
  std::string prev;
  for (std::size_t i = 0; i < run.size(); ++i) {
    json spec = chain_base(0.1);
    spec["control"]["stress"] = run[i];
    if (i > 0) spec["configuration"] = {{"from_job", prev}};
    const std::string job = submit(h2, spec);
    ASSERT_FALSE(job.empty());
    const json j = wait_for_job(h2, job, is_terminal, std::chrono::seconds(120));
    ASSERT_EQ(j["state"], "completed") << j.dump() << d2.log();
    const auto a = series(*http_, jobs[i]);
    const auto b = series(h2, job);
    ASSERT_FALSE(a.empty());
    ASSERT_EQ(a.size(), b.size()) << "point " << i;
    for (std::size_t k = 0; k < a.size(); ++k)
      for (std::size_t c = 0; c < a[k].size(); ++c)
        ASSERT_EQ(a[k][c], b[k][c]) << "point " << i << " row " << k << " column " << c;
    prev = job;
  }
}

TEST_F(ChainsE2E, ACancelledLinkStopsItsChainAndAnOtherChainGoesOn) {
  const json body{{"base", chain_base(0.1)},
                  {"axes", {{"configuration.generate.phi", {0.5, 0.52}},
                            {"control.stress", {1.0, 2.0, 3.0}}}},
                  {"chain", {{"axis", "control.stress"}, {"order", "down"}}}};
  HttpReply r = http_->post_json("/v1/sweeps", body);
  ASSERT_EQ(r.status, 202) << r.body;
  const json first = r.json();
  const std::string id = first["id"];
  ASSERT_EQ(first["points"].size(), 2u);  // one first point per phi: indices 0 and 3
  EXPECT_EQ(first["points"][0]["index"], 0);
  EXPECT_EQ(first["points"][1]["index"], 3);
  EXPECT_EQ(first["chain"]["links"][0]["values"]["control.stress"], 3.0);
  const std::string victim = first["points"][0]["job_id"];
  HttpReply c = http_->post("/v1/jobs/" + victim + "/cancel", "");
  ASSERT_TRUE(c.status == 200 || c.status == 202) << c.body;
  const json done = wait_for(*http_, "/v1/sweeps/" + id, chain_closed, seconds(300));
  ASSERT_TRUE(chain_closed(done)) << done.dump();
  const json& links = done["chain"]["links"];
  EXPECT_EQ(links[1]["state"], "stopped");
  EXPECT_NE(links[1]["reason"].get<std::string>().find("cancelled"), std::string::npos)
      << links.dump();
  EXPECT_NE(links[1]["reason"].get<std::string>().find(victim), std::string::npos);
  EXPECT_EQ(links[2]["state"], "stopped");
  EXPECT_NE(links[2]["reason"].get<std::string>().find("point 1"), std::string::npos);
  for (int i = 3; i < 6; ++i) EXPECT_EQ(links[i]["state"], "submitted") << links.dump();
  EXPECT_EQ(done["chain"]["stopped"], 2);
  EXPECT_EQ(done["state"], "cancelled");
}

TEST_F(ChainsE2E, AFailedLinkStopsItsChainWithTheReasonAndRetryReopensIt) {
  // A disp_max of 1e-17 is valid but gives steps below the engine's dt floor: the run fails.
  json base = chain_base(0.06);
  base["integrator"] = {{"disp_max", 1e-17}};
  HttpReply r = http_->post_json(
      "/v1/sweeps", json{{"base", base}, {"axes", {{"control.stress", {1.0, 2.0, 3.0}}}},
                         {"chain", {{"axis", "control.stress"}, {"order", "up"}}}});
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = r.json()["id"];
  const std::string head = r.json()["points"][0]["job_id"];
  json done = wait_for(*http_, "/v1/sweeps/" + id, chain_closed, seconds(120));
  ASSERT_TRUE(chain_closed(done)) << done.dump();
  EXPECT_EQ(done["state"], "failed");
  ASSERT_EQ(done["points"].size(), 1u);
  const json& links = done["chain"]["links"];
  EXPECT_EQ(links[1]["state"], "stopped");
  const std::string why = links[1]["reason"];
  EXPECT_NE(why.find("point 0 (job " + head + ") failed"), std::string::npos) << why;
  EXPECT_NE(why.find("time step"), std::string::npos) << why;
  EXPECT_EQ(links[2]["state"], "stopped");

  // Retry: the failed point runs again, its links wait for it (and stop again when it fails).
  HttpReply retry = http_->post("/v1/sweeps/" + id + "/retry", "");
  ASSERT_EQ(retry.status, 200) << retry.body;
  EXPECT_EQ(retry.json()["sweep"]["chain"]["links"][1]["state"], "waiting") << retry.body;
  EXPECT_EQ(retry.json()["sweep"]["chain"]["stopped"], 0);
  const json job = wait_for_job(*http_, head, [](const json& j) {
    return j["state"] == "failed" && j.value("attempts", 0) >= 2;
  }, std::chrono::seconds(60));
  ASSERT_EQ(job["state"], "failed") << job.dump();
  done = wait_for(*http_, "/v1/sweeps/" + id, chain_closed, seconds(60));
  EXPECT_EQ(done["chain"]["stopped"], 2) << done.dump();
}

TEST_F(ChainsE2E, KillNineMidChainThenRestartSubmitsTheRest) {
  const json body{{"base", chain_base(0.4)},
                  {"axes", {{"control.stress", {1.0, 2.0}}}},
                  {"chain", {{"axis", "control.stress"}, {"order", "up"}}}};
  HttpReply r = http_->post_json("/v1/sweeps", body);
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = r.json()["id"];
  const std::string head = r.json()["points"][0]["job_id"];
  const json running = wait_for_job(*http_, head, [](const json& j) {
    return j["state"] == "running" || is_terminal(j);
  }, std::chrono::seconds(60));
  ASSERT_EQ(running["state"], "running") << running.dump();
  daemon_->kill9();
  ASSERT_TRUE(daemon_->start()) << daemon_->log();
  http_ = std::make_unique<Http>(daemon_->port());
  EXPECT_EQ(sweep(id)["chain"]["links"][1]["state"], "waiting");
  const json done = wait_for(*http_, "/v1/sweeps/" + id, chain_closed, seconds(300));
  ASSERT_TRUE(chain_closed(done)) << done.dump() << daemon_->log();
  ASSERT_EQ(done["points"].size(), 2u);
  const json spec = http_->get("/v1/jobs/" + done["points"][1]["job_id"].get<std::string>())
                        .json()["spec"];
  EXPECT_EQ(spec["configuration"]["from_job"], head);
  EXPECT_EQ(done["state"], "completed");
}

TEST_F(ChainsE2E, BadChainsAreRefusedNamingTheField) {
  const json axes{{"control.stress", {1.0, 2.0}}};
  auto refused = [&](json chain, const std::string& field, json extra = json::object()) {
    json body{{"base", chain_base(0.1)}, {"axes", axes}, {"chain", std::move(chain)}};
    for (auto it = extra.begin(); it != extra.end(); ++it) body[it.key()] = it.value();
    HttpReply r = http_->post_json("/v1/sweeps", body);
    EXPECT_EQ(r.status, 400) << r.body;
    EXPECT_EQ(r.json().value("field", ""), field) << r.body;
  };
  refused({{"axis", "control.rate"}, {"order", "up"}}, "chain.axis");
  refused({{"axis", "control.stress"}, {"order", "sideways"}}, "chain.order");
  refused({{"axis", "control.stress"}}, "chain.order");
  refused({{"axis", "control.stress"}, {"order", "up"}, {"loop", true}}, "chain.loop");
  refused("up", "chain");
  refused({{"axis", "control.stress"}, {"order", "up"}}, "replicas", {{"replicas", 2}});
  refused({{"axis", "control.stress"}, {"order", "up"}}, "mode", {{"mode", "zip"}});
  EXPECT_EQ(http_->get("/v1/sweeps").json()["sweeps"].size(), 0u);
  EXPECT_EQ(http_->get("/v1/jobs").json()["jobs"].size(), 0u);

  // A chained sweep's points are fixed: adding some is a 409.
  HttpReply ok = http_->post_json(
      "/v1/sweeps", json{{"base", chain_base(0.1)}, {"axes", axes},
                         {"chain", {{"axis", "control.stress"}, {"order", "up"}}}});
  ASSERT_EQ(ok.status, 202) << ok.body;
  HttpReply add = http_->post_json("/v1/sweeps/" + ok.json()["id"].get<std::string>() + "/points",
                                   json{{"axes", {{"control.stress", {3.0}}}}});
  EXPECT_EQ(add.status, 409) << add.body;
}

}  // namespace
}  // namespace lfdem::testing
