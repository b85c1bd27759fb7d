// End-to-end: a jamming study through the real lfdemd on a loopback port, at N = 60 with short
// strains and a budget of a few core-seconds. It places its runs (the first design, then the
// planner's add_phi / extend / replica decisions), a kill -9 of the daemon in the middle leaves
// its decisions in SQLite and the restarted daemon continues them: the decisions made before
// the kill are kept as they were, none is made twice (indices 0..n-1, one new point per add_phi
// or replica), and the study stops with "target" or "budget". Its fits are the jamming-fit
// route's on its sweep; lfdemctl study show and list print it; a bad body is a 400 naming the
// field, through the route and through lfdemctl's flags; a cancelled study decides nothing more.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <thread>

#include "harness.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using std::chrono::seconds;

json study_body(double budget) {
  return json{{"name", "e2e"},
              {"base", small_spec(0.3, 0.1, 60, 3)},
              {"phi_range", {0.45, 0.6}},
              {"windows", {{"frictionless", {0.2, 0.5}}, {"frictional", {20, 80}}}},
              {"target_error", 0.002},
              {"budget_core_hours", budget}};
}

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

// The decision as made (what a restart must not change): everything but applied_at, point
// and job_id, which a decision stored before its job gets later.
json as_made(const json& d) {
  json out = d;
  for (const char* k : {"applied_at", "point", "job_id"}) out.erase(k);
  return out;
}

TEST(StudiesE2E, KillNineMidStudyThenRestartContinuesWithTheSameDecisions) {
  TempDir dir;
  auto daemon = std::make_unique<DaemonProcess>(dir.file("data"));
  ASSERT_TRUE(daemon->start()) << daemon->log();
  auto http = std::make_unique<Http>(daemon->port());
  // The budget must outlast the first design's six runs, whose wall seconds (the core-hours)
  // grow with the machine's load: 0.008 core-hours ran out before the planner's first own
  // decision with a load of 16 on 2 cores.
  HttpReply r = http->post_json("/v1/studies/jamming", study_body(0.02));
  ASSERT_EQ(r.status, 202) << r.body;
  const json first = r.json();
  const std::string id = first["id"];
  EXPECT_EQ(r.location, "/v1/studies/" + id);
  EXPECT_EQ(first["state"], "running");
  EXPECT_TRUE(first["stopped"].is_null());
  ASSERT_EQ(first["decisions"].size(), 6u);  // the first design: 3 phi per regime
  const std::string sweep = first["sweep"];
  for (const auto& d : first["decisions"]) {
    EXPECT_EQ(d["action"], "add_phi");
    EXPECT_TRUE(d["job_id"].is_string());
  }

  // Once the planner has made a decision of its own, kill -9.
  const json before = wait_for(*http, "/v1/studies/" + id, [](const json& s) {
    return s["decisions"].size() > 6 || s["state"] != "running";
  }, seconds(240));
  ASSERT_GT(before["decisions"].size(), 6u) << before.dump() << daemon->log();
  ASSERT_EQ(before["state"], "running") << before.dump();
  const json& seventh = before["decisions"][6];
  EXPECT_NE(seventh["reason"].get<std::string>().find("phi_J error"), std::string::npos)
      << seventh.dump();
  EXPECT_TRUE(seventh["fits_before"]["frictionless"].is_object()) << seventh.dump();
  daemon->kill9();

  daemon = std::make_unique<DaemonProcess>(dir.file("data"));
  ASSERT_TRUE(daemon->start()) << daemon->log();
  http = std::make_unique<Http>(daemon->port());
  const json done = wait_for(*http, "/v1/studies/" + id,
                             [](const json& s) { return s["state"] != "running"; }, seconds(300));
  ASSERT_EQ(done["state"], "stopped") << done.dump() << daemon->log();
  ASSERT_TRUE(done["stopped"] == "budget" || done["stopped"] == "target") << done.dump();
  EXPECT_NE(done["reason"].get<std::string>().find(done["stopped"].get<std::string>()),
            std::string::npos) << done["reason"];
  const json& decisions = done["decisions"];
  ASSERT_GE(decisions.size(), before["decisions"].size());
  for (std::size_t i = 0; i < before["decisions"].size(); ++i)
    EXPECT_EQ(as_made(decisions[i]), as_made(before["decisions"][i])) << "decision " << i;
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(decisions[i]["job_id"], before["decisions"][i]["job_id"]);
  // Indices 0..n-1, every decision carried out, one new point per add_phi or replica.
  std::set<std::string> new_jobs;
  int adds = 0;
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    const json& d = decisions[i];
    EXPECT_EQ(d["index"], static_cast<int>(i));
    ASSERT_TRUE(d["job_id"].is_string()) << d.dump();
    const std::string a = d["action"];
    ASSERT_TRUE(a == "add_phi" || a == "extend" || a == "replica") << a;
    EXPECT_FALSE(d["reason"].get<std::string>().empty());
    if (a != "extend") {
      ++adds;
      EXPECT_TRUE(new_jobs.insert(d["job_id"].get<std::string>()).second) << d.dump();
    } else {
      EXPECT_TRUE(new_jobs.count(d["job_id"].get<std::string>())) << d.dump();
    }
  }
  const json sw = http->get("/v1/sweeps/" + sweep).json();
  EXPECT_EQ(sw["points"].size(), static_cast<std::size_t>(adds)) << sw.dump();
  EXPECT_GT(done["core_hours"].get<double>(), 0);
  // The fits are the jamming-fit route's on the study's sweep, window by window.
  for (const auto& [regime, lo, hi] : {std::tuple{"frictionless", 0.2, 0.5},
                                       std::tuple{"frictional", 20.0, 80.0}}) {
    const json fit = done["fits"][regime];
    ASSERT_TRUE(fit.is_object()) << done.dump();
    HttpReply f = http->post_json("/v1/analysis/jamming-fit",
                                  json{{"sweep", sweep}, {"stress_min", lo}, {"stress_max", hi}});
    ASSERT_EQ(f.status, 200) << f.body;
    EXPECT_EQ(fit["phi_j"], f.json()["phi_j"]) << regime;
    EXPECT_EQ(fit["std_error"], f.json()["std_error"]) << regime;
  }
  // The table has one row per point, as any sweep.
  EXPECT_EQ(http->get("/v1/sweeps/" + sweep + "/table").json()["rows"].size(),
            static_cast<std::size_t>(adds));
  // The list route and lfdemctl.
  const json list = http->get("/v1/studies").json();
  ASSERT_EQ(list["studies"].size(), 1u);
  EXPECT_EQ(list["studies"][0]["id"], id);
  std::string out, err;
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", daemon->url(), "study", "show", id}, out, err),
            0) << err;
  EXPECT_NE(out.find("stopped (" + done["stopped"].get<std::string>() + ")"), std::string::npos)
      << out;
  EXPECT_NE(out.find("fit frictional: phi_J"), std::string::npos) << out;
  EXPECT_NE(out.find("#6 "), std::string::npos) << out;
  EXPECT_NE(out.find(seventh["reason"].get<std::string>()), std::string::npos) << out;
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", daemon->url(), "study", "list"}, out, err), 0)
      << err;
  EXPECT_NE(out.find(id), std::string::npos) << out;
}

TEST(StudiesE2E, ABadStudyIsRefusedNamingTheFieldOrTheFlag) {
  TempDir dir;
  DaemonProcess daemon(dir.file("data"));
  ASSERT_TRUE(daemon.start()) << daemon.log();
  Http http(daemon.port());
  json body = study_body(0.01);
  body["windows"]["frictional"] = {0.3, 10};
  HttpReply r = http.post_json("/v1/studies/jamming", body);
  ASSERT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(r.json()["field"], "windows.frictional");
  EXPECT_EQ(http.get("/v1/studies/st-000001").status, 404);
  EXPECT_EQ(http.get("/v1/studies").json()["studies"].size(), 0u);

  const std::string spec = dir.file("base.json");
  std::ofstream(spec) << small_spec(0.3, 0.1, 60, 3).dump();
  std::string out, err;
  const int rc = run_capture({lfdemctl_path(), "--server", daemon.url(), "study", "jamming",
                              "--base", spec, "--phi-range", "0.6", "0.5", "--frictionless", "0.2",
                              "0.5", "--frictional", "20", "80", "--target-error", "0.005",
                              "--budget-core-hours", "0.01"},
                             out, err);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(err.find("--phi-range"), std::string::npos) << err;
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", daemon.url(), "study", "jamming", "--base",
                         spec, "--phi-range", "0.45", "0.6", "--frictionless", "0.2", "0.5",
                         "--frictional", "20", "80", "--target-error", "0.005",
                         "--budget-core-hours", "0.0001"},
                        out, err),
            0)
      << err;
  EXPECT_NE(out.find("study st-000001 started"), std::string::npos) << out;
  // Cancelled: it decides nothing more and its sweep's jobs are cancelled; a second cancel is
  // a 409.
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", daemon.url(), "study", "cancel",
                         "st-000001"},
                        out, err),
            0)
      << err;
  EXPECT_NE(out.find("st-000001  cancelled"), std::string::npos) << out;
  const json study = http.get("/v1/studies/st-000001").json();
  EXPECT_EQ(study["state"], "cancelled");
  for (const auto& p : http.get("/v1/sweeps/" + study["sweep"].get<std::string>()).json()["points"])
    EXPECT_TRUE(p["state"] == "cancelled" || p["state"] == "completed") << p.dump();
  std::this_thread::sleep_for(std::chrono::seconds(1));  // a few study passes
  EXPECT_EQ(http.get("/v1/studies/st-000001").json()["decisions"].size(), 6u);
  EXPECT_EQ(http.post("/v1/studies/st-000001/cancel", "").status, 409);
}

}  // namespace
}  // namespace lfdem::testing
