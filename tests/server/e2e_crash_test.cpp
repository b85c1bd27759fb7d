// End-to-end crash and restart: kill -9 after the first committed checkpoint and restart on
// the same data directory; a corrupted newest checkpoint; a clean SIGTERM shutdown. In every
// case the job resumes from a checkpoint (never from 0 when one exists), completes, and its
// time series has strictly increasing strain, no gap, no duplicate, and equals an
// uninterrupted run's.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <filesystem>

#include "harness.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/snapshot_file.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

double metric(Http& http, const std::string& name) {
  const std::string text = http.get("/metrics").body;
  const auto at = text.find("\n" + name + " ");
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + name.size() + 2));
}

// Strictly increasing strain in steps of every_strain: no gap, no duplicate.
void expect_regular_strain(const std::vector<std::vector<double>>& rows, double every,
                           double target) {
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front()[0], 0.0);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_GT(rows[i][0], rows[i - 1][0]) << "row " << i;
    EXPECT_NEAR(rows[i][0] - rows[i - 1][0], every, 1e-9) << "gap or duplicate at row " << i;
  }
  EXPECT_NEAR(rows.back()[0], target, 1e-9);
}

void expect_equal_to_uninterrupted(Http& http, const std::string& id, const json& spec) {
  const auto got = rows_of(http.get("/v1/jobs/" + id + "/timeseries").json());
  expect_regular_strain(got, 0.01, spec["strain"].get<double>());
  const auto expected = run_engine_directly(spec);
  EXPECT_LE(max_relative_difference(got, expected), 1e-10);
}

// The particle positions of an uninterrupted in-process run at every snapshot strain.
std::vector<std::vector<double>> frames_directly(const json& spec) {
  std::vector<std::vector<double>> out;
  auto parsed = parse_run_spec(spec, SpecParseOptions{});
  if (!parsed.ok()) return out;
  auto conf = build_configuration(*parsed);
  if (!conf.ok()) return out;
  auto sim = Simulation::create(parsed->run, *conf).value();
  const double every = parsed->snapshot_every_strain;
  Sample s;
  if (!sim->sample_now(s).ok()) return out;
  while (true) {
    if (std::fabs(s.strain - std::round(s.strain / every) * every) < 1e-9) out.push_back(sim->frame().position);
    if (sim->finished() || !sim->advance(s).ok()) break;
  }
  return out;
}

// The job's frames: one every snapshot_every_strain from 0, no gap, no duplicate, each frame's
// positions those of an uninterrupted run to the last bit.
void expect_frames_of_uninterrupted(const std::string& data_dir, const std::string& id, const json& spec) {
  auto env = store::make_posix_env();
  const std::string dir = store::job_dir(data_dir, id);
  auto list = store::list_snapshots(*env, dir);
  ASSERT_TRUE(list.ok()) << list.status().to_string();
  const double every = spec["output"]["snapshot_every_strain"].get<double>();
  const auto expected = frames_directly(spec);
  ASSERT_EQ(list->size(), expected.size());
  for (std::size_t k = 0; k < list->size(); ++k) {
    EXPECT_NEAR((*list)[k].strain, k * every, 1e-9) << "gap or duplicate at frame " << k;
    auto frame = store::read_snapshot(*env, dir, k);
    ASSERT_TRUE(frame.ok()) << frame.status().to_string();
    EXPECT_EQ(frame->position, expected[k]) << "frame " << k;
  }
}

TEST(CrashE2E, KillNineAfterFirstCheckpointResumesFromIt) {
  TempDir dir;
  json spec = small_spec(0.3, 0.05);
  spec["output"]["snapshot_every_strain"] = 0.05;
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  std::string id;
  double ckpt_strain = 0;
  {
    Http http(d.port());
    id = submit(http, spec);
    ASSERT_FALSE(id.empty());
    json job = wait_for_job(
        http, id, [](const json& j) { return !j["checkpoints"].empty() || is_terminal(j); },
        std::chrono::seconds(60), std::chrono::milliseconds(5));
    ASSERT_EQ(job["state"], "running") << job.dump();
    ckpt_strain = job["checkpoints"][0]["strain"].get<double>();
    EXPECT_NEAR(ckpt_strain, 0.05, 1e-9);
    d.kill9();
  }
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  // Soon after the restart the job is claimed again, at the checkpoint's strain, not at 0.
  json after = wait_for_job(http, id, [](const json& j) { return j["attempts"] == 2; },
                            std::chrono::seconds(10), std::chrono::milliseconds(5));
  EXPECT_EQ(after["attempts"], 2) << after.dump();
  EXPECT_GE(after["progress"]["strain"].get<double>(), ckpt_strain - 1e-12) << after.dump();
  json job = wait_for_job(http, id, is_terminal, std::chrono::seconds(90));
  ASSERT_EQ(job["state"], "completed") << job.dump() << d.log();
  EXPECT_EQ(job["attempts"], 2);
  EXPECT_EQ(metric(http, "lfdem_resumes_total"), 1) << d.log();
  EXPECT_NE(d.log().find("resumed from ckpt-"), std::string::npos);
  EXPECT_NE(d.log().find("requeued job " + id), std::string::npos);
  expect_equal_to_uninterrupted(http, id, spec);
  expect_frames_of_uninterrupted(d.data_dir(), id, spec);
}

TEST(CrashE2E, CorruptNewestCheckpointFallsBackToThePreviousOne) {
  TempDir dir;
  const json spec = small_spec(0.3, 0.05, 60, 5);
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  std::string id, newest, previous;
  {
    Http http(d.port());
    id = submit(http, spec);
    json job = wait_for_job(
        http, id, [](const json& j) { return j["checkpoints"].size() >= 2 || is_terminal(j); },
        std::chrono::seconds(60), std::chrono::milliseconds(5));
    d.kill9();
    ASSERT_EQ(job["state"], "running") << job.dump();
    const auto& cps = job["checkpoints"];
    newest = cps[cps.size() - 1]["file"];
    previous = cps[cps.size() - 2]["file"];
  }
  // Corrupt every checkpoint file newer than `previous` (one may have been committed after
  // our last look): truncate each to half its size.
  const std::string job_dir = dir.file("data") + "/jobs/" + id;
  for (const auto& e : fs::directory_iterator(job_dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("ckpt-", 0) == 0 && name > previous) {
      const auto size = fs::file_size(e.path());
      fs::resize_file(e.path(), size / 2);
    }
  }
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json job = wait_for_job(http, id, is_terminal, std::chrono::seconds(90));
  ASSERT_EQ(job["state"], "completed") << job.dump() << d.log();
  const std::string log = d.log();
  EXPECT_NE(log.find("skipping checkpoint " + newest), std::string::npos) << log;
  EXPECT_NE(log.find("resumed from " + previous), std::string::npos) << log;
  EXPECT_GE(metric(http, "lfdem_checkpoints_skipped_total"), 1);
  expect_equal_to_uninterrupted(http, id, spec);
}

TEST(CrashE2E, SigtermCheckpointsAndTheNextStartResumes) {
  TempDir dir;
  const json spec = small_spec(0.3, 10.0, 60, 8);  // no periodic checkpoint before the end
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  std::string id;
  double stopped_at = 0;
  {
    Http http(d.port());
    id = submit(http, spec);
    json job = wait_for_job(
        http, id,
        [](const json& j) { return j["progress"]["strain"].get<double>() >= 0.05 || is_terminal(j); },
        std::chrono::seconds(60), std::chrono::milliseconds(10));
    ASSERT_EQ(job["state"], "running");
    EXPECT_EQ(d.signal_and_wait(SIGTERM), 0) << d.log();
  }
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json first = wait_for_job(http, id, [](const json& j) { return j["attempts"] == 2; },
                            std::chrono::seconds(10), std::chrono::milliseconds(5));
  ASSERT_FALSE(first["checkpoints"].empty()) << first.dump();  // written at shutdown
  stopped_at = first["checkpoints"].back()["strain"].get<double>();
  EXPECT_GT(stopped_at, 0.0);
  EXPECT_LT(stopped_at, 0.3);
  EXPECT_GE(first["progress"]["strain"].get<double>(), stopped_at - 1e-12);
  json job = wait_for_job(http, id, is_terminal, std::chrono::seconds(90));
  ASSERT_EQ(job["state"], "completed") << d.log();
  EXPECT_EQ(job["attempts"], 2);
  EXPECT_EQ(d.log().find("requeued job " + id), std::string::npos)
      << "a clean shutdown must hand the job back itself";
  expect_equal_to_uninterrupted(http, id, spec);
}

// Issue 9 item 7: a jobs.db truncated to 0 bytes beside the old job directories must not start
// as an empty store (the next job would get j-000001 and inherit the old job's checkpoints).
TEST(CrashE2E, ZeroByteDatabaseIsRefusedAtStart) {
  TempDir dir;
  const json spec = small_spec(0.05, 0.05);
  DaemonProcess d(dir.file("data"));
  ASSERT_TRUE(d.start()) << d.log();
  std::string id;
  {
    Http http(d.port());
    id = submit(http, spec);
    ASSERT_FALSE(id.empty());
    json job = wait_for_job(http, id, is_terminal, std::chrono::seconds(90));
    ASSERT_EQ(job["state"], "completed") << d.log();
  }
  ASSERT_EQ(d.signal_and_wait(SIGTERM), 0) << d.log();
  const fs::path db = fs::path(dir.file("data")) / "jobs.db";
  fs::resize_file(db, 0);
  for (const char* side : {"-wal", "-shm"}) fs::remove(db.string() + side);
  EXPECT_FALSE(d.start()) << "lfdemd served an empty store beside job " << id << "'s files";
  EXPECT_NE(d.log().find("refusing to serve"), std::string::npos) << d.log();
  EXPECT_TRUE(fs::exists(fs::path(dir.file("data")) / "jobs" / id / "results.log"));
}

}  // namespace
}  // namespace lfdem::testing
