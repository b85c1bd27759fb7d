// The messages a newcomer met (issue 18), each quoted: the real lfdemctl and lfdemd on loopback.
// Also the provenance of a daemon job's files, GET /v1/version and the 202 body's warnings.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "harness.hpp"
#include "lfdem/number_text.hpp"
#include "lfdem/store/file_attributes.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;

class Messages : public ::testing::Test {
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
  std::string completed_job(std::string& out, std::string& err) {
    EXPECT_EQ(ctl({"--json", "submit", write("s.json", small_spec(0.1).dump()), "--wait"}, out, err), 0)
        << out << err;
    return json::parse(out)["id"];
  }
  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(Messages, AnUnreachableServerNamesTheUrlTheReasonAndTheHint) {
  std::string out, err;
  EXPECT_EQ(run_capture({lfdemctl_path(), "--server", "http://127.0.0.1:1", "list"}, out, err), 3);
  EXPECT_NE(err.find("error: cannot reach the server at http://127.0.0.1:1: connection refused "
                     "(nothing listens on port 1). Start lfdemd, or pass --server URL or set "
                     "LFDEM_SERVER to the daemon's address"),
            std::string::npos)
      << err;
}

TEST_F(Messages, BrokenJsonSaysTheLineAndColumn) {
  std::string out, err;
  const std::string f = write("broken.json", "{\n  \"strain\": 1,\n  oops\n}\n");
  EXPECT_EQ(ctl({"submit", f}, out, err), 2);
  EXPECT_NE(err.find(f + " is not valid JSON: parse error at line 3, column "), std::string::npos)
      << err;
  EXPECT_EQ(ctl({"submit", write("array.json", "[1, 2]")}, out, err), 2);
  EXPECT_NE(err.find("is not a JSON object (it holds array)"), std::string::npos) << err;
}

TEST_F(Messages, ASweepIdOrBodyPointsToTheSweepCommands) {
  std::string out, err;
  EXPECT_EQ(ctl({"status", "s-000001"}, out, err), 2);
  EXPECT_NE(err.find("that is a sweep id: use `lfdemctl sweep status s-000001`"), std::string::npos)
      << err;
  const json sweep{{"base", small_spec(0.1)}, {"axes", {{"control.stress", {1, 2}}}}};
  const std::string f = write("sweep.json", sweep.dump());
  EXPECT_EQ(ctl({"submit", f}, out, err), 2);
  EXPECT_NE(err.find("this is a sweep body (base and axes): use `lfdemctl sweep submit " + f + "`"),
            std::string::npos)
      << err;
}

TEST_F(Messages, ResumeOnACompletedJobPointsToExtend) {
  std::string out, err;
  const std::string id = completed_job(out, err);
  EXPECT_EQ(ctl({"resume", id}, out, err), 1);
  EXPECT_NE(err.find("a completed job runs further with extend: `lfdemctl extend " + id +
                     " --strain S`"),
            std::string::npos)
      << err;
}

TEST_F(Messages, AnUnknownColumnListsTheColumnsAndTheClosest) {
  std::string out, err;
  const std::string id = completed_job(out, err);
  EXPECT_EQ(ctl({"timeseries", id, "--columns", "etar"}, out, err), 1);
  EXPECT_NE(err.find("unknown column etar (closest: eta_r); the columns are strain, time, "),
            std::string::npos)
      << err;
}

TEST_F(Messages, SubmitHelpSaysTheFileIsSentInline) {
  std::string out, err;
  ctl({"submit", "--help"}, out, err);
  EXPECT_NE((out + err).find("a configuration.file is read here and sent inline"), std::string::npos)
      << out << err;
  EXPECT_EQ((out + err).find("made absolute"), std::string::npos) << out << err;
}

TEST_F(Messages, ASecondDaemonOnTheSamePortSaysWhyItCannotBind) {
  std::string out, err;
  const std::string port = std::to_string(daemon_->port());
  EXPECT_EQ(run_capture({lfdemd_path(), "--data-dir", dir_.file("data2"), "--listen",
                         "127.0.0.1:" + port},
                        out, err),
            1);
  EXPECT_NE(err.find("cannot bind 127.0.0.1:" + port + ": address in use (another program listens "
                     "there: stop it, or pick another --listen port; port 0 takes a free one)"),
            std::string::npos)
      << err;
}

TEST_F(Messages, TheSubmitAnswerWarnsWhenTheDiscardWindowCoversTheRun) {
  std::string out, err;
  json spec = small_spec(0.1);
  spec["analysis"]["discard_strain"] = 0.5;
  ASSERT_EQ(ctl({"--json", "submit", write("w.json", spec.dump())}, out, err), 0) << err;
  const json job = json::parse(out);
  ASSERT_TRUE(job.contains("warnings")) << job.dump(2);
  EXPECT_EQ(job["warnings"],
            json::array({"analysis.discard_strain (0.5) >= the run's strain (0.1): every row falls "
                         "in the discarded transient and the result will have no steady-state "
                         "estimate; lower analysis.discard_strain or run longer"}));
  // A spec whose window fits gets none.
  ASSERT_EQ(ctl({"--json", "submit", write("ok.json", small_spec(0.1).dump())}, out, err), 0) << err;
  EXPECT_FALSE(json::parse(out).contains("warnings")) << out;
}

TEST_F(Messages, ListShowsTheSteadyMeanOfEtaR) {
  std::string out, err;
  const std::string id = completed_job(out, err);
  Http http(daemon_->port());
  const json result = http.get("/v1/jobs/" + id + "/result").json();
  const json& eta = result["quantities"]["eta_r"];
  std::string want = lfdem::significant_text(eta["mean"].get<double>(), 4);
  if (eta["std_error"].is_number())
    want += " +- " + lfdem::significant_text(eta["std_error"].get<double>(), 2);
  const double last = http.get("/v1/jobs/" + id).json()["progress"]["eta_r"];
  ASSERT_EQ(ctl({"list"}, out, err), 0) << err;
  EXPECT_NE(out.find("ETA_R (STEADY)"), std::string::npos) << out;
  EXPECT_NE(out.find(" " + want + " "), std::string::npos) << out << " wants " << want;
  const std::string last_text = lfdem::significant_text(last, 4);
  if (want.rfind(last_text, 0) != 0)
    EXPECT_EQ(out.find(" " + last_text + " "), std::string::npos) << "the last row's eta_r: " << out;
}

TEST_F(Messages, VersionRouteAndDaemonFilesCarryTheProvenance) {
  Http http(daemon_->port());
  const json v = http.get("/v1/version").json();
  for (const char* k : {"version", "git", "build_type", "compiler"})
    EXPECT_TRUE(v.contains(k) && v[k].is_string()) << k << " in " << v.dump();
  std::string out, err;
  ASSERT_EQ(run_capture({lfdemd_path(), "--version"}, out, err), 0) << err;
  EXPECT_EQ(out.rfind("lfdemd " + v["version"].get<std::string>() + " (git ", 0), 0u) << out;

  const std::string id = completed_job(out, err);
  const json job = json::parse(out);
  const std::string job_dir = dir_.file("data") + "/jobs/" + id;
  std::map<std::string, std::map<std::string, std::string>> files;
  for (const auto& e : std::filesystem::directory_iterator(job_dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 3 || name.substr(name.size() - 3) != ".h5") continue;
    auto p = lfdem::store::read_provenance(e.path().string());
    ASSERT_TRUE(p.ok()) << name << ": " << p.status().to_string();
    for (const auto& [k, val] : *p) files[name][k] = val;
  }
  ASSERT_TRUE(files.count("results.h5")) << job_dir;
  ASSERT_TRUE(files.count("snapshots.h5")) << job_dir;
  ASSERT_GE(files.size(), 3u) << "a checkpoint besides results.h5 and snapshots.h5";
  const std::string code_version = files["results.h5"]["code_version"];
  EXPECT_EQ(code_version.rfind(v["version"].get<std::string>(), 0), 0u) << code_version;
  if (!v["git"].get<std::string>().empty())
    EXPECT_EQ(code_version, v["version"].get<std::string>() + "+" + v["git"].get<std::string>());
  for (auto& [name, attrs] : files) {
    EXPECT_EQ(attrs.size(), std::size(lfdem::store::kProvenanceNames)) << name;
    EXPECT_EQ(attrs["job_id"], id) << name;
    EXPECT_EQ(attrs["executor"], "local") << name;
    EXPECT_EQ(attrs["code_version"], code_version) << name;
    EXPECT_EQ(attrs["spec_hash"], files["results.h5"]["spec_hash"]) << name;
    EXPECT_EQ(attrs["spec_hash"].size(), 16u) << name;
    EXPECT_EQ(attrs["started_at"].size(), 20u) << name;
    EXPECT_EQ(attrs["finished_at"].size(), 20u) << name << " (the run completed)";
    EXPECT_FALSE(attrs["host"].empty()) << name;
  }
  // The same spec run by lfdem run hashes alike.
  const std::string spec_path = write("cli.json", small_spec(0.1).dump());
  ASSERT_EQ(run_capture({LFDEM_PATH, "run", spec_path, "--out", dir_.file("cli")}, out, err), 0) << err;
  std::ifstream side(dir_.file("cli") + "/provenance.json");
  EXPECT_EQ(json::parse(side)["spec_hash"], files["results.h5"]["spec_hash"]);
}

}  // namespace
}  // namespace lfdem::testing
