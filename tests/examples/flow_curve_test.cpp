// examples/flow_curve.py against real data: a real lfdemd runs a small sweep, the test saves
// its table (CSV) and one job's results.h5 as a user would download them, runs the script with
// Debian's python3, and checks what it plotted (its summary line counts the table's rows and
// the job's time-series rows) and that it wrote a real PNG of the expected size.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <thread>

#include "harness.hpp"
#include "small_sweep.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::uint32_t big_endian(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

int run_script(const std::vector<std::string>& args, std::string& out, std::string& err) {
  std::vector<std::string> argv = {LFDEM_PYTHON, LFDEM_FLOW_CURVE_PY};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_capture(argv, out, err);
}

TEST(FlowCurveExample, PlotsARealSweepTableAndResultsFile) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const json sweep = run_small_sweep(http, 240s);
  ASSERT_EQ(points_in(sweep, "completed"), 6) << sweep.dump();
  const std::string id = sweep["id"];

  auto csv = http.get("/v1/sweeps/" + id + "/table?format=csv");
  ASSERT_EQ(csv.status, 200) << csv.body;
  write_file(dir.file("table.csv"), csv.body);
  const std::string job = sweep["points"][0]["job_id"];
  auto h5 = http.get("/v1/jobs/" + job + "/files/results.h5");
  ASSERT_EQ(h5.status, 200);
  write_file(dir.file("results.h5"), h5.body);
  const std::size_t rows =
      http.get("/v1/jobs/" + job + "/timeseries?columns=eta_r").json()["rows"].size();

  std::string out, err;
  const int rc = run_script({dir.file("table.csv"), "--results", dir.file("results.h5"),
                             "--out", dir.file("flow.png")},
                            out, err);
  ASSERT_EQ(rc, 0) << err;
  // Three phi curves of two stresses each, nothing skipped, the whole time series.
  EXPECT_EQ(out, "curves=3 points=6 skipped=0 series_rows=" + std::to_string(rows) + "\n") << err;

  const std::string png = read_file(dir.file("flow.png"));
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(big_endian(png, 16), 1980u);  // three panels, 18 x 4.5 inches at 110 dpi
  EXPECT_EQ(big_endian(png, 20), 495u);
  EXPECT_GT(png.size(), 20000u) << "a three-panel plot with curves is not that small";
}

// A rate-controlled sweep with two replicas per point: the script draws eta_r and the rate
// against the measured stress from the table's aggregated rows, one point per (phi, rate).
TEST(FlowCurveExample, PlotsARateSweepFromItsAggregatedReplicaRows) {
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--workers", "2"});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json base = small_spec(0.15, 1.0, 40);
  base["control"] = {{"rate", 1.0}};
  auto made = http.post_json(
      "/v1/sweeps", {{"base", base},
                     {"replicas", 2},
                     {"axes", {{"control.rate", {1.0, 10.0}},
                               {"configuration.generate.phi", {0.45, 0.5}}}}});
  ASSERT_EQ(made.status, 202) << made.body;
  const std::string path = "/v1/sweeps/" + made.json()["id"].get<std::string>();
  const auto until = std::chrono::steady_clock::now() + 240s;
  json sweep;
  while (std::chrono::steady_clock::now() < until) {
    sweep = http.get(path).json();
    if (points_in(sweep, "completed") == 8) break;
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_EQ(points_in(sweep, "completed"), 8) << sweep.dump();
  write_file(dir.file("table.csv"), http.get(path + "/table?format=csv").body);
  std::string out, err;
  ASSERT_EQ(run_script({dir.file("table.csv"), "--out", dir.file("rate.png")}, out, err), 0) << err;
  EXPECT_EQ(out, "curves=2 points=4 skipped=0 series_rows=0\n") << err;
  const std::string png = read_file(dir.file("rate.png"));
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(big_endian(png, 16), 1320u);  // two panels: eta_r(sigma) and rate(sigma)
}

TEST(FlowCurveExample, RefusesATableThatIsNotASweepTable) {
  TempDir dir;
  // A real CSV of the wrong kind: a job's time series.
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, small_spec(0.05, 1.0, 40));
  ASSERT_FALSE(id.empty());
  ASSERT_EQ(wait_for_job(http, id, is_terminal, 120s)["state"], "completed") << d.log();
  write_file(dir.file("series.csv"), http.get("/v1/jobs/" + id + "/timeseries?format=csv").body);

  std::string out, err;
  EXPECT_EQ(run_script({dir.file("series.csv"), "--out", dir.file("x.png")}, out, err), 2);
  EXPECT_NE(err.find("no column 'point'"), std::string::npos) << err;
  EXPECT_TRUE(read_file(dir.file("x.png")).empty()) << "nothing is written on bad input";
}

}  // namespace
}  // namespace lfdem::testing
