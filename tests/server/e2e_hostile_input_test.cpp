// Issue 9, items 1, 6, 8 and 9c against a real lfdemd on loopback: configuration.file is no way
// into the daemon's disk (refused without --config-root; only regular, bounded files under it;
// content never echoed; one answer for every path outside it), configuration.inline carries a
// client's file, specs that could never finish are refused at submission, and the operator's
// files (--token-file, the lock file) fail fast with their reason.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "lfdem/bounded_file.hpp"
#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string configuration_text(int seed = 9) {
  GenerateParams g;
  g.particles = 60;
  g.phi = 0.5;
  g.size_ratio = 1.4;
  g.seed = static_cast<std::uint64_t>(seed);
  std::ostringstream out;
  write_text_configuration(out, generate_bidisperse(g).value());
  return out.str();
}

json spec_with(const json& configuration) {
  json s = small_spec(0.05);
  s["configuration"] = configuration;
  return s;
}

// The 400 problem for a body, as {field, detail}.
std::pair<std::string, std::string> refusal(Http& http, const json& body) {
  const HttpReply r = http.post_json("/v1/jobs", body);
  EXPECT_EQ(r.status, 400) << r.body;
  const json p = r.json();
  if (!p.is_object() || !p.contains("field") || !p.contains("detail")) return {"", r.body};
  return {p["field"].get<std::string>(), p["detail"].get<std::string>()};
}

TEST(HostileInputE2E, WithoutConfigRootEveryConfigurationFileIsRefusedAlike) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const auto zero = refusal(http, spec_with({{"file", "/dev/zero"}}));
  EXPECT_EQ(zero.first, "configuration.file");
  EXPECT_NE(zero.second.find("--config-root"), std::string::npos) << zero.second;
  EXPECT_NE(zero.second.find("configuration.inline"), std::string::npos) << zero.second;
  // An existing unreadable file, a missing one and a device: one answer.
  EXPECT_EQ(refusal(http, spec_with({{"file", "/etc/shadow"}})), zero);
  EXPECT_EQ(refusal(http, spec_with({{"file", "/nonexistent/conf.dat"}})), zero);
  EXPECT_EQ(http.get("/healthz").status, 200);
  EXPECT_TRUE(http.get("/v1/jobs").json()["jobs"].empty());
}

class ConfigRootE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_.file("confs");
    fs::create_directories(root_);
    daemon_ = std::make_unique<DaemonProcess>(
        dir_.file("data"),
        std::vector<std::string>{"--config-root", root_, "--http-threads", "3", "--max-watchers",
                                 "1", "--workers", "1", "--progress-interval", "0.05"});
    ASSERT_TRUE(daemon_->start()) << daemon_->log();
    http_ = std::make_unique<Http>(daemon_->port());
  }
  std::string in_root(const std::string& name) const { return root_ + "/" + name; }

  TempDir dir_;
  std::string root_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<Http> http_;
};

TEST_F(ConfigRootE2E, AFileUnderTheRootRuns) {
  std::ofstream(in_root("good.dat")) << configuration_text();
  const std::string id = submit(*http_, spec_with({{"file", in_root("good.dat")}}));
  ASSERT_FALSE(id.empty());
  const json job = wait_for_job(*http_, id, is_terminal, std::chrono::seconds(60));
  EXPECT_EQ(job["state"], "completed") << job.dump();
}

TEST_F(ConfigRootE2E, FifosDoNotBlockTheRequestThreads) {
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(mkfifo(in_root("fifo" + std::to_string(k)).c_str(), 0600), 0);
  std::vector<HttpReply> replies(3);
  std::vector<std::thread> threads;
  for (int k = 0; k < 3; ++k)
    threads.emplace_back([&, k] {
      Http own(daemon_->port());
      replies[k] = own.post_json("/v1/jobs", spec_with({{"file", in_root("fifo" + std::to_string(k))}}));
    });
  Http health(daemon_->port());
  const HttpReply h = health.get("/healthz");
  for (auto& t : threads) t.join();
  EXPECT_EQ(h.status, 200);
  for (const HttpReply& r : replies) {
    EXPECT_EQ(r.status, 400) << r.body;
    EXPECT_NE(r.json().value("detail", "").find("is not a regular file"), std::string::npos) << r.body;
  }
  EXPECT_EQ(http_->get("/healthz").status, 200);
}

TEST_F(ConfigRootE2E, ContentIsNeverEchoed) {
  const std::string secret = "SECRET=hunter2-do-not-print";
  std::ofstream(in_root("secret.dat")) << "# " << secret << "\n# 1 1 0.1 10 10 10 0.05 0.05 0\n";
  std::ofstream(in_root("values.dat"))
      << "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 1 1 0.1 10 " << secret << " 10 0.05 0.05 0\n";
  std::ofstream(in_root("row.dat"))
      << "# np1 np2 vf lx ly lz vf1 vf2 disp\n# 1 1 0.1 10 10 10 0.05 0.05 0\n1 1 1 1\n"
      << secret << " 2 2 1\n";
  for (const std::string name : {"secret.dat", "values.dat", "row.dat"}) {
    const HttpReply r = http_->post_json("/v1/jobs", spec_with({{"file", in_root(name)}}));
    EXPECT_EQ(r.status, 400) << r.body;
    EXPECT_EQ(r.body.find("hunter2"), std::string::npos) << r.body;
    EXPECT_EQ(r.body.find("SECRET"), std::string::npos) << r.body;
    EXPECT_NE(r.json().value("detail", "").find("line "), std::string::npos) << r.body;
  }
  const HttpReply in = http_->post_json(
      "/v1/jobs", spec_with({{"inline", "# " + secret + "\n# 1 1 0.1 10 10 10 0.05 0.05 0\n"}}));
  EXPECT_EQ(in.status, 400) << in.body;
  EXPECT_EQ(in.json().value("field", ""), "configuration.inline") << in.body;
  EXPECT_EQ(in.body.find("hunter2"), std::string::npos) << in.body;
}

TEST_F(ConfigRootE2E, OutsideTheRootExistenceIsNotRevealed) {
  fs::create_symlink("/etc/shadow", in_root("shadow-link"));
  fs::create_symlink("/dev/zero", in_root("zero-link"));
  const auto shadow = refusal(*http_, spec_with({{"file", "/etc/shadow"}}));
  EXPECT_EQ(shadow.first, "configuration.file");
  EXPECT_NE(shadow.second.find("--config-root"), std::string::npos) << shadow.second;
  EXPECT_EQ(refusal(*http_, spec_with({{"file", "/nonexistent/conf.dat"}})), shadow);
  EXPECT_EQ(refusal(*http_, spec_with({{"file", "/etc/passwd"}})), shadow);
  EXPECT_EQ(refusal(*http_, spec_with({{"file", in_root("../data/jobs.db")}})), shadow);
  EXPECT_EQ(refusal(*http_, spec_with({{"file", in_root("shadow-link")}})), shadow);
  EXPECT_EQ(refusal(*http_, spec_with({{"file", in_root("zero-link")}})), shadow);
  EXPECT_EQ(refusal(*http_, spec_with({{"file", "/dev/zero"}})), shadow);
}

TEST_F(ConfigRootE2E, AFileAboveTheSizeBoundIsRefusedUnread) {
  {
    std::ofstream big(in_root("big.dat"));
  }
  fs::resize_file(in_root("big.dat"), kMaxConfigurationBytes + 1);  // sparse: no disk used
  const auto r = refusal(*http_, spec_with({{"file", in_root("big.dat")}}));
  EXPECT_EQ(r.first, "configuration.file");
  EXPECT_NE(r.second.find("is larger than " + std::to_string(kMaxConfigurationBytes)),
            std::string::npos) << r.second;
}

TEST(HostileInputE2E, InlineConfigurationRunsAndIsKeptInTheJobDirectory) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string text = configuration_text(4);
  const std::string id = submit(http, spec_with({{"inline", text}}));
  ASSERT_FALSE(id.empty());
  const json job = wait_for_job(http, id, is_terminal, std::chrono::seconds(60));
  EXPECT_EQ(job["state"], "completed") << job.dump();
  std::ifstream kept(dir.file("data/jobs/" + id + "/configuration.dat"));
  ASSERT_TRUE(kept) << "no configuration.dat in the job directory";
  std::stringstream content;
  content << kept.rdbuf();
  EXPECT_EQ(content.str(), text);
  // The same particles as a generated run of the configuration it was written from.
  EXPECT_EQ(job["spec"]["configuration"]["inline"], text);
}

TEST(HostileInputE2E, SpecsThatCouldNeverFinishAreRefusedAtSubmission) {
  TempDir dir;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  struct Case {
    std::function<void(json&)> edit;
    std::string field;
    std::string says;
  };
  const std::vector<Case> cases = {
      {[](json& s) { s["strain"] = 1e300; }, "strain", "must be <= 100000"},
      {[](json& s) { s["output"]["every_strain"] = 1e-12; }, "output.every_strain", "rows"},
      {[](json& s) { s["integrator"] = {{"fixed_dt", 1e-300}}; }, "integrator.fixed_dt", "must be in"},
      {[](json& s) { s["integrator"] = {{"fixed_dt", 1e3}}; }, "integrator.fixed_dt", "must be in"},
      {[](json& s) { s["until"] = {{"rel_error", 0.05}, {"max_strain", 1e300}}; },
       "until.max_strain", "must be <= 100000"},
      {[](json& s) { s["output"]["checkpoint_every_strain"] = 1e-12; },
       "output.checkpoint_every_strain", "checkpoints"},
      {[](json& s) { s["configuration"]["generate"]["particles"] = 1099511627776LL; },
       "configuration.generate.particles", "(got 1099511627776)"},
  };
  for (const Case& c : cases) {
    json s = small_spec(0.05);
    c.edit(s);
    const auto r = refusal(http, s);
    EXPECT_EQ(r.first, c.field) << r.second;
    EXPECT_NE(r.second.find(c.says), std::string::npos) << r.second;
  }
  // The particles message names the real limit of this machine.
  json s = small_spec(0.05);
  s["configuration"]["generate"]["particles"] = 1099511627776LL;
  EXPECT_NE(refusal(http, s).second.find("[2, " + std::to_string(max_particles()) + "]"),
            std::string::npos);
  EXPECT_TRUE(http.get("/v1/jobs").json()["jobs"].empty());
}

TEST(HostileInputE2E, ATokenFileThatIsADeviceFailsFastWithItsReason) {
  TempDir dir;
  std::string out, err;
  const int status = run_capture({"/usr/bin/timeout", "20", lfdemd_path(), "--data-dir", dir.file("data"),
                                  "--listen", "127.0.0.1:0", "--token-file", "/dev/zero"},
                                 out, err);
  EXPECT_NE(status, 0);
  EXPECT_NE(status, 124) << "lfdemd was still reading /dev/zero after 20 s";
  EXPECT_NE(err.find("/dev/zero"), std::string::npos) << err;
  EXPECT_NE(err.find("is not a regular file"), std::string::npos) << err;
  // A token file far larger than a token is refused too, not read.
  {
    std::ofstream big(dir.file("big-token"));
  }
  fs::resize_file(dir.file("big-token"), 1 << 30);
  EXPECT_NE(run_capture({"/usr/bin/timeout", "20", lfdemd_path(), "--data-dir", dir.file("data"),
                         "--listen", "127.0.0.1:0", "--token-file", dir.file("big-token")},
                        out, err),
            0);
  EXPECT_NE(err.find("is larger than"), std::string::npos) << err;
}

TEST(HostileInputE2E, ALockFileThatCannotBeOpenedSaysWhy) {
  TempDir dir;
  fs::create_directories(dir.file("data/lfdemd.lock"));  // a directory where the file should be
  std::string out, err;
  EXPECT_NE(run_capture({"/usr/bin/timeout", "20", lfdemd_path(), "--data-dir", dir.file("data"),
                         "--listen", "127.0.0.1:0"},
                        out, err),
            0);
  EXPECT_NE(err.find("lfdemd.lock: Is a directory"), std::string::npos) << err;
}

TEST(HostileInputE2E, ConfigRootMustBeADirectory) {
  TempDir dir;
  std::string out, err;
  EXPECT_NE(run_capture({"/usr/bin/timeout", "20", lfdemd_path(), "--data-dir", dir.file("data"),
                         "--listen", "127.0.0.1:0", "--config-root", dir.file("absent")},
                        out, err),
            0);
  EXPECT_NE(err.find("--config-root"), std::string::npos) << err;
}

}  // namespace
}  // namespace lfdem::testing
