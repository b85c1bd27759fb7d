// lfdemctl, the real binary against the real daemon (submit --wait, status, list, watch, timeseries --csv, result, pause/resume, extend,
// cancel, download, --json output, exit codes and the server's problem detail on errors).
#include <gtest/gtest.h>

#include <filesystem>
#include <future>
#include <fstream>
#include <sstream>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "format.hpp"
#include "harness.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

class LfdemctlE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.file("data"));
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
  }
  int ctl(std::vector<std::string> args, std::string& out, std::string& err) {
    args.insert(args.begin(), {lfdemctl_path(), "--server", daemon_->url()});
    return run_capture(args, out, err);
  }
  std::string write_spec(const std::string& name, const json& spec) {
    std::ofstream(dir_.file(name)) << spec.dump(2);
    return dir_.file(name);
  }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(LfdemctlE2E, SubmitWaitStatusTimeseriesResult) {
  std::string out, err;
  const json spec = small_spec(0.1, 1.0, 60, 41);
  ASSERT_EQ(ctl({"--json", "submit", write_spec("s.json", spec), "--wait", "--name", "ctl"}, out,
                err),
            0)
      << out << err;
  json job = json::parse(out);
  EXPECT_EQ(job["state"], "completed");
  EXPECT_EQ(job["name"], "ctl");
  const std::string id = job["id"];

  ASSERT_EQ(ctl({"status", id}, out, err), 0) << err;
  EXPECT_NE(out.find("completed"), std::string::npos);
  EXPECT_NE(out.find("checkpoints"), std::string::npos);

  ASSERT_EQ(ctl({"list", "--state", "completed"}, out, err), 0) << err;
  EXPECT_NE(out.find(id), std::string::npos);
  ASSERT_EQ(ctl({"--json", "list"}, out, err), 0);
  EXPECT_EQ(json::parse(out)["jobs"].size(), 1u);

  const std::string csv = dir_.file("ts.csv");
  ASSERT_EQ(ctl({"timeseries", id, "--csv", csv, "--columns", "eta_r,N1"}, out, err), 0) << err;
  std::ifstream in(csv);
  std::stringstream ss;
  ss << in.rdbuf();
  Http http(daemon_->port());
  EXPECT_EQ(ss.str(), http.get("/v1/jobs/" + id + "/timeseries?format=csv&columns=eta_r,N1").body);
  EXPECT_EQ(ss.str().substr(0, 15), "strain,eta_r,N1");

  ASSERT_EQ(ctl({"--json", "timeseries", id, "--columns", "eta_r"}, out, err), 0);
  const auto rows = rows_of(json::parse(out));
  const auto direct = run_engine_directly(spec);
  ASSERT_EQ(rows.size(), direct.size());
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i][1], direct[i][4]);

  ASSERT_EQ(ctl({"result", id}, out, err), 0) << err;
  EXPECT_NE(out.find("eta_r"), std::string::npos);
  EXPECT_NE(out.find("blocking"), std::string::npos);
  ASSERT_EQ(ctl({"--json", "result", id}, out, err), 0);
  EXPECT_TRUE(json::parse(out)["quantities"]["eta_r"]["mean"].is_number());

  ASSERT_EQ(ctl({"download", id, "results.h5", "-o", dir_.file("r.h5")}, out, err), 0) << err;
  EXPECT_GT(fs::file_size(dir_.file("r.h5")), 1000u);
  EXPECT_EQ(ctl({"download", id, "jobs.db", "-o", dir_.file("x")}, out, err), 1);
  EXPECT_FALSE(fs::exists(dir_.file("x")));
}

TEST_F(LfdemctlE2E, ErrorsExitNonZeroWithTheProblemDetail) {
  std::string out, err;
  json bad = small_spec(0.1);
  bad["model"] = json{{"kn", -5}};
  EXPECT_EQ(ctl({"submit", write_spec("bad.json", bad)}, out, err), 1);
  EXPECT_NE(err.find("model.kn"), std::string::npos) << err;
  EXPECT_NE(err.find("400"), std::string::npos) << err;
  EXPECT_EQ(ctl({"status", "j-404404"}, out, err), 1);
  EXPECT_NE(err.find("does not exist"), std::string::npos) << err;
  EXPECT_EQ(ctl({"submit", dir_.file("missing.json")}, out, err), 2);
  EXPECT_EQ(ctl({"bogus"}, out, err), 2);
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", "http://127.0.0.1:1", "list"}, out, err), 3);
}

TEST_F(LfdemctlE2E, RelativeConfigurationPauseResumeExtendWatchCancel) {
  std::string out, err;
  // A configuration file next to the spec, referred to by a relative path.
  GenerateParams g;
  g.particles = 60;
  g.phi = 0.5;
  g.size_ratio = 1.4;
  g.large_fraction = 0.5;
  g.seed = 9;
  fs::create_directories(dir_.file("case"));
  {
    std::ofstream conf(dir_.file("case/conf.dat"));
    write_text_configuration(conf, generate_bidisperse(g).value());
  }
  json spec{{"configuration", {{"file", "conf.dat"}}},
            {"control", {{"stress", 1.0}}},
            {"strain", 0.3},
            {"output", {{"every_strain", 0.01}}}};
  std::ofstream(dir_.file("case/spec.json")) << spec.dump();
  ASSERT_EQ(ctl({"--json", "submit", dir_.file("case/spec.json")}, out, err), 0) << err;
  json job = json::parse(out);
  const std::string id = job["id"];
  // Sent inline (issue 9: the daemon opens no client paths); it was the absolute path before.
  std::ifstream conf_in(dir_.file("case/conf.dat"));
  std::stringstream conf_text;
  conf_text << conf_in.rdbuf();
  EXPECT_EQ(job["spec"]["configuration"]["inline"], conf_text.str());

  Http http(daemon_->port());
  json started = wait_for_job(
      http, id, [](const json& j) { return j["progress"]["strain"].get<double>() > 0.02; },
      std::chrono::seconds(30), std::chrono::milliseconds(10));
  ASSERT_GT(started["progress"]["strain"].get<double>(), 0.02) << started.dump();
  ASSERT_EQ(ctl({"pause", id}, out, err), 0) << err;
  EXPECT_NE(out.find("paused"), std::string::npos);
  EXPECT_EQ(ctl({"pause", id}, out, err), 1);  // 409
  EXPECT_NE(err.find("409"), std::string::npos);
  ASSERT_EQ(ctl({"resume", id}, out, err), 0) << err;
  // watch follows the job to its end; not a TTY, so plain progress lines, each one new (a log
  // of the quickstart had each line up to seven times, once per event of an unchanged row).
  ASSERT_EQ(ctl({"watch", id}, out, err), 0) << err;
  EXPECT_NE(out.find("completed"), std::string::npos) << out;
  EXPECT_NE(out.find("strain"), std::string::npos);
  ASSERT_EQ(ctl({"extend", id, "--strain", "0.35"}, out, err), 0) << err;
  ASSERT_EQ(ctl({"--json", "watch", id, "--poll"}, out, err), 0) << err;
  EXPECT_EQ(http.get("/v1/jobs/" + id).json()["progress"]["strain"].get<double>(), 0.35);

  const std::string other = submit(http, small_spec(3.0, 1.0, 60, 50));
  ASSERT_EQ(ctl({"cancel", other}, out, err), 0) << err;
  EXPECT_NE(out.find("cancelled"), std::string::npos);
  EXPECT_EQ(ctl({"watch", other}, out, err), 1);  // ended, but not completed
}

// watch without a TTY (a log, a pipe) writes a line only when it says something new: the
// quickstart's log had each line up to seven times, one per progress event (every 0.5 s) while
// nothing changed. A job queued behind a running one changes nothing for seconds.
TEST_F(LfdemctlE2E, WatchWithoutATtyWritesEachProgressLineOnce) {
  Http http(daemon_->port());
  const std::string blocker = submit(http, small_spec(50.0, 1.0, 60, 42));
  ASSERT_FALSE(blocker.empty());
  wait_for_job(http, blocker, [](const json& j) { return j["state"] == "running"; },
               std::chrono::seconds(30));
  const std::string id = submit(http, small_spec(0.02, 1.0, 40, 43));  // the one worker is busy
  std::string out, err;
  auto watching = std::async(std::launch::async, [&] { return ctl({"watch", id}, out, err); });
  std::this_thread::sleep_for(std::chrono::seconds(2));  // four events of a queued job
  ASSERT_EQ(http.post("/v1/jobs/" + blocker + "/cancel", "").status, 200);
  ASSERT_EQ(watching.get(), 0) << err;
  EXPECT_NE(out.find("queued"), std::string::npos) << out;
  EXPECT_NE(out.find("completed"), std::string::npos) << out;
  std::istringstream lines(out);
  std::string line, previous;
  while (std::getline(lines, line)) {
    EXPECT_NE(line, previous) << "watch repeated a line:\n" << out;
    previous = line;
  }
}

// A job paused mid-run waits for a user's resume: submit --wait and watch --poll stop there and
// report it (exit 0, state paused), as the SSE watch always did (issue 15: they polled it for
// ever). Each lfdemctl runs under timeout(1) so that the old behaviour fails instead of hanging.
TEST_F(LfdemctlE2E, SubmitWaitAndWatchPollReturnOnAJobPausedMidRun) {
  const json spec = small_spec(3.0, 1.0, 60, 44);
  const std::string file = write_spec("long.json", spec);
  auto ctl_bounded = [this](std::vector<std::string> args, std::string& out, std::string& err) {
    args.insert(args.begin(), {"/usr/bin/timeout", "60", lfdemctl_path(), "--server", daemon_->url()});
    return run_capture(args, out, err);
  };
  std::string wait_out, wait_err;
  auto waiting = std::async(std::launch::async, [&] {
    return ctl_bounded({"--json", "submit", file, "--wait"}, wait_out, wait_err);
  });
  Http http(daemon_->port());
  json page;
  for (int i = 0; i < 600; ++i) {
    page = http.get("/v1/jobs").json();
    if (page.is_object() && !page["jobs"].empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_FALSE(page["jobs"].empty()) << "the submit never reached the daemon: " << wait_err;
  const std::string id = page["jobs"][0]["id"];
  json started = wait_for_job(
      http, id, [](const json& j) { return j["progress"]["strain"].get<double>() > 0.02; },
      std::chrono::seconds(30), std::chrono::milliseconds(10));
  ASSERT_EQ(started["state"], "running") << started.dump();
  ASSERT_EQ(http.post("/v1/jobs/" + id + "/pause", "").status, 200);

  const int rc = waiting.get();
  EXPECT_EQ(rc, 0) << "submit --wait on a paused job (124: still polling after 60 s)\n" << wait_err;
  const json waited = json::parse(wait_out, nullptr, false);
  ASSERT_TRUE(waited.is_object()) << wait_out;
  EXPECT_EQ(waited.value("state", ""), "paused") << wait_out;

  std::string out, err;
  EXPECT_EQ(ctl_bounded({"watch", id, "--poll"}, out, err), 0)
      << "watch --poll on a paused job (124: still polling after 60 s)\n" << err;
  EXPECT_NE(out.find("paused"), std::string::npos) << out;
  EXPECT_EQ(ctl_bounded({"watch", id}, out, err), 0) << err;  // over SSE, as before
  EXPECT_NE(out.find("paused"), std::string::npos) << out;
  EXPECT_EQ(http.get("/v1/jobs/" + id).json()["state"], "paused");
}

// The microstructure commands: their --json output is the daemon's reply, the text forms
// show it, a frame written with -o is the served one, and a bad K or format exits 1 naming it.
TEST_F(LfdemctlE2E, SnapshotsSnapshotStructureAndFitRelaxation) {
  json spec = small_spec(0.2, 1.0, 60, 43);
  spec["output"]["snapshot_every_strain"] = 0.05;
  std::string out, err;
  ASSERT_EQ(ctl({"--json", "submit", write_spec("s.json", spec), "--wait"}, out, err), 0) << err;
  const std::string id = json::parse(out)["id"];
  Http http(daemon_->port());

  ASSERT_EQ(ctl({"--json", "snapshots", id}, out, err), 0) << err;
  EXPECT_EQ(json::parse(out), http.get("/v1/jobs/" + id + "/snapshots").json());
  ASSERT_EQ(ctl({"snapshots", id}, out, err), 0) << err;
  EXPECT_NE(out.find("    4  0.2\n"), std::string::npos) << out;  // five frames, 0 to 0.2

  const std::string served = http.get("/v1/jobs/" + id + "/snapshots/2?format=extxyz").body;
  ASSERT_EQ(ctl({"snapshot", id, "2", "--format", "extxyz", "-o", dir_.file("f.xyz")}, out, err), 0)
      << err;
  std::ifstream in(dir_.file("f.xyz"));
  const std::string written((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(written, served);
  EXPECT_FALSE(fs::exists(dir_.file("f.xyz.part")));
  ASSERT_EQ(ctl({"snapshot", id, "4"}, out, err), 0) << err;  // json to stdout
  EXPECT_EQ(json::parse(out)["index"], 4);
  EXPECT_EQ(ctl({"snapshot", id, "5"}, out, err), 1);
  EXPECT_NE(err.find("[field k]"), std::string::npos) << err;
  EXPECT_EQ(ctl({"snapshot", id, "1", "--format", "pdb", "-o", dir_.file("g")}, out, err), 1);
  EXPECT_NE(err.find("[field format]"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_.file("g")));
  EXPECT_FALSE(fs::exists(dir_.file("g.part")));

  ASSERT_EQ(ctl({"--json", "structure", id}, out, err), 0) << err;
  const json structure = json::parse(out);
  EXPECT_EQ(structure, http.get("/v1/jobs/" + id + "/structure").json());
  ASSERT_EQ(structure["frames"].size(), 5u);
  ASSERT_EQ(ctl({"structure", id}, out, err), 0) << err;
  EXPECT_NE(out.find("N_small 44"), std::string::npos) << out;
  EXPECT_NE(out.find("g(r): 4 frames from strain 0.05"), std::string::npos) << out;

  ASSERT_EQ(ctl({"--json", "fit-relaxation", id, "--column", "pressure", "--strain-min", "0.02"},
                out, err),
            0)
      << err;
  const json fit = json::parse(out);
  const json direct = http.post_json("/v1/analysis/relaxation-fit",
                                     {{"job", id}, {"column", "pressure"}, {"strain_min", 0.02}})
                          .json();
  EXPECT_EQ(fit, direct);
  EXPECT_EQ(fit["points"], 19);
  ASSERT_EQ(ctl({"fit-relaxation", id}, out, err), 0) << err;
  EXPECT_NE(out.find("over 21 points"), std::string::npos) << out;
  EXPECT_NE(out.find("  B = "), std::string::npos) << out;
  EXPECT_EQ(ctl({"fit-relaxation", id, "--column", "nope"}, out, err), 1);
  EXPECT_NE(err.find("[field column]"), std::string::npos) << err;
  EXPECT_EQ(ctl({"fit-relaxation", id, "--strain-min", "x"}, out, err), 2) << "a usage error";
}

TEST(LfdemctlTokenE2E, SendsTheBearerTokenFromItsFile) {
  TempDir dir;
  std::ofstream(dir.file("token")) << "tok-123\n";
  std::ofstream(dir.file("wrong")) << "nope\n";
  DaemonProcess d(dir.file("data"), {"--token-file", dir.file("token")});
  ASSERT_TRUE(d.start()) << d.log();
  std::ofstream(dir.file("s.json")) << small_spec(0.02).dump();
  std::string out, err;
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", d.url(), "submit", dir.file("s.json")}, out,
                        err),
            1);
  EXPECT_NE(err.find("401"), std::string::npos) << err;
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", d.url(), "--token-file", dir.file("wrong"),
                         "submit", dir.file("s.json")},
                        out, err),
            1);
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", d.url(), "--token-file", dir.file("token"),
                         "submit", dir.file("s.json"), "--wait"},
                        out, err),
            0)
      << err;
  EXPECT_NE(out.find("completed"), std::string::npos) << out;
}

}  // namespace
}  // namespace lfdem::testing
