// End-to-end: the real lfdemd on a loopback port. A small job runs to completion and its time
// series and result match the engine run directly on the same spec; invalid specs are refused
// with the field named and nothing stored; idempotency, pagination, token, limits, files.
#include <gtest/gtest.h>

#include <thread>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "harness.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;

class JobsE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
    http_ = std::make_unique<Http>(daemon_->port());
  }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<Http> http_;
};

TEST_F(JobsE2E, SmallJobCompletesWithTheEngineNumbers) {
  json spec = small_spec(0.3);
  spec["name"] = "smoke";
  spec["priority"] = 2;
  HttpReply sub = http_->post_json("/v1/jobs", spec);
  ASSERT_EQ(sub.status, 202) << sub.body;
  json job = sub.json();
  const std::string id = job["id"];
  EXPECT_EQ(sub.location, "/v1/jobs/" + id);
  EXPECT_EQ(job["state"], "queued");
  EXPECT_EQ(job["name"], "smoke");
  EXPECT_EQ(job["priority"], 2);
  EXPECT_FALSE(job["spec"].contains("name"));

  // Served while running as well as after: poll once early.
  EXPECT_EQ(http_->get("/v1/jobs/" + id + "/timeseries").status, 200);
  job = wait_for_job(*http_, id, is_terminal, std::chrono::seconds(90));
  ASSERT_EQ(job["state"], "completed") << job.dump() << daemon_->log();
  EXPECT_EQ(job["attempts"], 1);
  EXPECT_DOUBLE_EQ(job["progress"]["strain"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(job["progress"]["fraction"].get<double>(), 1.0);
  EXPECT_TRUE(job["progress"]["eta_r"].is_number());
  ASSERT_FALSE(job["checkpoints"].empty());  // the final one, for extend
  EXPECT_TRUE(job["finished_at"].is_string());

  const auto expected = run_engine_directly(spec);
  ASSERT_EQ(expected.size(), 31u);

  json ts = http_->get("/v1/jobs/" + id + "/timeseries?format=json").json();
  EXPECT_EQ(ts["columns"].get<std::vector<std::string>>(), engine_columns());
  EXPECT_EQ(max_relative_difference(rows_of(ts), expected), 0.0) << "not identical";

  // And against the real `lfdem run` of the same spec: its CSV (17 digits) is identical.
  {
    json plain = spec;
    plain.erase("name");
    plain.erase("priority");
    const std::string spec_path = dir_.path() + "/cli-spec.json";
    std::ofstream(spec_path) << plain.dump();
    const std::string out = dir_.path() + "/cli-out";
    const std::string cmd = std::string(LFDEM_PATH) + " run " + spec_path + " --out " + out + " 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(out + "/timeseries.csv");
    std::string header, row;
    std::getline(in, header);
    std::vector<std::vector<double>> cli;
    while (std::getline(in, row)) {
      std::vector<double> v;
      std::stringstream cells(row);
      for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
      cli.push_back(v);
    }
    EXPECT_EQ(max_relative_difference(rows_of(ts), cli), 0.0) << "daemon differs from lfdem run";
  }

  // Column selection, strain first, and from_strain.
  json sel = http_->get("/v1/jobs/" + id + "/timeseries?columns=eta_r,N1,N2&from_strain=0.1").json();
  EXPECT_EQ(sel["columns"], json({"strain", "eta_r", "N1", "N2"}));
  ASSERT_EQ(sel["rows"].size(), 21u);
  EXPECT_NEAR(sel["rows"][0][0].get<double>(), 0.1, 1e-12);

  // CSV carries the same numbers (17 significant digits).
  HttpReply csv = http_->get("/v1/jobs/" + id + "/timeseries?format=csv&columns=eta_r");
  ASSERT_EQ(csv.status, 200);
  EXPECT_NE(csv.content_type.find("text/csv"), std::string::npos);
  std::istringstream lines(csv.body);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "strain,eta_r");
  std::size_t n = 0;
  const std::size_t eta_col = 4;  // strain,time,shear_rate,shear_stress,eta_r
  ASSERT_EQ(engine_columns()[eta_col], "eta_r");
  while (std::getline(lines, line)) {
    const double eta = std::stod(line.substr(line.find(',') + 1));
    ASSERT_LT(n, expected.size());
    EXPECT_EQ(eta, expected[n][eta_col]) << "row " << n;
    ++n;
  }
  EXPECT_EQ(n, expected.size());

  // Result: the blocking estimate over strain >= discard_strain (0.05).
  json res = http_->get("/v1/jobs/" + id + "/result").json();
  EXPECT_EQ(res["method"], "blocking");
  EXPECT_EQ(res["final"], true);
  double sum = 0;
  int count = 0;
  for (const auto& r : expected)
    if (r[0] >= 0.05 - 1e-12) {
      sum += r[eta_col];
      ++count;
    }
  EXPECT_EQ(res["window"]["samples"], count);
  EXPECT_NEAR(res["quantities"]["eta_r"]["mean"].get<double>(), sum / count, 1e-9 * sum / count);
  for (const char* q : {"eta_r", "N1", "N2", "pressure", "contacts_per_particle",
                        "frictional_contacts_per_particle"}) {
    ASSERT_TRUE(res["quantities"].contains(q)) << q;
    EXPECT_TRUE(res["quantities"][q]["std_error"].is_number()) << q;
    EXPECT_GE(res["quantities"][q]["blocks"].get<int>(), 8) << q;
    EXPECT_GE(res["quantities"][q]["block_size"].get<int>(), 1) << q;
    EXPECT_TRUE(res["quantities"][q]["plateau"].is_boolean()) << q;
    EXPECT_TRUE(res["quantities"][q]["drift"].is_boolean()) << q;
  }

  // Files: the results file is served, nothing outside the job directory is.
  HttpReply h5 = http_->get("/v1/jobs/" + id + "/files/results.h5");
  EXPECT_EQ(h5.status, 200);
  EXPECT_EQ(h5.body.substr(1, 3), "HDF");
  const std::string ckpt = job["checkpoints"][0]["file"];
  EXPECT_EQ(http_->get("/v1/jobs/" + id + "/files/" + ckpt).status, 200);
  EXPECT_EQ(http_->get("/v1/jobs/" + id + "/files/jobs.db").status, 404);
  EXPECT_EQ(http_->get("/v1/jobs/" + id + "/files/..%2F..%2Fjobs.db").status, 404);
  EXPECT_EQ(http_->get("/v1/jobs/" + id + "/files/results.log").status, 404);
  EXPECT_EQ(http_->get("/v1/jobs/j-424242/files/results.h5").status, 404);
}

TEST_F(JobsE2E, InvalidSpecsAre400WithTheFieldAndNothingIsStored) {
  struct Case {
    json body;
    std::string field;
  };
  std::vector<Case> cases;
  auto with = [](const std::function<void(json&)>& f) {
    json s = small_spec(0.1);
    f(s);
    return s;
  };
  cases.push_back({with([](json& s) { s["model"]["kn"] = -1; }), "model.kn"});
  cases.push_back({with([](json& s) { s["configuration"]["generate"]["phi"] = 0.9; }),
                   "configuration.generate.phi"});
  cases.push_back({with([](json& s) { s["control"]["rate"] = 1.0; }), "control"});
  cases.push_back({with([](json& s) { s["bogus"] = 1; }), "bogus"});
  cases.push_back({with([](json& s) { s["strain"] = "long"; }), "strain"});
  cases.push_back({with([](json& s) { s["name"] = 7; }), "name"});
  cases.push_back({with([](json& s) { s["priority"] = 1.5; }), "priority"});
  cases.push_back({with([](json& s) {
                     s["configuration"] = json{{"file", "relative/conf.dat"}};
                   }),
                   "configuration.file"});
  cases.push_back({with([](json& s) {
                     s["configuration"] = json{{"file", "/nonexistent/conf.dat"}};
                   }),
                   "configuration.file"});
  for (const auto& c : cases) {
    HttpReply r = http_->post_json("/v1/jobs", c.body);
    EXPECT_EQ(r.status, 400) << c.field << ": " << r.body;
    EXPECT_EQ(r.content_type, "application/problem+json");
    json p = r.json();
    EXPECT_EQ(p["field"], c.field) << r.body;
    EXPECT_EQ(p["status"], 400);
    EXPECT_TRUE(p.contains("type") && p.contains("title") && p.contains("detail"));
  }
  HttpReply garbage = http_->post("/v1/jobs", "{not json");
  EXPECT_EQ(garbage.status, 400);
  EXPECT_EQ(garbage.json()["field"], "spec");
  json list = http_->get("/v1/jobs").json();
  EXPECT_TRUE(list["jobs"].empty()) << list.dump();
  EXPECT_TRUE(list["next_cursor"].is_null());

  // Query parameters are validated too.
  EXPECT_EQ(http_->get("/v1/jobs?limit=0").json()["field"], "limit");
  EXPECT_EQ(http_->get("/v1/jobs?state=dreaming").json()["field"], "state");
  EXPECT_EQ(http_->get("/v1/jobs?cursor=garbage").status, 400);

  // A body over the limit is refused before parsing.
  std::string big = "{\"name\":\"" + std::string(2 << 20, 'x') + "\"}";
  EXPECT_EQ(http_->post("/v1/jobs", big).status, 413);
}

TEST_F(JobsE2E, IdempotencyKeyAndPagination) {
  json spec = small_spec(0.02);
  HttpReply a = http_->post("/v1/jobs", spec.dump(), {{"Idempotency-Key", "k-1"}});
  ASSERT_EQ(a.status, 202) << a.body;
  HttpReply b = http_->post("/v1/jobs", spec.dump(), {{"Idempotency-Key", "k-1"}});
  EXPECT_EQ(b.status, 200) << b.body;
  EXPECT_EQ(a.json()["id"], b.json()["id"]);
  EXPECT_EQ(b.location, a.location);
  // The same key with another spec is a conflict, not a silent replay.
  json other = small_spec(0.03);
  EXPECT_EQ(http_->post("/v1/jobs", other.dump(), {{"Idempotency-Key", "k-1"}}).status, 409);

  std::set<std::string> ids = {a.json()["id"].get<std::string>()};
  for (int i = 0; i < 4; ++i) ids.insert(submit(*http_, small_spec(0.02, 1.0, 60, 10 + i)));
  ASSERT_EQ(ids.size(), 5u);
  std::set<std::string> seen;
  std::string cursor;
  int pages = 0;
  do {
    json page = http_->get("/v1/jobs?limit=2" + (cursor.empty() ? "" : "&cursor=" + cursor)).json();
    ASSERT_TRUE(page.contains("jobs")) << page.dump();
    EXPECT_LE(page["jobs"].size(), 2u);
    for (const auto& j : page["jobs"]) EXPECT_TRUE(seen.insert(j["id"]).second);
    cursor = page["next_cursor"].is_string() ? page["next_cursor"].get<std::string>() : "";
    ++pages;
  } while (!cursor.empty() && pages < 10);
  EXPECT_EQ(seen, ids);
  EXPECT_EQ(pages, 3);

  for (const auto& id : ids)
    EXPECT_EQ(wait_for_job(*http_, id, is_terminal, std::chrono::seconds(60))["state"],
              "completed");
  json done = http_->get("/v1/jobs?state=completed&limit=100").json();
  EXPECT_EQ(done["jobs"].size(), 5u);
  EXPECT_TRUE(http_->get("/v1/jobs?state=running").json()["jobs"].empty());
}

TEST_F(JobsE2E, AnEngineErrorMarksTheJobFailedWithItsMessage) {
  json spec = small_spec(0.1);
  // Valid, but the adaptive step it gives falls below the engine's dt floor. (A fixed_dt of
  // 1e-15 did this before; issue 9 made such a fixed step a 400 at submission.)
  spec["integrator"] = json{{"disp_max", 1e-17}};
  const std::string id = submit(*http_, spec);
  ASSERT_FALSE(id.empty());
  json job = wait_for_job(*http_, id, is_terminal, std::chrono::seconds(30));
  EXPECT_EQ(job["state"], "failed");
  ASSERT_TRUE(job["error"].is_string());
  EXPECT_NE(job["error"].get<std::string>().find("time step"), std::string::npos) << job.dump();
  EXPECT_TRUE(job["finished_at"].is_string());
  EXPECT_EQ(http_->post("/v1/jobs/" + id + "/resume", "").status, 409);
  // The worker records the failure, then lets go of the job: /healthz's count of running jobs
  // reaches 0 a moment later, never stays at 1.
  json health;
  for (int i = 0; i < 100; ++i) {
    health = http_->get("/healthz").json();
    if (health["running"] == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(health["running"], 0) << health.dump();
}

TEST_F(JobsE2E, HealthMetricsAndOpenApi) {
  HttpReply h = http_->get("/healthz");
  EXPECT_EQ(h.status, 200);
  EXPECT_EQ(h.json()["status"], "ok");
  HttpReply m = http_->get("/metrics");
  EXPECT_EQ(m.status, 200);
  EXPECT_NE(m.body.find("lfdem_jobs{state=\"queued\"}"), std::string::npos);
  EXPECT_NE(m.body.find("lfdem_queue_length"), std::string::npos);
  EXPECT_NE(m.body.find("lfdem_steps_per_second"), std::string::npos);
  json api = http_->get("/v1/openapi.json").json();
  EXPECT_TRUE(api["paths"].contains("/v1/jobs/{id}/events"));
  HttpReply missing = http_->get("/v1/nothing");
  EXPECT_EQ(missing.status, 404);
  EXPECT_EQ(missing.content_type, "application/problem+json");
}

TEST(TokenE2E, EveryRouteButHealthNeedsTheBearerToken) {
  TempDir dir;
  {
    std::ofstream(dir.file("token")) << "s3cret-token\n";
  }
  DaemonProcess d(dir.file("data"), {"--token-file", dir.file("token")});
  ASSERT_TRUE(d.start()) << d.log();
  Http anon(d.port());
  Http wrong(d.port(), "nope");
  Http good(d.port(), "s3cret-token");
  const std::string body = small_spec(0.02).dump();
  HttpReply r = anon.post("/v1/jobs", body);
  EXPECT_EQ(r.status, 401);
  EXPECT_EQ(r.content_type, "application/problem+json");
  EXPECT_EQ(wrong.post("/v1/jobs", body).status, 401);
  EXPECT_TRUE(anon.get("/v1/jobs").json()["jobs"].empty());
  HttpReply ok = good.post("/v1/jobs", body);
  ASSERT_EQ(ok.status, 202);
  const std::string id = ok.json()["id"];
  // Reads need the token too (issue 9): results are data.
  EXPECT_EQ(anon.get("/v1/jobs/" + id).status, 401);
  EXPECT_EQ(wrong.get("/v1/jobs/" + id).status, 401);
  EXPECT_EQ(good.get("/v1/jobs/" + id).status, 200);
  EXPECT_EQ(anon.post("/v1/jobs/" + id + "/cancel", "").status, 401);
  EXPECT_EQ(anon.post("/v1/jobs/" + id + "/extend", "{\"strain\":1}").status, 401);
}

}  // namespace
}  // namespace lfdem::testing
