// End-to-end: sweeps through the real lfdemd on a loopback port. A 4-point sweep completes and
// its table carries exactly each job's /result numbers; cancel leaves no job running; added
// points run alone and a point equal to a completed job reuses it; bad sweeps are 400s naming
// the axis with nothing stored; an unreadable job directory marks its point only; a failed
// point is retried; Idempotency-Key replays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "harness.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using std::chrono::seconds;

class SweepsE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
    http_ = std::make_unique<Http>(daemon_->port());
  }

  // POSTs a sweep; returns its document (status checked by the caller through `status`).
  json submit_sweep(const json& body, int* status = nullptr) {
    HttpReply r = http_->post_json("/v1/sweeps", body);
    if (status) *status = r.status;
    return r.json();
  }

  json wait_for_sweep(const std::string& id, const std::function<bool(const json&)>& pred,
                      seconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    json doc;
    while (std::chrono::steady_clock::now() < until) {
      doc = http_->get("/v1/sweeps/" + id).json();
      if (pred(doc)) return doc;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return doc;
  }

  static bool all_closed(const json& sweep) {
    if (!sweep.contains("points")) return false;
    for (const auto& p : sweep["points"])
      if (p["state"] != "completed" && p["state"] != "failed" && p["state"] != "cancelled")
        return false;
    return true;
  }

  std::size_t job_count() { return http_->get("/v1/jobs?limit=1000").json()["jobs"].size(); }
  std::size_t sweep_count() { return http_->get("/v1/sweeps").json()["sweeps"].size(); }

  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<Http> http_;
};

// The column index of `name` in a table document.
std::size_t col(const json& table, const std::string& name) {
  const auto& c = table["columns"];
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cur;
    for (char ch : line) {
      if (ch == ',') {
        cells.push_back(cur);
        cur.clear();
      } else {
        cur.push_back(ch);
      }
    }
    cells.push_back(cur);
    rows.push_back(std::move(cells));
  }
  return rows;
}

TEST_F(SweepsE2E, FourPointSweepCompletesAndItsTableAgreesWithEveryResult) {
  // Axes given out of alphabetical order: the sweep keeps the user's order.
  json body{{"name", "small flow curve"},
            {"base", small_spec(0.12, 1.0, 40)},
            {"axes", json::object()}};
  body["axes"]["control.stress"] = json::array({0.5, 3});
  body["axes"]["configuration.generate.phi"] = json::array({0.45, 0.5});
  const std::string text = R"({"name":"small flow curve","base":)" + body["base"].dump() +
                           R"(,"axes":{"control.stress":[0.5,3],"configuration.generate.phi":[0.45,0.5]}})";
  HttpReply r = http_->post("/v1/sweeps", text);
  ASSERT_EQ(r.status, 202) << r.body;
  json sweep = r.json();
  const std::string id = sweep["id"];
  EXPECT_EQ(r.location, "/v1/sweeps/" + id);
  EXPECT_LT(r.body.find("\"control.stress\""), r.body.find("\"configuration.generate.phi\""));
  ASSERT_EQ(sweep["points"].size(), 4u);
  EXPECT_EQ(sweep["mode"], "product");
  EXPECT_EQ(sweep["points"][1]["values"]["control.stress"], 0.5);
  EXPECT_EQ(sweep["points"][1]["values"]["configuration.generate.phi"], 0.5);
  std::set<std::string> ids;
  for (const auto& p : sweep["points"]) ids.insert(p["job_id"].get<std::string>());
  EXPECT_EQ(ids.size(), 4u);
  // Each job's spec is the base with the point's values set.
  json job2 = http_->get("/v1/jobs/" + sweep["points"][2]["job_id"].get<std::string>()).json();
  EXPECT_EQ(job2["spec"]["control"]["stress"], 3);
  EXPECT_EQ(job2["spec"]["configuration"]["generate"]["phi"], 0.45);

  sweep = wait_for_sweep(id, all_closed, seconds(150));
  ASSERT_EQ(sweep["state"], "completed") << sweep.dump();
  EXPECT_EQ(sweep["counts"]["completed"], 4);
  EXPECT_DOUBLE_EQ(sweep["progress"]["fraction"].get<double>(), 1.0);
  EXPECT_NEAR(sweep["progress"]["strain_planned"].get<double>(), 4 * 0.12, 1e-12);

  json table = http_->get("/v1/sweeps/" + id + "/table?format=json").json();
  ASSERT_EQ(table["rows"].size(), 4u) << table.dump();
  EXPECT_EQ(table["columns"][1], "control.stress");
  EXPECT_EQ(table["columns"][2], "configuration.generate.phi");
  const std::string csv_text = http_->get("/v1/sweeps/" + id + "/table?format=csv").body;
  const auto csv = parse_csv(csv_text);
  ASSERT_EQ(csv.size(), 5u) << csv_text;
  ASSERT_EQ(csv[0].size(), table["columns"].size());
  int compared = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const json& row = table["rows"][i];
    ASSERT_EQ(row.size(), table["columns"].size());
    const std::string job_id = row[col(table, "job_id")];
    EXPECT_EQ(job_id, sweep["points"][i]["job_id"]);
    EXPECT_EQ(row[col(table, "state")], "completed");
    EXPECT_TRUE(row[col(table, "error")].is_null());
    json result = http_->get("/v1/jobs/" + job_id + "/result").json();
    json job = http_->get("/v1/jobs/" + job_id).json();
    EXPECT_EQ(row[col(table, "strain")], job["progress"]["strain"]);
    for (auto it = result["quantities"].begin(); it != result["quantities"].end(); ++it) {
      for (const char* cell : {"mean", "std_error", "drift"}) {
        const std::string name = it.key() + "_" + cell;
        const json expected = it.value().value(cell, json());
        const json& got = row[col(table, name)];
        EXPECT_EQ(got, expected) << name << " of " << job_id;
        const std::string& c = csv[i + 1][col(table, name)];
        if (expected.is_number()) {
          EXPECT_EQ(std::strtod(c.c_str(), nullptr), expected.get<double>()) << name;
          ++compared;
        } else if (expected.is_boolean()) {
          EXPECT_EQ(c, expected.get<bool>() ? "1" : "0");
        } else {
          EXPECT_EQ(c, "") << name;
        }
      }
    }
  }
  EXPECT_GE(compared, 4 * 8);  // at least a mean for every quantity of every row

  // Two phis: the jamming fit says it needs three phi values (it said "at least 3 points are
  // needed, got 2" of this sweep of four points).
  HttpReply fit = http_->post_json("/v1/analysis/jamming-fit",
                                   {{"sweep", id}, {"stress_min", 0}, {"stress_max", 100}});
  EXPECT_EQ(fit.status, 400) << fit.body;
  EXPECT_EQ(fit.json()["field"], "sweep");
  const std::string detail = fit.json().value("detail", "");
  EXPECT_NE(detail.find("sweep " + id + ": the jamming fit needs at least 3 phi values with a "
                        "completed point whose measured stress lies in [0, 100] and an eta_r above 1, "
                        "and has 2 (phi 0.45, 0.5): add phi values to the sweep (lfdemctl sweep "
                        "add " + id),
            std::string::npos)
      << detail;
}

// Points that stop early by their until rule have run all they will: the sweep's progress is
// full (it stayed at strain/max_strain, 1/20 here, before).
TEST_F(SweepsE2E, ASweepWhosePointsAllConvergedByUntilIsFullyDone) {
  json base{{"configuration",
             {{"generate",
               {{"particles", 30}, {"phi", 0.3}, {"size_ratio", 1.4}, {"large_fraction", 0.5},
                {"seed", 3}}}}},
            {"control", {{"stress", 1.0}}},
            {"strain", 1.0},
            {"until", {{"rel_error", 0.5}, {"max_strain", 20.0}}},
            {"output", {{"every_strain", 0.1}, {"checkpoint_every_strain", 0.5}}},
            {"analysis", {{"discard_strain", 0.2}}}};
  int status = 0;
  json sweep = submit_sweep({{"base", base}, {"axes", {{"control.stress", json::array({1, 2})}}}},
                            &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  const std::string id = sweep["id"];
  sweep = wait_for_sweep(id, all_closed, seconds(120));
  ASSERT_EQ(sweep["counts"]["completed"], 2) << sweep.dump();
  double ran = 0;
  for (const auto& p : sweep["points"]) {
    const std::string job_id = p["job_id"];
    ASSERT_EQ(http_->get("/v1/jobs/" + job_id + "/result").json()["stopped"], "converged");
    EXPECT_LT(p["strain"].get<double>(), p["target_strain"].get<double>());  // stopped early
    ran += p["strain"].get<double>();
  }
  EXPECT_DOUBLE_EQ(sweep["progress"]["fraction"].get<double>(), 1.0) << sweep["progress"].dump();
  EXPECT_DOUBLE_EQ(sweep["progress"]["strain_done"].get<double>(), ran);
  EXPECT_DOUBLE_EQ(sweep["progress"]["strain_planned"].get<double>(), ran);
  EXPECT_EQ(sweep["state"], "completed");
}

TEST_F(SweepsE2E, CancelLeavesNoJobRunning) {
  json body{{"base", small_spec(50, 1.0, 40)},
            {"axes", {{"control.stress", json::array({1, 2, 4})}}}};
  int status = 0;
  json sweep = submit_sweep(body, &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  const std::string id = sweep["id"];
  sweep = wait_for_sweep(id, [](const json& s) { return s["counts"]["running"] == 1; }, seconds(30));
  ASSERT_EQ(sweep["state"], "running") << sweep.dump();

  // Pause takes the running and the queued jobs; resume queues them all again.
  json paused = http_->post("/v1/sweeps/" + id + "/pause", "").json();
  EXPECT_EQ(paused["changed"].size(), 3u) << paused.dump();
  EXPECT_EQ(paused["sweep"]["state"], "paused");
  sweep = wait_for_sweep(id, [](const json& s) { return s["counts"]["paused"] == 3; }, seconds(20));
  EXPECT_EQ(sweep["counts"]["paused"], 3) << sweep.dump();
  json resumed = http_->post("/v1/sweeps/" + id + "/resume", "").json();
  EXPECT_EQ(resumed["changed"].size(), 3u) << resumed.dump();
  for (const auto& c : resumed["changed"]) EXPECT_EQ(c["to"], "queued");
  sweep = wait_for_sweep(id, [](const json& s) { return s["counts"]["running"] == 1; }, seconds(30));

  HttpReply r = http_->post("/v1/sweeps/" + id + "/cancel", "");
  ASSERT_EQ(r.status, 200) << r.body;
  json reply = r.json();
  EXPECT_EQ(reply["action"], "cancel");
  EXPECT_EQ(reply["changed"].size(), 3u) << reply.dump();
  EXPECT_EQ(reply["sweep"]["state"], "cancelled");
  // The worker honours the cancel: nothing runs a moment later, and nothing starts.
  const auto until = std::chrono::steady_clock::now() + seconds(20);
  while (http_->get("/healthz").json()["running"] != 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(http_->get("/healthz").json()["running"], 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(http_->get("/v1/jobs?state=running").json()["jobs"].empty());
  EXPECT_TRUE(http_->get("/v1/jobs?state=queued").json()["jobs"].empty());
  const json cancelled = http_->get("/v1/sweeps/" + id).json();
  EXPECT_EQ(cancelled["counts"]["cancelled"], 3);
  // Every point stopped for good: the progress is full, not the running one's share of 3 x 50.
  EXPECT_DOUBLE_EQ(cancelled["progress"]["fraction"].get<double>(), 1.0) << cancelled.dump();
  // A second cancel changes nothing and says so.
  json again = http_->post("/v1/sweeps/" + id + "/cancel", "").json();
  EXPECT_TRUE(again["changed"].empty());
  EXPECT_EQ(again["unchanged"].size(), 3u);
}

TEST_F(SweepsE2E, AddedPointsRunAloneAndAPointEqualToACompletedJobReusesIt) {
  const json base = small_spec(0.06, 1.0, 40);
  json single = base;
  single["control"]["stress"] = 2;
  const std::string lone = submit(*http_, single);
  ASSERT_FALSE(lone.empty());
  ASSERT_EQ(wait_for_job(*http_, lone, is_terminal, seconds(60))["state"], "completed");

  int status = 0;
  json sweep = submit_sweep({{"base", base}, {"axes", {{"control.stress", json::array({1})}}}},
                            &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  const std::string id = sweep["id"];
  sweep = wait_for_sweep(id, all_closed, seconds(60));
  ASSERT_EQ(sweep["state"], "completed") << sweep.dump();
  const json first = http_->get("/v1/jobs/" + sweep["points"][0]["job_id"].get<std::string>()).json();
  ASSERT_EQ(job_count(), 2u);

  // stress 1 is there already; stress 2 equals the lone completed job: no new job at all.
  HttpReply r = http_->post_json("/v1/sweeps/" + id + "/points",
                                 {{"axes", {{"control.stress", json::array({2, 1})}}}});
  ASSERT_EQ(r.status, 200) << r.body;
  json doc = r.json();
  EXPECT_EQ(doc["added"], json::array({1}));
  ASSERT_EQ(doc["points"].size(), 2u);
  EXPECT_EQ(doc["points"][1]["job_id"], lone);
  EXPECT_EQ(doc["points"][1]["reused"], true);
  EXPECT_EQ(doc["points"][1]["state"], "completed");
  EXPECT_EQ(doc["points"][0]["reused"], false);
  EXPECT_EQ(doc["axes"]["control.stress"], json::array({1, 2}));
  EXPECT_EQ(job_count(), 2u);

  // An explicit new point runs, alone.
  r = http_->post_json("/v1/sweeps/" + id + "/points",
                       {{"points", json::array({{{"control.stress", 4}}})}});
  ASSERT_EQ(r.status, 200) << r.body;
  doc = r.json();
  EXPECT_EQ(doc["added"], json::array({2}));
  EXPECT_EQ(job_count(), 3u);
  sweep = wait_for_sweep(id, all_closed, seconds(60));
  ASSERT_EQ(sweep["state"], "completed") << sweep.dump();
  // The old points' jobs were not run again.
  const json first_after = http_->get("/v1/jobs/" + first["id"].get<std::string>()).json();
  EXPECT_EQ(first_after["attempts"], first["attempts"]);
  EXPECT_EQ(first_after["finished_at"], first["finished_at"]);
  EXPECT_EQ(http_->get("/v1/jobs/" + lone).json()["attempts"], 1);
  EXPECT_EQ(http_->get("/v1/sweeps/" + id + "/table").json()["rows"].size(), 3u);

  // A second sweep over the same points makes no job and reuses all three.
  sweep = submit_sweep({{"base", base}, {"axes", {{"control.stress", json::array({1, 2, 4})}}}},
                       &status);
  ASSERT_EQ(status, 202);
  for (const auto& p : sweep["points"]) EXPECT_EQ(p["reused"], true) << p.dump();
  EXPECT_EQ(job_count(), 3u);
}

TEST_F(SweepsE2E, BadSweepsAre400sNamingTheAxisWithNothingStored) {
  const json base = small_spec(0.1);
  struct Case {
    json axes;
    std::string mode;
    std::string field;
    std::string in_detail;
  };
  const std::vector<Case> cases = {
      {{{"control.stres", json::array({1})}}, "product", "control.stres", "grid point 0"},
      {{{"control.stress", json::array({1, -2})}}, "product", "control.stress", "grid point 1"},
      {{{"model.no_such_key", json::array({1})}}, "product", "model.no_such_key", "grid point 0"},
      {{{"strain.deeper", json::array({1})}}, "product", "strain.deeper", "not an object"},
      {{{"control.stress", json::array({1, 2})}, {"configuration.generate.phi", json::array({0.5})}},
       "zip", "axes", "equal length"},
      {{{"control.stress", json::array()}}, "product", "control.stress", "non-empty"},
  };
  for (const Case& c : cases) {
    HttpReply r = http_->post_json("/v1/sweeps",
                                   {{"base", base}, {"axes", c.axes}, {"mode", c.mode}});
    EXPECT_EQ(r.status, 400) << c.axes.dump() << " " << r.body;
    json p = r.json();
    EXPECT_EQ(p["field"], c.field) << r.body;
    EXPECT_NE(p["detail"].get<std::string>().find(c.in_detail), std::string::npos) << r.body;
  }
  // The parser's reason reaches the user.
  json neg = http_->post_json("/v1/sweeps", {{"base", base},
                                             {"axes", {{"control.stress", json::array({1, -2})}}}})
                 .json();
  EXPECT_NE(neg["detail"].get<std::string>().find("control.stress=-2"), std::string::npos)
      << neg.dump();
  EXPECT_EQ(http_->post_json("/v1/sweeps", {{"base", base}, {"axes", {{"control.stress", {1}}}},
                                            {"replicas", 0}})
                .json()["field"],
            "replicas");
  EXPECT_EQ(http_->post_json("/v1/sweeps", {{"base", base}, {"axes", {{"control.stress", {1}}}},
                                            {"shape", "x"}})
                .json()["field"],
            "shape");
  EXPECT_EQ(job_count(), 0u);
  EXPECT_EQ(sweep_count(), 0u);
}

TEST_F(SweepsE2E, AnUnreadableJobDirectoryMarksItsPointAndTheTableStillAnswers) {
  int status = 0;
  json sweep = submit_sweep({{"base", small_spec(0.06, 1.0, 40)},
                             {"axes", {{"control.stress", json::array({1, 2})}}}},
                            &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  const std::string id = sweep["id"];
  sweep = wait_for_sweep(id, all_closed, seconds(60));
  ASSERT_EQ(sweep["state"], "completed") << sweep.dump();
  const std::string broken = sweep["points"][1]["job_id"];
  const std::string dir = daemon_->data_dir() + "/jobs/" + broken;
  ASSERT_TRUE(std::filesystem::is_directory(dir));
  std::filesystem::remove_all(dir);
  { std::ofstream(dir) << "not a directory\n"; }

  HttpReply r = http_->get("/v1/sweeps/" + id + "/table");
  ASSERT_EQ(r.status, 200) << r.body;
  json table = r.json();
  ASSERT_EQ(table["rows"].size(), 2u);
  const json& good = table["rows"][0];
  const json& bad = table["rows"][1];
  EXPECT_TRUE(good[col(table, "error")].is_null());
  EXPECT_TRUE(good[col(table, "eta_r_mean")].is_number());
  ASSERT_TRUE(bad[col(table, "error")].is_string()) << bad.dump();
  EXPECT_NE(bad[col(table, "error")].get<std::string>().find(broken), std::string::npos);
  EXPECT_TRUE(bad[col(table, "eta_r_mean")].is_null());
  EXPECT_TRUE(bad[col(table, "eta_r_std_error")].is_null());
  EXPECT_EQ(bad[col(table, "job_id")], broken);
  HttpReply csv = http_->get("/v1/sweeps/" + id + "/table?format=csv");
  EXPECT_EQ(csv.status, 200);
  EXPECT_EQ(parse_csv(csv.body).size(), 3u);
  HttpReply status_doc = http_->get("/v1/sweeps/" + id);
  EXPECT_EQ(status_doc.status, 200);
  EXPECT_EQ(status_doc.json()["state"], "completed");
  EXPECT_EQ(http_->get("/v1/sweeps").status, 200);
}

TEST_F(SweepsE2E, AFailedPointShowsItsReasonTheRestCarryOnAndRetryRequeuesIt) {
  // The integrator axis takes whole objects: {} is the default, a disp_max of 1e-17 is valid
  // but gives steps below the engine's dt floor, so that point fails at run time. (A fixed_dt
  // of 1e-15 did this before; issue 9 made such a fixed step a 400 at submission.)
  int status = 0;
  json sweep = submit_sweep(
      {{"base", small_spec(0.06, 1.0, 40)},
       {"axes", {{"integrator", json::array({json{{"disp_max", 1e-17}}, json::object()})}}}},
      &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  const std::string id = sweep["id"];
  sweep = wait_for_sweep(id, all_closed, seconds(60));
  ASSERT_EQ(sweep["points"][0]["state"], "failed") << sweep.dump();
  ASSERT_EQ(sweep["points"][1]["state"], "completed") << sweep.dump();
  EXPECT_EQ(sweep["state"], "failed");
  ASSERT_TRUE(sweep["points"][0]["error"].is_string());
  EXPECT_NE(sweep["points"][0]["error"].get<std::string>().find("time step"), std::string::npos);
  EXPECT_TRUE(sweep["points"][1]["error"].is_null());
  json table = http_->get("/v1/sweeps/" + id + "/table").json();
  EXPECT_NE(table["rows"][0][col(table, "error")].get<std::string>().find("time step"),
            std::string::npos);
  EXPECT_TRUE(table["rows"][1][col(table, "eta_r_mean")].is_number());

  const std::string failed = sweep["points"][0]["job_id"];
  HttpReply r = http_->post("/v1/sweeps/" + id + "/retry", "");
  ASSERT_EQ(r.status, 200) << r.body;
  json reply = r.json();
  ASSERT_EQ(reply["changed"].size(), 1u) << reply.dump();
  EXPECT_EQ(reply["changed"][0]["job_id"], failed);
  EXPECT_EQ(reply["changed"][0]["from"], "failed");
  EXPECT_EQ(reply["changed"][0]["to"], "queued");
  EXPECT_EQ(reply["unchanged"].size(), 1u);
  // The same job runs again (a second attempt) and, the spec being what it is, fails again.
  json job = wait_for_job(*http_, failed,
                          [](const json& j) { return j["attempts"] == 2 && is_terminal(j); },
                          seconds(60));
  EXPECT_EQ(job["attempts"], 2) << job.dump();
  EXPECT_EQ(job["state"], "failed");
  EXPECT_EQ(http_->get("/v1/jobs/" + sweep["points"][1]["job_id"].get<std::string>())
                .json()["attempts"],
            1);
}

TEST_F(SweepsE2E, IdempotencyKeyReplaysTheFirstSweepAndRefusesAnotherBody) {
  json body{{"base", small_spec(50, 1.0, 40)},
            {"axes", {{"control.stress", json::array({1, 2})}}},
            {"replicas", 2}};
  const std::vector<std::pair<std::string, std::string>> key = {{"Idempotency-Key", "study-7"}};
  HttpReply a = http_->post("/v1/sweeps", body.dump(), key);
  ASSERT_EQ(a.status, 202) << a.body;
  EXPECT_FALSE(a.replayed);
  json first = a.json();
  ASSERT_EQ(first["points"].size(), 4u);
  // Replicas: generator seeds base + r, replica numbers on the points.
  json r1 = http_->get("/v1/jobs/" + first["points"][1]["job_id"].get<std::string>()).json();
  EXPECT_EQ(first["points"][1]["replica"], 1);
  EXPECT_EQ(r1["spec"]["configuration"]["generate"]["seed"], 4);
  HttpReply b = http_->post("/v1/sweeps", body.dump(), key);
  ASSERT_EQ(b.status, 200) << b.body;
  EXPECT_TRUE(b.replayed);
  EXPECT_EQ(b.json()["id"], first["id"]);
  EXPECT_EQ(job_count(), 4u);
  body["replicas"] = 1;
  HttpReply c = http_->post("/v1/sweeps", body.dump(), key);
  EXPECT_EQ(c.status, 409) << c.body;
  EXPECT_EQ(sweep_count(), 1u);
  EXPECT_EQ(job_count(), 4u);
  http_->post("/v1/sweeps/" + first["id"].get<std::string>() + "/cancel", "");

  // zip pairs the axes element-wise.
  json zip = submit_sweep({{"base", small_spec(50, 1.0, 40)},
                           {"mode", "zip"},
                           {"axes", {{"control.stress", json::array({1, 3})},
                                     {"configuration.generate.phi", json::array({0.45, 0.5})}}}});
  ASSERT_EQ(zip["points"].size(), 2u) << zip.dump();
  EXPECT_EQ(zip["points"][1]["values"]["control.stress"], 3);
  EXPECT_EQ(zip["points"][1]["values"]["configuration.generate.phi"], 0.5);
  const std::string zid = zip["id"];
  // Adding to a zip sweep takes one new value per axis, element-wise.
  HttpReply more = http_->post_json(
      "/v1/sweeps/" + zid + "/points",
      {{"axes", {{"control.stress", json::array({5})},
                 {"configuration.generate.phi", json::array({0.47})}}}});
  ASSERT_EQ(more.status, 200) << more.body;
  EXPECT_EQ(more.json()["added"], json::array({2}));
  EXPECT_EQ(more.json()["points"][2]["values"]["configuration.generate.phi"], 0.47);
  const std::size_t jobs_before = job_count();
  HttpReply half = http_->post_json("/v1/sweeps/" + zid + "/points",
                                    {{"axes", {{"control.stress", json::array({6})}}}});
  EXPECT_EQ(half.status, 400);
  EXPECT_EQ(half.json()["field"], "axes") << half.body;
  HttpReply new_axis = http_->post_json("/v1/sweeps/" + zid + "/points",
                                        {{"axes", {{"model.friction", json::array({0.5})}}}});
  EXPECT_EQ(new_axis.json()["field"], "model.friction") << new_axis.body;
  HttpReply partial = http_->post_json("/v1/sweeps/" + zid + "/points",
                                       {{"points", json::array({{{"control.stress", 7}}})}});
  EXPECT_EQ(partial.json()["field"], "points") << partial.body;
  HttpReply refused = http_->post_json(
      "/v1/sweeps/" + zid + "/points",
      {{"points", json::array({{{"control.stress", -7}, {"configuration.generate.phi", 0.5}}})}});
  EXPECT_EQ(refused.status, 400);
  EXPECT_EQ(refused.json()["field"], "control.stress") << refused.body;
  EXPECT_NE(refused.json()["detail"].get<std::string>().find("grid point 3"), std::string::npos);
  EXPECT_EQ(job_count(), jobs_before);
  EXPECT_EQ(http_->get("/v1/sweeps/" + zid).json()["points"].size(), 3u);
  http_->post("/v1/sweeps/" + zid + "/cancel", "");
  const json api = http_->get("/v1/openapi.json").json();
  for (const char* path : {"/v1/sweeps", "/v1/sweeps/{id}", "/v1/sweeps/{id}/table",
                           "/v1/sweeps/{id}/points", "/v1/sweeps/{id}/retry"})
    EXPECT_TRUE(api["paths"].contains(path)) << path;
}

TEST_F(SweepsE2E, JammingFitOfASweepAveragesEtaPerPhiOverTheStressWindow) {
  json base = small_spec(0.3, 1.0, 40);
  int status = 0;
  json sweep = submit_sweep(
      {{"base", base},
       {"axes", {{"configuration.generate.phi", json::array({0.42, 0.47, 0.52})},
                 {"control.stress", json::array({0.5, 2, 8})}}}},
      &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  const std::string id = sweep["id"];
  sweep = wait_for_sweep(id, all_closed, seconds(170));
  ASSERT_EQ(sweep["state"], "completed") << sweep.dump();

  // The expected points, from each job's /result: per phi, the mean eta_r over the points
  // with stress in [lo, hi].
  auto expected_points = [&](double lo, double hi) {
    std::map<double, std::pair<double, int>> acc;
    for (const auto& p : sweep["points"]) {
      const double stress = p["values"]["control.stress"];
      if (stress < lo || stress > hi) continue;
      json result = http_->get("/v1/jobs/" + p["job_id"].get<std::string>() + "/result").json();
      auto& a = acc[p["values"]["configuration.generate.phi"].get<double>()];
      a.first += result["quantities"]["eta_r"]["mean"].get<double>();
      a.second += 1;
    }
    json pts = json::array();
    for (const auto& [phi, a] : acc) pts.push_back(json::array({phi, a.first / a.second}));
    return pts;
  };
  for (const auto& window : {std::pair<double, double>{1, 10}, {0.1, 100}}) {
    HttpReply r = http_->post_json("/v1/analysis/jamming-fit",
                                   {{"sweep", id}, {"stress_min", window.first},
                                    {"stress_max", window.second}});
    ASSERT_EQ(r.status, 200) << r.body;
    const json fit = r.json();
    const json pts = expected_points(window.first, window.second);
    ASSERT_EQ(fit["points"].size(), 3u) << fit.dump();
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(fit["points"][i][0], pts[i][0]);
      EXPECT_NEAR(fit["points"][i][1].get<double>(), pts[i][1].get<double>(),
                  1e-12 * pts[i][1].get<double>());
    }
    EXPECT_EQ(fit["sweep"]["groups"][0]["points"], window.first == 1 ? 2 : 3);
    // The same fit as the points form on those numbers.
    const json direct =
        http_->post_json("/v1/analysis/jamming-fit", {{"points", fit["points"]}}).json();
    ASSERT_TRUE(direct.contains("phi_j")) << direct.dump();
    EXPECT_EQ(fit["phi_j"], direct["phi_j"]);
    EXPECT_GT(fit["phi_j"].get<double>(), 0.52);
  }
  HttpReply none = http_->post_json("/v1/analysis/jamming-fit",
                                    {{"sweep", id}, {"stress_min", 20}, {"stress_max", 30}});
  EXPECT_EQ(none.status, 400);
  EXPECT_EQ(none.json()["field"], "sweep");
  HttpReply upside = http_->post_json("/v1/analysis/jamming-fit",
                                      {{"sweep", id}, {"stress_min", 3}, {"stress_max", 1}});
  EXPECT_EQ(upside.json()["field"], "stress_min");
  EXPECT_EQ(http_->post_json("/v1/analysis/jamming-fit",
                             {{"sweep", "s-000099"}, {"stress_min", 1}, {"stress_max", 2}})
                .status,
            404);
}

// A rate-controlled sweep: its table carries the measured stress with its error in every row,
// the jamming fit takes a window on the measured rate or stress, and the Wyart-Cates fit reads
// every row at its measured stress.
TEST_F(SweepsE2E, ARateSweepHasTheMeasuredStressAndItsFitsGroupByTheMeasuredWindow) {
  json base = small_spec(0.3, 1.0, 40);
  base["control"] = {{"rate", 1.0}};
  int status = 0;
  json sweep = submit_sweep(
      {{"base", base},
       {"axes", {{"control.rate", json::array({0.5, 2, 8, 30})},
                 {"configuration.generate.phi", json::array({0.42, 0.47, 0.52})}}}},
      &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  const std::string id = sweep["id"];
  sweep = wait_for_sweep(id, all_closed, seconds(170));
  ASSERT_EQ(sweep["state"], "completed") << sweep.dump();

  const json table = http_->get("/v1/sweeps/" + id + "/table?format=json").json();
  ASSERT_EQ(table["rows"].size(), 12u);
  std::map<double, std::vector<double>> stress_by_rate;
  for (const auto& row : table["rows"]) {
    const double rate = row[col(table, "control.rate")];
    ASSERT_TRUE(row[col(table, "shear_stress_mean")].is_number()) << row.dump();
    ASSERT_TRUE(row[col(table, "shear_stress_std_error")].is_number()) << row.dump();
    EXPECT_GT(row[col(table, "shear_stress_mean")].get<double>(), 0);
    EXPECT_NEAR(row[col(table, "shear_rate_mean")].get<double>(), rate, 1e-6 * rate);
    EXPECT_TRUE(row[col(table, "replicas")].is_null());
    stress_by_rate[rate].push_back(row[col(table, "shear_stress_mean")].get<double>());
  }

  // A rate window [1, 10] holds the rates 2 and 8 of every phi.
  HttpReply r = http_->post_json("/v1/analysis/jamming-fit",
                                 {{"sweep", id}, {"rate_min", 1}, {"rate_max", 10}});
  ASSERT_EQ(r.status, 200) << r.body;
  json fit = r.json();
  EXPECT_EQ(fit["sweep"]["window"], "rate");
  EXPECT_EQ(fit["weights"], "se");
  ASSERT_EQ(fit["sweep"]["groups"].size(), 3u);
  for (const auto& g : fit["sweep"]["groups"]) {
    EXPECT_EQ(g["points"], 2);
    EXPECT_EQ(g["job_ids"].size(), 2u);
    EXPECT_GT(g["eta_r_se"].get<double>(), 0);
  }
  EXPECT_TRUE(fit["bootstrap_std_error"].is_number());
  EXPECT_EQ(fit["normalized_residuals"].size(), 3u);
  // The same fit as the points form on the groups' triples.
  const json direct =
      http_->post_json("/v1/analysis/jamming-fit", {{"points", fit["points"]}}).json();
  EXPECT_EQ(direct["phi_j"], fit["phi_j"]);
  // A stress window around every measured stress of the two fastest rates picks those rows.
  double lo = 1e300, hi = 0;
  for (double rate : {8.0, 30.0})
    for (double sg : stress_by_rate[rate]) lo = std::min(lo, sg), hi = std::max(hi, sg);
  double below = 0;
  for (double rate : {0.5, 2.0})
    for (double sg : stress_by_rate[rate]) below = std::max(below, sg);
  if (below < lo) {  // the stress grows with the rate at every phi here
    const json by_stress = http_->post_json("/v1/analysis/jamming-fit",
                                            {{"sweep", id}, {"stress_min", lo}, {"stress_max", hi}})
                               .json();
    ASSERT_TRUE(by_stress.contains("sweep")) << by_stress.dump();
    EXPECT_EQ(by_stress["sweep"]["window"], "stress");
    for (const auto& g : by_stress["sweep"]["groups"]) EXPECT_EQ(g["points"], 2);
  }
  HttpReply both = http_->post_json(
      "/v1/analysis/jamming-fit",
      {{"sweep", id}, {"rate_min", 1}, {"rate_max", 10}, {"stress_min", 1}, {"stress_max", 2}});
  EXPECT_EQ(both.status, 400);
  EXPECT_EQ(both.json()["field"], "rate_min");

  // Wyart-Cates over every row; each point carries the measured frictional fraction.
  HttpReply wc = http_->post_json("/v1/analysis/wyart-cates", {{"sweep", id}});
  ASSERT_EQ(wc.status, 200) << wc.body;
  const json w = wc.json();
  for (const char* k : {"phi_j0", "phi_jmu", "sigma_star", "beta"}) {
    EXPECT_TRUE(w[k].is_number()) << k;
    EXPECT_TRUE(w["std_errors"].contains(k)) << k;
  }
  ASSERT_EQ(w["points"].size(), 12u);
  for (const auto& p : w["points"]) {
    EXPECT_TRUE(p["sigma"].is_number());
    EXPECT_EQ(p["job_ids"].size(), 1u);
    if (p["f_measured"].is_number()) {
      EXPECT_GE(p["f_measured"].get<double>(), 0);
      EXPECT_LE(p["f_measured"].get<double>(), 1);
    }
  }
}

// Replicas: after each point's replica rows one aggregated row, the mean of their means with
// the larger of the propagated and the between-replica error; the fits use those rows.
TEST_F(SweepsE2E, ReplicasAreAggregatedInTheTableAndTheFitsUseTheAggregates) {
  int status = 0;
  json sweep = submit_sweep({{"base", small_spec(0.2, 1.0, 40)},
                             {"replicas", 2},
                             {"axes", {{"configuration.generate.phi",
                                        json::array({0.42, 0.47, 0.52})}}}},
                            &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  const std::string id = sweep["id"];
  sweep = wait_for_sweep(id, all_closed, seconds(170));
  ASSERT_EQ(sweep["state"], "completed") << sweep.dump();
  const json table = http_->get("/v1/sweeps/" + id + "/table?format=json").json();
  ASSERT_EQ(table["rows"].size(), 9u) << table.dump();
  const auto& rows = table["rows"];
  for (std::size_t g = 0; g < 3; ++g) {
    const json& a = rows[3 * g], &b = rows[3 * g + 1], &agg = rows[3 * g + 2];
    EXPECT_EQ(a[col(table, "replica")], 0);
    EXPECT_EQ(b[col(table, "replica")], 1);
    EXPECT_TRUE(agg[col(table, "replica")].is_null());
    EXPECT_TRUE(agg[col(table, "job_id")].is_null());
    EXPECT_EQ(agg[col(table, "replicas")], 2);
    EXPECT_EQ(agg[col(table, "state")], "completed");
    EXPECT_EQ(agg[col(table, "configuration.generate.phi")],
              a[col(table, "configuration.generate.phi")]);
    for (const char* q : {"eta_r", "shear_rate", "pressure"}) {
      const double m1 = a[col(table, std::string(q) + "_mean")];
      const double m2 = b[col(table, std::string(q) + "_mean")];
      const double s1 = a[col(table, std::string(q) + "_std_error")];
      const double s2 = b[col(table, std::string(q) + "_std_error")];
      EXPECT_NEAR(agg[col(table, std::string(q) + "_mean")].get<double>(), (m1 + m2) / 2,
                  1e-12 * std::fabs(m1 + m2)) << q;
      const double propagated = std::sqrt(s1 * s1 + s2 * s2) / 2;
      const double between = std::fabs(m1 - m2) / 2;  // sd/sqrt(2) of two values
      EXPECT_NEAR(agg[col(table, std::string(q) + "_std_error")].get<double>(),
                  std::max(propagated, between), 1e-9 * std::max(propagated, between)) << q;
    }
  }
  // The CSV has the same rows, the aggregated ones with empty replica and job_id cells.
  const auto csv = parse_csv(http_->get("/v1/sweeps/" + id + "/table?format=csv").body);
  ASSERT_EQ(csv.size(), 10u);
  EXPECT_EQ(csv[3][col(table, "replica")], "");
  EXPECT_EQ(csv[3][col(table, "replicas")], "2");

  const json fit = http_->post_json("/v1/analysis/jamming-fit",
                                    {{"sweep", id}, {"stress_min", 0.5}, {"stress_max", 2}})
                       .json();
  ASSERT_TRUE(fit.contains("sweep")) << fit.dump();
  ASSERT_EQ(fit["sweep"]["groups"].size(), 3u);
  for (std::size_t g = 0; g < 3; ++g) {
    const json& grp = fit["sweep"]["groups"][g];
    EXPECT_EQ(grp["points"], 1);
    EXPECT_EQ(grp["job_ids"].size(), 2u);
    EXPECT_EQ(grp["eta_r"], rows[3 * g + 2][col(table, "eta_r_mean")]);
    EXPECT_EQ(grp["eta_r_se"], rows[3 * g + 2][col(table, "eta_r_std_error")]);
  }
}

// A sweep whose base continues another job (a stress ramp from a sheared state) is checked and
// pinned exactly as POST /v1/jobs would: an unknown or unfinished parent is a 400 naming the base
// field with nothing stored, and a completed parent's final strain is pinned in every point.
TEST_F(SweepsE2E, FromJobBaseIsCheckedAndPinnedLikeAJob) {
  const std::string parent = submit(*http_, small_spec(0.3));
  ASSERT_FALSE(parent.empty());
  json body{{"name", "ramp"},
            {"base", {{"configuration", {{"from_job", "j-999999"}}},
                      {"control", {{"stress", 1.0}}},
                      {"strain", 0.2}}},
            {"axes", {{"control.stress", {2.0, 5.0}}}}};
  const std::size_t jobs_before = job_count();
  int status = 0;
  json refused = submit_sweep(body, &status);
  EXPECT_EQ(status, 400) << refused.dump();
  EXPECT_EQ(refused.value("field", ""), "base.configuration.from_job") << refused.dump();
  EXPECT_EQ(job_count(), jobs_before);
  EXPECT_EQ(sweep_count(), 0u);

  const json done = wait_for_job(*http_, parent, is_terminal, std::chrono::seconds(120));
  ASSERT_EQ(done["state"], "completed") << done.dump();
  body["base"]["configuration"]["from_job"] = parent;
  json sweep = submit_sweep(body, &status);
  ASSERT_EQ(status, 202) << sweep.dump();
  ASSERT_EQ(sweep["points"].size(), 2u);
  for (const auto& p : sweep["points"]) {
    const json job = http_->get("/v1/jobs/" + p["job_id"].get<std::string>()).json();
    EXPECT_EQ(job["spec"]["configuration"]["from_job"], parent);
    EXPECT_NEAR(job["spec"]["configuration"]["from_strain"].get<double>(),
                done["progress"]["strain"].get<double>(), 1e-9);
  }
  sweep = wait_for_sweep(sweep["id"], all_closed, std::chrono::seconds(120));
  for (const auto& p : sweep["points"]) EXPECT_EQ(p["state"], "completed") << sweep.dump();
}

}  // namespace
}  // namespace lfdem::testing
