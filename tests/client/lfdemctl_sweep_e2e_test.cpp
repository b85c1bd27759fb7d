// lfdemctl sweep commands, the real binary against the real daemon: submit, watch (one line per
// point until all are closed, exit status from the points), status, table (human, --csv FILE
// equal to the server's CSV), cancel, add, and the argument errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "args.hpp"
#include "harness.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;

class LfdemctlSweepE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
  }
  int ctl(std::vector<std::string> args, std::string& out, std::string& err) {
    args.insert(args.begin(), {lfdemctl_path(), "--server", daemon_->url()});
    return run_capture(args, out, err);
  }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_.file(name)) << text;
    return dir_.file(name);
  }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
};

std::size_t count(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = hay.find(needle); at != std::string::npos; at = hay.find(needle, at + 1))
    ++n;
  return n;
}

TEST(LfdemctlSweepArgs, SubCommandsAreParsedWithTheirOwnShapes) {
  auto a = lfdemctl::parse_args({"sweep", "table", "s-000001", "--csv", "t.csv"}, "", "");
  ASSERT_TRUE(a.error.empty()) << a.error;
  EXPECT_EQ(a.inv.command, "sweep table");
  EXPECT_EQ(a.inv.positional, std::vector<std::string>{"s-000001"});
  EXPECT_EQ(a.inv.get("--csv"), "t.csv");
  EXPECT_NE(lfdemctl::parse_args({"sweep"}, "", "").error.find("sub-command"), std::string::npos);
  EXPECT_NE(lfdemctl::parse_args({"sweep", "frobnicate", "x"}, "", "").error.find("unknown"),
            std::string::npos);
  EXPECT_FALSE(lfdemctl::parse_args({"sweep", "watch"}, "", "").error.empty());
  EXPECT_FALSE(lfdemctl::parse_args({"sweep", "status", "s", "--csv", "x"}, "", "").error.empty());
  EXPECT_NE(lfdemctl::usage_text().find("sweep submit FILE"), std::string::npos);
  auto fit = lfdemctl::parse_args(
      {"sweep", "fit-jamming", "s-000001", "--rate-min", "1", "--rate-max", "2", "--weights",
       "none"}, "", "");
  ASSERT_TRUE(fit.error.empty()) << fit.error;
  EXPECT_EQ(fit.inv.command, "sweep fit-jamming");
  EXPECT_EQ(fit.inv.get("--rate-max"), "2");
  EXPECT_EQ(fit.inv.get("--weights"), "none");
  EXPECT_NE(lfdemctl::parse_args({"sweep", "fit-jamming", "s", "--stress-min", "x"}, "", "")
                .error.find("--stress-min"),
            std::string::npos);
  EXPECT_EQ(lfdemctl::parse_args({"sweep", "wyart-cates", "s-000001"}, "", "").inv.command,
            "sweep wyart-cates");
}

TEST_F(LfdemctlSweepE2E, SubmitWatchStatusTableAdd) {
  // Axes out of alphabetical order, as a user writes them: the file's order is kept.
  const std::string file = write(
      "sweep.json", R"({"name": "ctl sweep", "base": )" + small_spec(0.06, 1.0, 40).dump() +
                        R"(, "axes": {"control.stress": [1, 2], "configuration.generate.seed": [5]}})");
  std::string out, err;
  ASSERT_EQ(ctl({"--json", "sweep", "submit", file}, out, err), 0) << out << err;
  json sweep = json::parse(out);
  const std::string id = sweep["id"];
  EXPECT_LT(out.find("control.stress"), out.find("configuration.generate.seed"));
  ASSERT_EQ(sweep["points"].size(), 2u);

  ASSERT_EQ(ctl({"sweep", "watch", id}, out, err), 0) << out << err;
  // Each point ends on one "completed" line; the last line names the sweep's state.
  EXPECT_EQ(count(out, "completed strain"), 2u) << out;
  EXPECT_NE(out.find("point 1  control.stress=2 configuration.generate.seed=5"),
            std::string::npos) << out;
  EXPECT_NE(out.find("sweep " + id + " completed"), std::string::npos) << out;

  ASSERT_EQ(ctl({"sweep", "status", id}, out, err), 0) << err;
  EXPECT_NE(out.find("100.0%"), std::string::npos) << out;
  EXPECT_NE(out.find("completed 2"), std::string::npos) << out;

  const std::string csv = dir_.file("table.csv");
  ASSERT_EQ(ctl({"sweep", "table", id, "--csv", csv}, out, err), 0) << err;
  std::stringstream got;
  got << std::ifstream(csv).rdbuf();
  Http http(daemon_->port());
  EXPECT_EQ(got.str(), http.get("/v1/sweeps/" + id + "/table?format=csv").body);
  EXPECT_EQ(count(got.str(), "\n"), 3u);
  ASSERT_EQ(ctl({"sweep", "table", id}, out, err), 0) << err;
  EXPECT_EQ(out.rfind("point\tcontrol.stress\tconfiguration.generate.seed\treplica", 0), 0u) << out;

  const std::string more = write("more.json", R"({"axes": {"control.stress": [4]}})");
  ASSERT_EQ(ctl({"sweep", "add", id, more}, out, err), 0) << err;
  EXPECT_NE(out.find("added 1 point(s)"), std::string::npos) << out;
  ASSERT_EQ(ctl({"sweep", "list"}, out, err), 0) << err;
  EXPECT_NE(out.find(id), std::string::npos);
  EXPECT_NE(out.find("ctl sweep"), std::string::npos);
}

// A chained sweep from the command line: the body (its chain) passes through; watch waits for
// the links still to come; status shows the run order.
TEST_F(LfdemctlSweepE2E, ChainedSweepSubmitWatchStatus) {
  const std::string file = write(
      "ramp.json", R"({"name": "ramp", "base": )" + small_spec(0.05, 1.0, 30).dump() +
                       R"(, "axes": {"control.stress": [3, 1, 2]},
                          "chain": {"axis": "control.stress", "order": "down"}})");
  std::string out, err;
  ASSERT_EQ(ctl({"--json", "sweep", "submit", file}, out, err), 0) << out << err;
  const std::string id = json::parse(out)["id"];
  ASSERT_EQ(ctl({"sweep", "watch", id}, out, err), 0) << out << err;
  EXPECT_EQ(count(out, "completed strain"), 3u) << out;
  ASSERT_EQ(ctl({"sweep", "status", id}, out, err), 0) << err;
  EXPECT_NE(out.find("chain along control.stress, order down (0 waiting, 0 stopped)"),
            std::string::npos) << out;
  EXPECT_NE(out.find("chain 0: #0 3 -> #1 2 -> #2 1"), std::string::npos) << out;
  EXPECT_NE(out.find("completed 3"), std::string::npos) << out;
}

// The fits from the command line: lfdemctl sweep fit-jamming and sweep wyart-cates ask the
// daemon; lfdem fit-jamming reads the table lfdemctl sweep table --csv saved and, in the same
// window, gives the daemon's phi_J.
TEST_F(LfdemctlSweepE2E, FitJammingAndWyartCatesOfASweep) {
  const std::string file = write(
      "sweep.json", R"({"name": "fits", "base": )" + small_spec(0.2, 1.0, 40).dump() +
                        R"(, "axes": {"control.stress": [0.5, 2, 8, 30],
                                       "configuration.generate.phi": [0.42, 0.47, 0.52]}})");
  std::string out, err;
  ASSERT_EQ(ctl({"--json", "sweep", "submit", file}, out, err), 0) << out << err;
  const std::string id = json::parse(out)["id"];
  ASSERT_EQ(ctl({"sweep", "watch", id}, out, err), 0) << out << err;
  Http http(daemon_->port());
  const json fit = http.post_json("/v1/analysis/jamming-fit",
                                  {{"sweep", id}, {"stress_min", 1}, {"stress_max", 10}})
                       .json();
  ASSERT_TRUE(fit.contains("phi_j")) << fit.dump();
  char want[32];
  std::snprintf(want, sizeof want, "phi_J = %.5f", fit["phi_j"].get<double>());

  ASSERT_EQ(ctl({"sweep", "fit-jamming", id, "--stress-min", "1", "--stress-max", "10"}, out, err),
            0) << err;
  EXPECT_EQ(out.rfind(want, 0), 0u) << out;
  EXPECT_NE(out.find("weights se"), std::string::npos) << out;
  ASSERT_EQ(ctl({"--json", "sweep", "fit-jamming", id, "--stress-min", "1", "--stress-max", "10"},
                out, err), 0) << err;
  EXPECT_EQ(json::parse(out)["phi_j"], fit["phi_j"]);
  EXPECT_EQ(ctl({"sweep", "fit-jamming", id, "--stress-min", "1", "--exponent", "two"}, out, err),
            2);

  const std::string csv = dir_.file("table.csv");
  ASSERT_EQ(ctl({"sweep", "table", id, "--csv", csv}, out, err), 0) << err;
  ASSERT_EQ(run_capture({LFDEM_PATH, "fit-jamming", csv, "--stress-min", "1", "--stress-max", "10"},
                        out, err), 0) << err;
  EXPECT_EQ(out.rfind(want, 0), 0u) << out;

  const json wc = http.post_json("/v1/analysis/wyart-cates", {{"sweep", id}}).json();
  ASSERT_TRUE(wc.contains("phi_j0")) << wc.dump();
  ASSERT_EQ(ctl({"--json", "sweep", "wyart-cates", id}, out, err), 0) << err;
  const json got = json::parse(out);
  for (const char* k : {"phi_j0", "phi_jmu", "sigma_star", "beta"}) EXPECT_EQ(got[k], wc[k]) << k;
  ASSERT_EQ(ctl({"sweep", "wyart-cates", id}, out, err), 0) << err;
  EXPECT_NE(out.find("sigma_star = "), std::string::npos) << out;
  EXPECT_NE(out.find("f_measured"), std::string::npos) << out;
  // The offline command on the saved table: the same rows, the same fit.
  ASSERT_EQ(run_capture({LFDEM_PATH, "fit-wyart-cates", csv}, out, err), 0) << err;
  char phi_j0[40];
  std::snprintf(phi_j0, sizeof phi_j0, "phi_j0     = %.6g", wc["phi_j0"].get<double>());
  EXPECT_NE(out.find(phi_j0), std::string::npos) << out << " wanted " << phi_j0;
}

TEST_F(LfdemctlSweepE2E, CancelAndErrors) {
  const std::string file = write(
      "long.json", R"({"base": )" + small_spec(50, 1.0, 40).dump() +
                       R"(, "axes": {"control.stress": [1, 2, 3]}})");
  std::string out, err;
  ASSERT_EQ(ctl({"--json", "sweep", "submit", file}, out, err), 0) << err;
  const std::string id = json::parse(out)["id"];
  ASSERT_EQ(ctl({"sweep", "cancel", id}, out, err), 0) << err;
  EXPECT_NE(out.find("cancel: 3 job(s) changed"), std::string::npos) << out;
  // watch on a sweep whose points were cancelled ends at once with status 1.
  EXPECT_EQ(ctl({"sweep", "watch", id}, out, err), 1) << out << err;
  EXPECT_EQ(count(out, "cancelled"), 4u) << out;  // three points and the sweep line

  const std::string bad = write(
      "bad.json", R"({"base": )" + small_spec(0.1).dump() + R"(, "axes": {"control.stress": [-1]}})");
  EXPECT_EQ(ctl({"sweep", "submit", bad}, out, err), 1);
  EXPECT_NE(err.find("control.stress"), std::string::npos) << err;
  EXPECT_NE(err.find("grid point 0"), std::string::npos) << err;
  EXPECT_EQ(ctl({"sweep", "status", "s-999999"}, out, err), 1);
  EXPECT_EQ(ctl({"sweep", "submit", dir_.file("missing.json")}, out, err), 2);
  EXPECT_EQ(ctl({"sweep"}, out, err), 2);
}

TEST_F(LfdemctlSweepE2E, AFileConfigurationIsResolvedAndRefusesReplicas) {
  GenerateParams g;
  g.particles = 40;
  g.phi = 0.5;
  g.size_ratio = 1.4;
  g.large_fraction = 0.5;
  g.seed = 9;
  std::filesystem::create_directories(dir_.file("case"));
  {
    std::ofstream conf(dir_.file("case/conf.dat"));
    write_text_configuration(conf, generate_bidisperse(g).value());
  }
  const json base{{"configuration", {{"file", "conf.dat"}}},
                  {"control", {{"stress", 1.0}}},
                  {"strain", 50},
                  {"output", {{"every_strain", 0.01}}}};
  json body{{"base", base}, {"axes", {{"control.stress", json::array({1, 2})}}}, {"replicas", 2}};
  std::string out, err;
  // Seeds cannot vary on a configuration read from a file.
  write("case/replicas.json", body.dump());
  EXPECT_EQ(ctl({"sweep", "submit", dir_.file("case/replicas.json")}, out, err), 1);
  EXPECT_NE(err.find("[field replicas]"), std::string::npos) << err;
  EXPECT_NE(err.find("configuration.generate"), std::string::npos) << err;
  Http http(daemon_->port());
  EXPECT_TRUE(http.get("/v1/jobs").json()["jobs"].empty());

  body["replicas"] = 1;
  write("case/one.json", body.dump());
  ASSERT_EQ(ctl({"--json", "sweep", "submit", dir_.file("case/one.json")}, out, err), 0) << err;
  const json sweep = json::parse(out);
  const json job = http.get("/v1/jobs/" + sweep["points"][0]["job_id"].get<std::string>()).json();
  // Sent inline (issue 9: the daemon opens no client paths); it was the absolute path before.
  std::ifstream conf(dir_.file("case/conf.dat"));
  std::stringstream text;
  text << conf.rdbuf();
  EXPECT_EQ(job["spec"]["configuration"]["inline"], text.str());
  EXPECT_EQ(ctl({"sweep", "cancel", sweep["id"]}, out, err), 0) << err;
}

}  // namespace
}  // namespace lfdem::testing
