// The dashboard as a scientist reads it (issue 18 item 7), in headless Chromium against a real
// lfdemd: the stress split and the discard window on a job's page, the log toggle kept in the
// link, the actions enabled by the lifecycle, the download links (each one fetched), the links
// between a job, its parent and its sweep; on a sweep's page N1, pressure and contacts, the
// progress bar full once every point stopped (one converged early), provisional points apart,
// and nothing clipped by a plot's frame. Every check reads DOM state the pages write (data-*
// attributes, disabled, hrefs), never pixels.
#include <gtest/gtest.h>

#include <thread>

#include "chromium.hpp"
#include "harness.hpp"
#include "small_sweep.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

void expect_clean(const PageDump& page, const std::string& kind) {
  ASSERT_EQ(page.exit_status, 0) << page.log;
  EXPECT_EQ(page.attribute("body", "data-page").value_or("?"), kind);
  EXPECT_GE(page.number("body", "data-ready"), 1) << "the page never finished drawing\n"
                                                  << page.dom;
  EXPECT_EQ(page.number("body", "data-errors"), 0) << page.dom;
  for (const auto& line : page.console) ADD_FAILURE() << "console: " << line;
}

long rows_of(Http& http, const std::string& id) {
  auto ts = http.get("/v1/jobs/" + id + "/timeseries?columns=eta_r");
  EXPECT_EQ(ts.status, 200);
  return static_cast<long>(ts.json()["rows"].size());
}

std::string run_job(Http& http, const json& spec) {
  const std::string id = submit(http, spec);
  EXPECT_FALSE(id.empty());
  EXPECT_EQ(wait_for_job(http, id, is_terminal, 120s)["state"], "completed");
  return id;
}

TEST(DashboardPanels, JobPageDrawsTheSplitTheDiscardWindowLinksAndDownloads) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string parent = run_job(http, small_spec(0.2, 0.2));
  json spec = small_spec(0.3, 0.1);
  spec["configuration"] = {{"from_job", parent}};
  spec["analysis"]["discard_strain"] = 0.15;
  const std::string child = run_job(http, spec);
  const long rows = rows_of(http, child);
  ASSERT_GT(rows, 10);

  PageDump page = load_page(d.url() + "/#/jobs/" + child, 8000);
  expect_clean(page, "job");
  // hydrodynamic, contact, repulsion and dashpot: one point each per row.
  EXPECT_EQ(page.number("chart-split", "data-points"), 4 * rows) << page.dom;
  EXPECT_EQ(page.attribute("chart-eta", "data-discard").value_or("?"), "0.15");
  EXPECT_EQ(page.attribute("chart-split", "data-discard").value_or("?"), "0.15");
  EXPECT_EQ(page.attribute("chart-eta", "data-y-log").value_or("?"), "0");
  for (const char* c : {"chart-eta", "chart-split", "chart-normal", "chart-msd"})
    EXPECT_EQ(page.number(c, "data-clipped"), 0) << c;
  // A completed job: none of pause, resume, cancel applies.
  EXPECT_EQ(page.attribute("actions", "data-state").value_or("?"), "completed");
  EXPECT_EQ(page.attribute("actions", "data-enabled").value_or("?"), "");
  for (const char* b : {"action-pause", "action-resume", "action-cancel"})
    EXPECT_TRUE(page.attribute(b, "disabled").has_value()) << b << " should be disabled";
  // The parent, by its link.
  EXPECT_EQ(page.count("href=\"#/jobs/" + parent + "\" class=\"parent-link\""), 1u) << page.dom;
  // Downloads: CSV, results.h5 and the newest checkpoint; each link answers 200.
  EXPECT_GE(page.number("downloads", "data-count"), 3) << page.dom;
  const std::string csv = "/v1/jobs/" + child + "/timeseries?format=csv";
  const std::string h5 = "/v1/jobs/" + child + "/files/results.h5";
  EXPECT_EQ(page.count("href=\"" + csv + "\""), 1u) << page.dom;
  EXPECT_EQ(page.count("href=\"" + h5 + "\""), 1u) << page.dom;
  auto got_csv = http.get(csv);
  EXPECT_EQ(got_csv.status, 200);
  EXPECT_EQ(got_csv.body.rfind("strain", 0) == 0 || got_csv.body.rfind("#", 0) == 0, true);
  EXPECT_EQ(http.get(h5).status, 200);
  const json job = http.get("/v1/jobs/" + child).json();
  ASSERT_FALSE(job["checkpoints"].empty());
  const std::string ckpt =
      "/v1/jobs/" + child + "/files/" + job["checkpoints"].back()["file"].get<std::string>();
  EXPECT_EQ(page.count("href=\"" + ckpt + "\""), 1u) << page.dom;
  EXPECT_EQ(http.get(ckpt).status, 200);

  // The parent's page links to the child.
  PageDump up = load_page(d.url() + "/#/jobs/" + parent, 8000);
  expect_clean(up, "job");
  EXPECT_EQ(up.count("href=\"#/jobs/" + child + "\" class=\"child-link\""), 1u) << up.dom;

  // The log toggle, kept in the link: a log η_r axis with at least three labelled ticks.
  PageDump log = load_page(d.url() + "/#/jobs/" + child + "?log=1", 8000);
  expect_clean(log, "job");
  EXPECT_EQ(log.attribute("chart-eta", "data-y-log").value_or("?"), "1");
  EXPECT_GE(log.number("chart-eta", "data-y-labels"), 3) << log.dom;
  EXPECT_EQ(log.number("chart-eta", "data-points"), rows);
  EXPECT_EQ(log.number("chart-eta", "data-clipped"), 0);
}

TEST(DashboardPanels, APausedJobOffersResumeAndCancelOnly) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, small_spec(20.0, 0.02));
  ASSERT_FALSE(id.empty());
  auto job = wait_for_job(
      http, id,
      [](const json& j) { return is_terminal(j) || j["progress"]["strain"].get<double>() > 0.03; },
      60s);
  ASSERT_EQ(job["state"], "running") << job.dump();
  ASSERT_EQ(http.post("/v1/jobs/" + id + "/pause", "").status, 200);
  job = wait_for_job(http, id, [](const json& j) { return j["state"] == "paused"; }, 30s);
  ASSERT_EQ(job["state"], "paused");

  PageDump page = load_page(d.url() + "/#/jobs/" + id);
  expect_clean(page, "job");
  EXPECT_EQ(page.attribute("actions", "data-state").value_or("?"), "paused");
  EXPECT_EQ(page.attribute("actions", "data-enabled").value_or("?"), "resume,cancel") << page.dom;
  EXPECT_TRUE(page.attribute("action-pause", "disabled").has_value());
  EXPECT_FALSE(page.attribute("action-resume", "disabled").has_value());
  EXPECT_FALSE(page.attribute("action-cancel", "disabled").has_value());
  http.post("/v1/jobs/" + id + "/cancel", "");
}

TEST(DashboardPanels, SweepPageDrawsNormalStressesPressureAndContactsUnclipped) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const json sweep = run_small_sweep(http, 240s);
  ASSERT_EQ(points_in(sweep, "completed"), 6) << sweep.dump();
  const std::string id = sweep["id"];
  const std::string job = sweep["points"][0]["job_id"];

  PageDump page = load_page(d.url() + "/#/sweeps/" + id, 10000);
  expect_clean(page, "sweep");
  EXPECT_EQ(page.number("chart-n1", "data-points"), 6) << page.dom;
  EXPECT_EQ(page.number("chart-pressure", "data-points"), 6);
  EXPECT_EQ(page.number("chart-contacts", "data-points"), 12) << "all and frictional";
  for (const char* c : {"chart-flow", "chart-rate", "chart-n1", "chart-n2", "chart-pressure",
                        "chart-contacts", "chart-collapse"}) {
    EXPECT_EQ(page.number(c, "data-clipped"), 0) << c;
    EXPECT_EQ(page.number(c, "data-provisional"), 0) << c << ": every point is final";
  }
  for (const char* c : {"chart-flow", "chart-rate"}) {
    EXPECT_GE(page.number(c, "data-x-labels"), 2) << c;
    EXPECT_GE(page.number(c, "data-y-labels"), 3) << c;
  }
  EXPECT_EQ(page.attribute("sweep-bar", "data-fraction").value_or("?"), "1");

  // The point's job links back to its sweep.
  PageDump jp = load_page(d.url() + "/#/jobs/" + job, 8000);
  expect_clean(jp, "job");
  EXPECT_EQ(jp.count("href=\"#/sweeps/" + id + "\" class=\"sweep-link\""), 1u) << jp.dom;
}

json wait_sweep(Http& http, const std::string& id,
                const std::function<bool(const json&)>& done, std::chrono::seconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  json sweep;
  while (std::chrono::steady_clock::now() < until) {
    sweep = http.get("/v1/sweeps/" + id).json();
    if (done(sweep)) break;
    std::this_thread::sleep_for(200ms);
  }
  return sweep;
}

// A point that converged early (until.rel_error) ran less strain than planned: the daemon's
// fraction and the page's bar are full.
TEST(DashboardPanels, ASweepWhosePointsConvergedShowsAFullBar) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json base = small_spec(0.1, 1.0, 40);
  base["until"] = {{"rel_error", 0.5}, {"max_strain", 20.0}};
  auto made = http.post_json(
      "/v1/sweeps", {{"base", base}, {"axes", {{"control.stress", {1.0, 3.0}}}}});
  ASSERT_EQ(made.status, 202) << made.body;
  const std::string id = made.json()["id"];
  const json sweep =
      wait_sweep(http, id, [](const json& s) { return points_in(s, "completed") == 2; }, 240s);
  ASSERT_EQ(points_in(sweep, "completed"), 2) << sweep.dump();
  bool early = false;
  for (const auto& p : sweep["points"])
    early = early || p["strain"].get<double>() < p["target_strain"].get<double>();
  ASSERT_TRUE(early) << "no point stopped before its max_strain: " << sweep.dump();
  // The daemon counts a converged point as done too (its fraction stayed below 1 before).
  EXPECT_DOUBLE_EQ(sweep["progress"]["fraction"].get<double>(), 1.0) << sweep.dump();

  PageDump page = load_page(d.url() + "/#/sweeps/" + id, 8000);
  expect_clean(page, "sweep");
  EXPECT_EQ(page.attribute("sweep-bar", "data-fraction").value_or("?"), "1") << page.dom;
  PageDump list = load_page(d.url() + "/");
  expect_clean(list, "list");
  EXPECT_EQ(list.attribute("sweep-bar-" + id, "data-fraction").value_or("?"), "1") << list.dom;
}

// A point whose job is paused mid-run has a provisional estimate: drawn as its own hollow
// dataset, apart from the completed point's.
TEST(DashboardPanels, ProvisionalPointsAreDrawnApart) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json base = small_spec(0.2, 0.02, 40);
  auto made = http.post_json("/v1/sweeps", {{"base", base}, {"axes", {{"strain", {0.2, 20.0}}}}});
  ASSERT_EQ(made.status, 202) << made.body;
  const std::string id = made.json()["id"];
  json sweep = wait_sweep(http, id, [](const json& s) { return points_in(s, "completed") == 1; },
                          120s);
  ASSERT_EQ(points_in(sweep, "completed"), 1) << sweep.dump();
  std::string longer;
  for (const auto& p : sweep["points"])
    if (p["state"] != "completed") longer = p["job_id"];
  ASSERT_FALSE(longer.empty());
  wait_for_job(http, longer, [](const json& j) {
    return is_terminal(j) || j["progress"]["strain"].get<double>() > 0.2; }, 120s);
  ASSERT_EQ(http.post("/v1/jobs/" + longer + "/pause", "").status, 200);
  ASSERT_EQ(wait_for_job(http, longer, [](const json& j) { return j["state"] == "paused"; },
                         30s)["state"], "paused");

  PageDump page = load_page(d.url() + "/#/sweeps/" + id, 8000);
  expect_clean(page, "sweep");
  EXPECT_EQ(page.number("chart-flow", "data-points"), 2) << page.dom;
  EXPECT_EQ(page.number("chart-flow", "data-provisional"), 1) << page.dom;
  EXPECT_NE(page.dom.find("1 provisional (hollow markers"), std::string::npos) << page.dom;
  const std::string frac = page.attribute("sweep-bar", "data-fraction").value_or("1");
  EXPECT_LT(std::stod(frac), 1.0) << "a paused point is not done";
  http.post("/v1/jobs/" + longer + "/cancel", "");
}

}  // namespace
}  // namespace lfdem::testing

namespace lfdem::testing {
namespace {

// A study's page: its decisions (one table row each, with its reason) and the two fits
// converging (φ_J ± error at each decision with a fit, and the current fits at the end).
TEST(DashboardPanels, StudyPageShowsTheDecisionsAndTheFitsConverging) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const json body{{"base", small_spec(0.3, 0.1, 60, 3)},
                  {"phi_range", {0.45, 0.6}},
                  {"windows", {{"frictionless", {0.2, 0.5}}, {"frictional", {20, 80}}}},
                  {"target_error", 0.002},
                  {"budget_core_hours", 0.005}};
  HttpReply r = http.post_json("/v1/studies/jamming", body);
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = r.json()["id"];
  json study;
  for (int i = 0; i < 2400; ++i) {
    study = http.get("/v1/studies/" + id).json();
    if (study["state"] != "running") break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_EQ(study["state"], "stopped") << study.dump() << d.log();
  const long decisions = static_cast<long>(study["decisions"].size());
  // The points the page should draw: each decision's fits_before with a fit, then the fits now.
  long expected = 0;
  for (const auto& x : study["decisions"])
    for (const char* g : {"frictionless", "frictional"})
      if (x["fits_before"].is_object() && x["fits_before"][g].is_object()) ++expected;
  for (const char* g : {"frictionless", "frictional"})
    if (study["fits"][g].is_object()) ++expected;
  ASSERT_GT(expected, 0) << study.dump();

  PageDump page = load_page(d.url() + "/#/studies/" + id, 8000);
  expect_clean(page, "study");
  EXPECT_EQ(page.number("chart-study-phi", "data-points"), expected) << page.dom;
  EXPECT_EQ(page.number("chart-study-error", "data-points"), expected) << page.dom;
  EXPECT_EQ(page.number("chart-study-phi", "data-clipped"), 0) << page.dom;
  EXPECT_EQ(page.number("decisions", "data-decisions"), decisions) << page.dom;
  EXPECT_EQ(page.attribute("study-meta", "data-stopped").value_or(""), study["stopped"]);
  EXPECT_GE(page.count(study["decisions"][0]["reason"].get<std::string>()), 1u);

  PageDump list = load_page(d.url() + "/#/studies", 5000);
  expect_clean(list, "studies");
  EXPECT_GE(list.count("#/studies/" + id), 1u) << list.dom;
}

}  // namespace
}  // namespace lfdem::testing
