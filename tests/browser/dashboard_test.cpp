// The dashboard in headless Chromium against a real lfdemd on loopback: each page loads, its
// plots are drawn with the daemon's data (the number of points Chart.js placed, read back from
// the canvas's data-points, equals what the API returns), a running job's page keeps adding
// rows, and nothing is printed to the browser console (no error, no failed load, no warning).
#include <gtest/gtest.h>

#include <thread>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "chromium.hpp"
#include "harness.hpp"
#include "small_sweep.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

// What every page must show: it finished its first draw, its error hook caught nothing, and
// the browser printed no console line at all (the pages log nothing when all is well).
void expect_clean(const PageDump& page, const std::string& kind) {
  ASSERT_EQ(page.exit_status, 0) << page.log;
  EXPECT_EQ(page.attribute("body", "data-page").value_or("?"), kind);
  EXPECT_GE(page.number("body", "data-ready"), 1) << "the page never finished drawing\n"
                                                  << page.dom;
  EXPECT_EQ(page.number("body", "data-errors"), 0) << page.dom;
  for (const auto& line : page.console) ADD_FAILURE() << "console: " << line;
}

std::size_t row_count(Http& http, const std::string& id) {
  auto ts = http.get("/v1/jobs/" + id + "/timeseries?columns=eta_r");
  EXPECT_EQ(ts.status, 200);
  return ts.json()["rows"].size();
}

std::string completed_job(Http& http, double strain) {
  const std::string id = submit(http, small_spec(strain));
  EXPECT_FALSE(id.empty());
  auto job = wait_for_job(http, id, is_terminal, 120s);
  EXPECT_EQ(job["state"], "completed") << job.dump();
  return id;
}

// The numbers of the tables and tick labels (lfdem.num): significant digits without an
// exponent below 1e4. The sweep page's "± se" column had 7.9e+2 beside an eta_r of 1269, and
// the log axes 1e+3 and 2e+3 beside 500. Run on the dashboard's own lfdem.js in Chromium.
TEST(Dashboard, NumbersHaveNoExponentBelowTenThousand) {
  TempDir dir;
  const std::string page = dir.file("num.html");
  std::ofstream(page) << "<!doctype html><html><head><meta charset=\"utf-8\"></head><body><pre id=\"out\"></pre>"
                         "<script src=\"file://" LFDEM_WEB_DIR "/lfdem.js\"></script><script>"
                         "document.getElementById('out').textContent = ["
                         "lfdem.num(790, 2), lfdem.num(215, 2), lfdem.num(1268.69, 4),"
                         "lfdem.num(43.9889, 4), lfdem.num(7.1078, 2), lfdem.num(2000, 3),"
                         "lfdem.num(278.04, 4), lfdem.num(15000, 3), lfdem.num(0.0005, 2),"
                         "lfdem.num(null)].join('|');</script></body></html>";
  PageDump d = load_page("file://" + page, 2000);
  EXPECT_EQ(d.count("<pre id=\"out\">790|220|1269|43.99|7.1|2000|278.0|1.50e+4|5.0e-4|–</pre>"),
            1u)
      << d.dom;
}

TEST(Dashboard, JobListAndJobPageDrawTheDaemonsData) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = completed_job(http, 0.4);
  const long rows = static_cast<long>(row_count(http, id));
  ASSERT_GT(rows, 10);

  PageDump list = load_page(d.url() + "/");
  expect_clean(list, "list");
  EXPECT_EQ(list.count("data-job-id=\"" + id + "\""), 1u) << list.dom;

  PageDump page = load_page(d.url() + "/#/jobs/" + id);
  expect_clean(page, "job");
  EXPECT_EQ(page.number("chart-eta", "data-points"), rows) << page.dom;
  EXPECT_EQ(page.number("chart-normal", "data-points"), 2 * rows);  // N1 and N2
  EXPECT_EQ(page.number("chart-msd", "data-points"), 4 * rows);     // y, z x small, large
  EXPECT_NE(page.dom.find("id=\"result\""), std::string::npos) << "no steady-state table";
}

TEST(Dashboard, JobPageKeepsDrawingWhileTheJobRuns) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json spec = small_spec(4.0);
  spec["output"]["snapshot_every_strain"] = 0.02;
  const std::string id = submit(http, spec);
  ASSERT_FALSE(id.empty());
  auto job = wait_for_job(
      http, id,
      [](const json& j) { return is_terminal(j) || j["progress"]["strain"].get<double>() > 0.05; },
      60s);
  ASSERT_EQ(job["state"], "running") << job.dump();
  const long frames_before = static_cast<long>(http.get("/v1/jobs/" + id + "/snapshots").json()["snapshots"].size());

  // A minute of virtual time is sixty polls; each waits for the daemon's real answers.
  PageDump page = load_page(d.url() + "/#/jobs/" + id, 60000);
  expect_clean(page, "job");
  EXPECT_EQ(page.attribute("body", "data-first-state").value_or("?"), "running");
  const long first = page.number("body", "data-first-rows");
  const long last = page.number("chart-eta", "data-points");
  EXPECT_GT(first, 0);
  EXPECT_GT(last, first) << "the page did not add the rows written after its first draw";
  EXPECT_LE(last, static_cast<long>(row_count(http, id)));
  // N1 and N2 are drawn for every row the page holds; eta_r, on a log axis, only where it is
  // > 0 (a row taken at a moment of negative shear rate under imposed stress has no place on
  // it). So the eta chart shows exactly the rows among those with a positive eta_r.
  const long normal_points = page.number("chart-normal", "data-points");
  EXPECT_EQ(normal_points % 2, 0);
  const json ts = http.get("/v1/jobs/" + id + "/timeseries?columns=eta_r").json();
  long drawable = 0;
  for (long k = 0; k < normal_points / 2 && k < static_cast<long>(ts["rows"].size()); ++k) {
    const json& v = ts["rows"][k][1];
    drawable += v.is_number() && v.get<double>() > 0;
  }
  EXPECT_EQ(last, drawable) << "of " << normal_points / 2 << " rows";
  // The particle view followed the new frames to the newest, psi with it.
  const long newest = page.number("frame-slider", "max");
  EXPECT_GT(newest + 1, frames_before) << "no frame added while the page ran";
  EXPECT_EQ(page.number("particles", "data-frame"), newest);
  // The psi chart comes from the structure route, asked after the frame list. It may hold a
  // frame the list did not (seen under CI's load: 157 frames against 156), which the page
  // leaves out, or miss the newest (a tail the full parse does not take yet, seen under load).
  const long psi_points = page.number("chart-psi", "data-points");
  EXPECT_TRUE(psi_points == 2 * (newest + 1) || psi_points == 2 * newest)
      << psi_points << " psi points, newest frame " << newest;
  http.post("/v1/jobs/" + id + "/cancel", "");
}

TEST(Dashboard, SweepPageDrawsFlowCurvesAndTheCollapse) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const json sweep = run_small_sweep(http, 240s);
  ASSERT_TRUE(sweep.contains("id"));
  ASSERT_EQ(points_in(sweep, "completed"), 6) << sweep.dump();
  const std::string id = sweep["id"];
  // The points the page can draw: the table's rows with an eta_r mean.
  auto table = http.get("/v1/sweeps/" + id + "/table?format=json").json();
  const auto& cols = table["columns"];
  const auto at = std::find(cols.begin(), cols.end(), "eta_r_mean") - cols.begin();
  long with_mean = 0;
  for (const auto& row : table["rows"]) with_mean += row[at].is_number();
  ASSERT_EQ(with_mean, 6) << table.dump();

  PageDump list = load_page(d.url() + "/");
  expect_clean(list, "list");
  EXPECT_EQ(list.count("data-sweep-id=\"" + id + "\""), 1u) << list.dom;

  PageDump page = load_page(d.url() + "/#/sweeps/" + id, 10000);
  expect_clean(page, "sweep");
  EXPECT_EQ(page.number("chart-flow", "data-points"), with_mean) << page.dom;
  EXPECT_EQ(page.number("chart-rate", "data-points"), with_mean);
  EXPECT_EQ(page.number("chart-n2", "data-points"), with_mean);
  // Three phi per stress: the daemon fits phi_J at each stress and every point is placed.
  EXPECT_EQ(page.number("chart-collapse", "data-points"), with_mean) << page.dom;
  EXPECT_EQ(page.count("<tr><td class=\"num\">"), 6u) << "one table row per point";
  // Two stresses cannot place sigma* and beta: no Wyart-Cates curve, and the note says why.
  EXPECT_EQ(page.number("chart-flow", "data-fitted"), 0) << page.dom;
  EXPECT_NE(page.dom.find("4 distinct sigma"), std::string::npos) << page.dom;
}

// A rate-controlled sweep with replicas: the flow curves (along the measured stress) and the
// rate curves draw one point per aggregated row, the collapse fits phi_J per rate, and the
// Wyart-Cates fit of the whole sweep is drawn over the flow curves, one dashed curve per phi.
TEST(Dashboard, ARateSweepDrawsItsFlowCurvesCollapseAndWyartCatesCurves) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json base = small_spec(0.15, 1.0, 40);
  base["control"] = {{"rate", 1.0}};
  auto made = http.post_json(
      "/v1/sweeps", {{"base", base},
                     {"replicas", 2},
                     {"axes", {{"control.rate", {0.3, 1.0, 3.0, 10.0}},
                               {"configuration.generate.phi", {0.4, 0.45, 0.5}}}}});
  ASSERT_EQ(made.status, 202) << made.body;
  const std::string id = made.json()["id"];
  const auto until = std::chrono::steady_clock::now() + 240s;
  json sweep;
  while (std::chrono::steady_clock::now() < until) {
    sweep = http.get("/v1/sweeps/" + id).json();
    if (points_in(sweep, "completed") == 24) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_EQ(points_in(sweep, "completed"), 24) << sweep.dump();
  const json wc = http.post_json("/v1/analysis/wyart-cates", {{"sweep", id}}).json();
  ASSERT_TRUE(wc.contains("phi_j0")) << wc.dump();

  PageDump page = load_page(d.url() + "/#/sweeps/" + id, 10000);
  expect_clean(page, "sweep");
  EXPECT_EQ(page.number("chart-flow", "data-points"), 12) << page.dom;
  EXPECT_EQ(page.number("chart-rate", "data-points"), 12);
  EXPECT_EQ(page.number("chart-collapse", "data-points"), 12) << page.dom;
  EXPECT_EQ(page.number("chart-flow", "data-fitted"), 3) << page.dom;
  EXPECT_NE(page.dom.find("Wyart–Cates (dashed)"), std::string::npos) << page.dom;
  EXPECT_EQ(page.count("mean of 2"), 12u) << "one aggregated row per point in the table";
}

// What particles.js should draw of a frame, computed here from the frame's JSON: the particles
// of the slab |y - Ly/2| <= the largest radius, and the contacts between two of them that do
// not cross a periodic boundary in x or z.
std::pair<long, long> slab_counts(const json& f) {
  const auto& p = f["particles"];
  const double Lx = f["box"]["Lx"], Ly = f["box"]["Ly"], Lz = f["box"]["Lz"];
  double half = 0;
  for (const auto& r : p["radius"]) half = std::max(half, r.get<double>());
  std::vector<bool> in(p["radius"].size());
  long particles = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    in[i] = std::fabs(p["position"][i][1].get<double>() - Ly / 2) <= half;
    particles += in[i];
  }
  long contacts = 0;
  const auto& q = f["pairs"];
  for (std::size_t k = 0; k < q["i"].size(); ++k) {
    const int i = q["i"][k], j = q["j"][k];
    if (q["contact_state"][k].get<int>() == 0 || !in[i] || !in[j]) continue;
    const double dx = p["position"][i][0].get<double>() - p["position"][j][0].get<double>();
    const double dz = p["position"][i][2].get<double>() - p["position"][j][2].get<double>();
    contacts += std::fabs(dx) <= Lx / 2 && std::fabs(dz) <= Lz / 2;
  }
  return {particles, contacts};
}

TEST(Dashboard, JobPageDrawsTheNewestFramesParticlesAndPsi) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json spec = small_spec(0.3, 1.0, 200);  // dense enough for contacts within the slab
  spec["configuration"]["generate"]["phi"] = 0.55;
  spec["output"]["snapshot_every_strain"] = 0.05;
  const std::string id = submit(http, spec);
  ASSERT_FALSE(id.empty());
  ASSERT_EQ(wait_for_job(http, id, is_terminal, 120s)["state"], "completed");
  const json frame = http.get("/v1/jobs/" + id + "/snapshots/6").json();
  ASSERT_EQ(frame["index"], 6) << frame.dump().substr(0, 300);
  const auto [particles, contacts] = slab_counts(frame);
  ASSERT_GT(particles, 0);
  ASSERT_GT(contacts, 0) << "a frame with contacts in the slab, so that their count is a check";

  PageDump page = load_page(d.url() + "/#/jobs/" + id, 10000);
  expect_clean(page, "job");
  EXPECT_EQ(page.number("particles", "data-frame"), 6) << page.dom;
  EXPECT_EQ(page.number("particles", "data-particles"), particles);
  EXPECT_EQ(page.number("particles", "data-contacts"), contacts);
  EXPECT_EQ(page.number("chart-psi", "data-points"), 2 * 7) << "psi small and large per frame";
  EXPECT_EQ(page.number("frame-slider", "max"), 6);
  EXPECT_NE(page.dom.find("frame 6 of 7 at strain 0.3000"), std::string::npos) << page.dom;
}

TEST(Dashboard, JobPageOfARunWithoutSnapshotsSaysSo) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json spec = small_spec(0.05);
  spec["output"]["snapshot_every_strain"] = 0;
  const std::string id = submit(http, spec);
  ASSERT_EQ(wait_for_job(http, id, is_terminal, 120s)["state"], "completed");
  PageDump page = load_page(d.url() + "/#/jobs/" + id);
  expect_clean(page, "job");
  EXPECT_NE(page.dom.find("no snapshot yet"), std::string::npos) << page.dom;
  EXPECT_EQ(page.attribute("particles", "data-frame"), std::nullopt);
  EXPECT_EQ(page.number("chart-eta", "data-points"), 6);
}

// The other side of expect_clean: a page that fails says so where the checks above look.
TEST(Dashboard, AFailingPageIsCountedAsAnError) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  PageDump page = load_page(d.url() + "/#/jobs/j-999999");
  ASSERT_EQ(page.exit_status, 0) << page.log;
  EXPECT_EQ(page.number("body", "data-errors"), 1) << page.dom;
  EXPECT_NE(page.dom.find("/v1/jobs/j-999999"), std::string::npos) << page.dom;
  EXPECT_FALSE(page.console.empty()) << "console.error reaches chromium's log too";
  EXPECT_EQ(page.attribute("chart-eta", "data-points"), std::nullopt) << "nothing to draw";
}

TEST(Dashboard, FilesAreServedFromTheBinary) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());

  auto page = http.get("/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.content_type.find("text/html"), std::string::npos);
  EXPECT_NE(page.body.find("/ui/lfdem.js"), std::string::npos);

  // The plotting library is Debian's file, byte for byte, with no run-time path to it.
  std::ifstream in(LFDEM_CHARTJS_PATH, std::ios::binary);
  const std::string chartjs((std::istreambuf_iterator<char>(in)), {});
  auto lib = http.get("/ui/chart.js");
  EXPECT_EQ(lib.status, 200);
  EXPECT_NE(lib.content_type.find("javascript"), std::string::npos);
  EXPECT_TRUE(lib.body == chartjs) << "served " << lib.body.size() << " bytes, Debian's file has "
                                   << chartjs.size();

  auto missing = http.get("/ui/nothing.js");
  EXPECT_EQ(missing.status, 404);
  EXPECT_NE(missing.content_type.find("problem+json"), std::string::npos);
  EXPECT_EQ(http.get("/ui/../jobs.db").status, 404);

  auto doc = http.get("/v1/openapi.json").json();
  EXPECT_TRUE(doc["paths"].contains("/"));
  EXPECT_TRUE(doc["paths"].contains("/ui/{name}"));
}

}  // namespace
}  // namespace lfdem::testing
