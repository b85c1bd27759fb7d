// End-to-end tests of lfdemd --executor slurm on a real one-node Slurm (slurm_cluster.hpp):
// the real daemon, sbatch, squeue, scontrol, scancel, and `lfdem worker` run by slurmd.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "harness.hpp"
#include "slurm_cluster.hpp"

namespace lfdem::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

std::vector<std::string> slurm_flags(std::vector<std::string> more = {}) {
  std::vector<std::string> f = {"--executor", "slurm", "--slurm-poll-seconds", "0.5",
                                "--slurm-worker", LFDEM_PATH};
  f.insert(f.end(), more.begin(), more.end());
  return f;
}

std::string sid_of(const json& job) {
  return job.contains("slurm_job_id") && job["slurm_job_id"].is_string()
             ? job["slurm_job_id"].get<std::string>()
             : std::string();
}

std::string slurm_state(const std::string& sid) {
  std::string s = shell("squeue --noheader --states=all --format=%T --jobs=" + sid).out;
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// Waits until Slurm runs the job's current Slurm job (and the worker has a checkpoint).
json wait_running_in_slurm(Http& http, const std::string& id, std::chrono::seconds timeout,
                           std::size_t checkpoints = 1) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  json doc;
  while (std::chrono::steady_clock::now() < deadline) {
    doc = http.get("/v1/jobs/" + id).json();
    const std::string sid = sid_of(doc);
    if (!sid.empty() && doc["state"] == "running" && slurm_state(sid) == "RUNNING" &&
        doc["checkpoints"].size() >= checkpoints)
      return doc;
    if (is_terminal(doc)) return doc;
    std::this_thread::sleep_for(200ms);
  }
  return doc;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(SlurmE2E, JobCompletesWithTheLocalExecutorsSeries) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  const json spec = small_spec(0.2, 0.05);
  DaemonProcess slurm(dir.file("slurm"), slurm_flags());
  ASSERT_TRUE(slurm.start()) << slurm.log();
  DaemonProcess local(dir.file("local"));
  ASSERT_TRUE(local.start()) << local.log();
  Http hs(slurm.port()), hl(local.port());
  const std::string js = submit(hs, spec), jl = submit(hl, spec);
  ASSERT_FALSE(js.empty());
  ASSERT_FALSE(jl.empty());
  json ds = wait_for_job(hs, js, is_terminal, 120s, 200ms);
  json dl = wait_for_job(hl, jl, is_terminal, 120s, 200ms);
  ASSERT_EQ(ds["state"], "completed") << ds.dump() << slurm.log();
  ASSERT_EQ(dl["state"], "completed") << dl.dump();
  EXPECT_EQ(ds["executor"], "slurm");
  EXPECT_EQ(dl["executor"], "local");
  EXPECT_TRUE(dl["slurm_job_id"].is_null());
  const std::string sid = sid_of(ds);
  ASSERT_FALSE(sid.empty());
  EXPECT_EQ(slurm_state(sid), "COMPLETED");
  EXPECT_EQ(ds["checkpoints"].size(), dl["checkpoints"].size());
  EXPECT_DOUBLE_EQ(ds["progress"]["strain"].get<double>(), 0.2);
  const auto rs = rows_of(hs.get("/v1/jobs/" + js + "/timeseries").json());
  const auto rl = rows_of(hl.get("/v1/jobs/" + jl + "/timeseries").json());
  ASSERT_EQ(rs.size(), 21u);
  EXPECT_EQ(max_relative_difference(rs, rl), 0.0);
  std::printf("[figure] slurm job completed in %.1f s\n", seconds_since(t0));
}

// The Slurm worker writes a job's snapshots through the same run driver, into the job
// directory lfdemd reads: the list, every frame in each format, the structure and a fit on a
// column are the local executor's, byte for byte.
TEST(SlurmE2E, SnapshotsAreServedAsTheLocalExecutors) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  json spec = small_spec(0.2, 0.1);
  spec["output"]["snapshot_every_strain"] = 0.05;
  spec["analysis"]["discard_strain"] = 0.1;
  DaemonProcess slurm(dir.file("slurm"), slurm_flags());
  ASSERT_TRUE(slurm.start()) << slurm.log();
  DaemonProcess local(dir.file("local"));
  ASSERT_TRUE(local.start()) << local.log();
  Http hs(slurm.port()), hl(local.port());
  const std::string js = submit(hs, spec), jl = submit(hl, spec);
  ASSERT_FALSE(js.empty());
  ASSERT_FALSE(jl.empty());
  const json ds = wait_for_job(hs, js, is_terminal, 120s, 200ms);
  ASSERT_EQ(ds["state"], "completed") << ds.dump() << slurm.log();
  ASSERT_EQ(ds["executor"], "slurm");
  ASSERT_EQ(wait_for_job(hl, jl, is_terminal, 120s, 200ms)["state"], "completed");
  EXPECT_TRUE(std::filesystem::exists(dir.file("slurm") + "/jobs/" + js + "/snapshots.h5"));

  const json list = hs.get("/v1/jobs/" + js + "/snapshots").json();
  ASSERT_EQ(list["snapshots"].size(), 5u) << list.dump();
  EXPECT_EQ(list["snapshots"], hl.get("/v1/jobs/" + jl + "/snapshots").json()["snapshots"]);
  for (std::size_t k = 0; k < 5; ++k)
    for (const char* format : {"json", "extxyz", "lammps-dump"}) {
      const std::string q = "/snapshots/" + std::to_string(k) + "?format=" + format;
      const HttpReply a = hs.get("/v1/jobs/" + js + q), b = hl.get("/v1/jobs/" + jl + q);
      ASSERT_EQ(a.status, 200) << q << a.body;
      EXPECT_TRUE(a.body == b.body) << q << " differs between the executors";
    }
  json structure = hs.get("/v1/jobs/" + js + "/structure").json();
  json expected = hl.get("/v1/jobs/" + jl + "/structure").json();
  ASSERT_EQ(structure["frames"].size(), 5u);
  structure.erase("id");
  expected.erase("id");
  EXPECT_EQ(structure, expected);
  const json fit_s = hs.post_json("/v1/analysis/relaxation-fit", {{"job", js}, {"column", "pressure"}}).json();
  const json fit_l = hl.post_json("/v1/analysis/relaxation-fit", {{"job", jl}, {"column", "pressure"}}).json();
  EXPECT_EQ(fit_s["points"], 21) << fit_s.dump();
  EXPECT_EQ(fit_s, fit_l);
  std::printf("[figure] slurm snapshots case took %.1f s\n", seconds_since(t0));
}

TEST(SlurmE2E, ScontrolRequeueResumesFromTheCheckpoint) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  // Long enough that the requeue lands while the run goes on: at 0.5 strain the faster engine
  // (single-precision factorisation) finished before Slurm acted, under a loaded machine.
  const double strain = 2.0;
  const json spec = small_spec(strain, 0.05);
  DaemonProcess d(dir.file("data"), slurm_flags());
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, spec);
  json doc = wait_running_in_slurm(http, id, 120s, 2);
  const std::string sid = sid_of(doc);
  ASSERT_EQ(doc["state"], "running") << doc.dump() << d.log();
  ASSERT_LT(doc["progress"]["strain"].get<double>(), strain);
  ASSERT_EQ(shell("scontrol requeue " + sid).status, 0);
  // Slurm holds a requeued job (BeginTime) for about two minutes; release it now.
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (std::chrono::steady_clock::now() < deadline && slurm_state(sid) != "RUNNING" &&
         !is_terminal(http.get("/v1/jobs/" + id).json())) {
    shell("scontrol update JobId=" + sid + " StartTime=now");
    std::this_thread::sleep_for(500ms);
  }
  doc = wait_for_job(http, id, is_terminal, 180s, 200ms);
  ASSERT_EQ(doc["state"], "completed") << doc.dump() << d.log();
  EXPECT_EQ(sid_of(doc), sid) << d.log();  // the same Slurm job, restarted by Slurm
  const std::string out = read_text(dir.file("data") + "/jobs/" + id + "/slurm-" + sid + ".out");
  // Whether the worker checkpointed on the SIGTERM of the requeue or was killed first (KillWait)
  // and resumes from the last periodic checkpoint, the series must be the uninterrupted one.
  EXPECT_NE(out.find("resumed from ckpt-"), std::string::npos) << out;
  std::printf("[figure] requeue: the worker %s\n",
              out.find("stopped by SIGTERM") != std::string::npos
                  ? "checkpointed on SIGTERM"
                  : "was stopped before its SIGTERM checkpoint");
  const auto rows = rows_of(http.get("/v1/jobs/" + id + "/timeseries").json());
  const auto direct = run_engine_directly(spec);
  ASSERT_EQ(rows.size(), direct.size());
  EXPECT_LE(max_relative_difference(rows, direct), 1e-10);
  std::printf("[figure] requeue case took %.1f s\n", seconds_since(t0));
}

TEST(SlurmE2E, ScancelFromOutsideCancelsTheJobWithTheReason) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  DaemonProcess d(dir.file("data"), slurm_flags());
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, small_spec(5.0, 0.05));
  json doc = wait_running_in_slurm(http, id, 120s);
  ASSERT_EQ(doc["state"], "running") << doc.dump();
  ASSERT_EQ(shell("scancel " + sid_of(doc)).status, 0);
  doc = wait_for_job(http, id, is_terminal, 60s, 200ms);
  EXPECT_EQ(doc["state"], "cancelled") << doc.dump();
  ASSERT_TRUE(doc["error"].is_string()) << doc.dump();
  EXPECT_NE(doc["error"].get<std::string>().find("scancel"), std::string::npos);
  EXPECT_NE(doc["error"].get<std::string>().find(sid_of(doc)), std::string::npos);
  std::printf("[figure] scancel case took %.1f s\n", seconds_since(t0));
}

TEST(SlurmE2E, ApiCancelScancelsAtOnceNotAtTheNextPoll) {
  // With a 30 s poll, a cancel that waited for the next poll held its Slurm
  // allocation for up to 30 s (10.3 s measured at the default interval).
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  TempDir dir;
  DaemonProcess d(dir.file("data"), {"--executor", "slurm", "--slurm-poll-seconds", "30",
                                     "--slurm-worker", LFDEM_PATH});
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, small_spec(50.0, 0.05));
  json doc = wait_running_in_slurm(http, id, 120s, 0);
  ASSERT_EQ(doc["state"], "running") << doc.dump() << d.log();
  const std::string sid = sid_of(doc);
  ASSERT_EQ(slurm_state(sid), "RUNNING");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(http.post_json("/v1/jobs/" + id + "/cancel", json::object()).status, 200);
  const auto deadline = t0 + 20s;
  while (std::chrono::steady_clock::now() < deadline &&
         (slurm_state(sid) == "RUNNING" || slurm_state(sid) == "PENDING"))
    std::this_thread::sleep_for(100ms);
  const double took = seconds_since(t0);
  std::printf("[figure] API cancel to Slurm job %s leaving RUNNING: %.2f s (poll 30 s)\n",
              sid.c_str(), took);
  EXPECT_LT(took, 5.0) << "scancel waited for the next poll\n" << d.log();
  EXPECT_EQ(http.get("/v1/jobs/" + id).json()["state"], "cancelled");
}

TEST(SlurmE2E, ApiPauseCheckpointsAndResumeSubmitsAgain) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  TempDir dir;
  const json spec = small_spec(0.4, 0.05);
  DaemonProcess d(dir.file("data"), slurm_flags());
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, spec);
  json doc = wait_running_in_slurm(http, id, 120s);
  ASSERT_EQ(doc["state"], "running") << doc.dump();
  const std::string first = sid_of(doc);
  ASSERT_EQ(http.post_json("/v1/jobs/" + id + "/pause", json::object()).status, 200);
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < deadline &&
         (slurm_state(first) == "RUNNING" || slurm_state(first) == "COMPLETING"))
    std::this_thread::sleep_for(200ms);
  EXPECT_NE(slurm_state(first), "RUNNING");
  ASSERT_EQ(http.post_json("/v1/jobs/" + id + "/resume", json::object()).status, 200);
  doc = wait_for_job(http, id, is_terminal, 120s, 200ms);
  ASSERT_EQ(doc["state"], "completed") << doc.dump() << d.log();
  EXPECT_NE(sid_of(doc), first);  // resume is a new sbatch
  const auto rows = rows_of(http.get("/v1/jobs/" + id + "/timeseries").json());
  EXPECT_LE(max_relative_difference(rows, run_engine_directly(spec)), 1e-10);
}

// How many of the job's Slurm jobs (lfdem-<id>-<attempt>) Slurm runs now.
int live_slurm_jobs_of(const std::string& id) {
  std::istringstream names(
      shell("squeue --noheader --states=RUNNING,COMPLETING --format=%j").out);
  int n = 0;
  for (std::string name; std::getline(names, name);) n += name.rfind("lfdem-" + id + "-", 0) == 0;
  return n;
}

// A job paused and resumed at once is not submitted again while its Slurm job still runs to
// the pause's checkpoint, neither by the daemon that paused it nor by one restarted (kill -9)
// right after the pause: the job stays held by the slurm executor (jobs.db) until its Slurm
// job has left squeue. Never two of its Slurm jobs running; the rows are those of an
// uninterrupted run.
TEST(SlurmE2E, ResumeAtOnceAfterPauseWaitsForTheFirstSlurmJob) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  TempDir dir;
  const std::string data = dir.file("data");
  const json spec = small_spec(0.5, 0.05, 60, 7);
  auto d = std::make_unique<DaemonProcess>(data, slurm_flags());
  ASSERT_TRUE(d->start()) << d->log();
  auto http = std::make_unique<Http>(d->port());
  const std::string id = submit(*http, spec);
  int most = 0;
  for (int round = 0; round < 2; ++round) {
    json doc = wait_running_in_slurm(*http, id, 120s, round + 1);
    ASSERT_EQ(doc["state"], "running") << doc.dump() << d->log();
    ASSERT_EQ(http->post_json("/v1/jobs/" + id + "/pause", json::object()).status, 200);
    if (round == 1) {  // the daemon dies before it even signalled the Slurm job
      d->kill9();
      http.reset();
      d = std::make_unique<DaemonProcess>(data, slurm_flags());
      ASSERT_TRUE(d->start()) << d->log();
      http = std::make_unique<Http>(d->port());
    }
    ASSERT_EQ(http->post_json("/v1/jobs/" + id + "/resume", json::object()).status, 200);
    // Until the resumed job runs again, at most one of its Slurm jobs is alive at any moment.
    const auto deadline = std::chrono::steady_clock::now() + 120s;
    while (std::chrono::steady_clock::now() < deadline) {
      most = std::max(most, live_slurm_jobs_of(id));
      doc = http->get("/v1/jobs/" + id).json();
      if (is_terminal(doc) || (doc["state"] == "running" && sid_of(doc) != "" &&
                               slurm_state(sid_of(doc)) == "RUNNING" && most > 0))
        break;
      std::this_thread::sleep_for(100ms);
    }
  }
  json done = wait_for_job(*http, id, is_terminal, 180s, 200ms);
  ASSERT_EQ(done["state"], "completed") << done.dump() << d->log();
  // The restarted daemon took the paused job's hold up from jobs.db (adopt_held).
  EXPECT_NE(d->log().find("until it ends"), std::string::npos) << d->log();
  EXPECT_LE(most, 1) << "two Slurm jobs of one job ran at once\n" << d->log();
  const auto rows = rows_of(http->get("/v1/jobs/" + id + "/timeseries").json());
  const auto expected = run_engine_directly(spec);
  ASSERT_EQ(rows.size(), expected.size()) << d->log();
  for (std::size_t i = 1; i < rows.size(); ++i)
    ASSERT_NEAR(rows[i][0] - rows[i - 1][0], 0.01, 1e-9) << "row " << i;
  EXPECT_LE(max_relative_difference(rows, expected), 1e-10);
}

TEST(SlurmE2E, Kill9OfTheDaemonThenRestartAdoptsBothJobs) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  const std::string data = dir.file("data");
  // Long enough (3 strain units, several seconds each) that both are still running in Slurm
  // when the daemon dies: at 0.4 strain a job took 0.65 s, and the second was sometimes done
  // before the test saw it running.
  const json a = small_spec(3.0, 0.1, 60, 3), b = small_spec(3.0, 0.1, 60, 4);
  std::string ja, jb;
  {
    DaemonProcess d(data, slurm_flags());
    ASSERT_TRUE(d.start()) << d.log();
    Http http(d.port());
    ja = submit(http, a);
    jb = submit(http, b);
    ASSERT_EQ(wait_running_in_slurm(http, ja, 120s)["state"], "running");
    ASSERT_EQ(wait_running_in_slurm(http, jb, 120s)["state"], "running");
    d.kill9();
  }
  DaemonProcess d(data, slurm_flags());
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const json da = wait_for_job(http, ja, is_terminal, 180s, 200ms);
  const json db = wait_for_job(http, jb, is_terminal, 180s, 200ms);
  ASSERT_EQ(da["state"], "completed") << da.dump() << d.log();
  ASSERT_EQ(db["state"], "completed") << db.dump() << d.log();
  EXPECT_EQ(da["attempts"], 1);
  EXPECT_EQ(db["attempts"], 1);
  // Slurm's job list: exactly one Slurm job per lfdemd job, none started twice.
  std::map<std::string, int> per_job;
  std::istringstream list(shell("squeue --noheader --states=all --format=%j").out);
  for (std::string name; std::getline(list, name);) per_job[name]++;
  EXPECT_EQ(per_job["lfdem-" + ja + "-1"], 1);
  EXPECT_EQ(per_job["lfdem-" + jb + "-1"], 1);
  EXPECT_EQ(per_job.size(), 2u);
  EXPECT_LE(max_relative_difference(rows_of(http.get("/v1/jobs/" + ja + "/timeseries").json()),
                                    run_engine_directly(a)),
            1e-10);
  std::printf("[figure] kill -9 and adoption case took %.1f s\n", seconds_since(t0));
}

TEST(SlurmE2E, SbatchFailureKeepsTheJobQueuedUntilTheCauseIsGone) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  DaemonProcess d(dir.file("data"), slurm_flags({"--slurm-partition", "later"}));
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, small_spec(0.1, 0.05));
  json doc = wait_for_job(
      http, id, [](const json& j) { return j["error"].is_string(); }, 30s, 100ms);
  ASSERT_TRUE(doc["error"].is_string()) << doc.dump();
  EXPECT_EQ(doc["state"], "queued");
  EXPECT_NE(doc["error"].get<std::string>().find("sbatch failed"), std::string::npos);
  EXPECT_NE(doc["error"].get<std::string>().find("partition"), std::string::npos) << doc.dump();
  // Retried with backoff: between tries it is queued (running only while sbatch runs), never
  // failed, and the error stays on it.
  for (int i = 0; i < 20; ++i) {
    const json now = http.get("/v1/jobs/" + id).json();
    EXPECT_TRUE(now["state"] == "queued" || now["state"] == "running") << now.dump();
    EXPECT_TRUE(now["error"].is_string()) << now.dump();
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_EQ(shell("scontrol create PartitionName=later Nodes=ALL State=UP").status, 0);
  doc = wait_for_job(http, id, is_terminal, 120s, 200ms);
  EXPECT_EQ(doc["state"], "completed") << doc.dump() << d.log();
  EXPECT_TRUE(doc["error"].is_null());
  std::printf("[figure] sbatch failure case took %.1f s\n", seconds_since(t0));
}

TEST(SlurmE2E, BatchUsr1CheckpointsRequeuesAndCompletes) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  const auto t0 = std::chrono::steady_clock::now();
  TempDir dir;
  // The time-limit warning lfdemd asks for (--signal=B:USR1@120) is a USR1 to the batch shell.
  // Waiting for Slurm's own timer made this test a race with the machine's speed (slurmctld
  // sends it up to a minute early or late, and a fast machine finished the run first), so the
  // test sends the same signal to the same process itself, once the run has a checkpoint and
  // is far from its end.
  const json spec = small_spec(3.0, 0.05);
  DaemonProcess d(dir.file("data"), slurm_flags());
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  const std::string id = submit(http, spec);
  const json first = wait_running_in_slurm(http, id, 120s);
  ASSERT_EQ(first["state"], "running") << first.dump() << d.log();
  ASSERT_LT(first["progress"]["strain"].get<double>(), 2.0) << first.dump();
  ASSERT_EQ(shell("scancel --signal=USR1 --batch " + sid_of(first)).status, 0);
  const json doc = wait_for_job(http, id, is_terminal, 900s, 500ms);
  ASSERT_EQ(doc["state"], "completed") << doc.dump() << d.log();
  EXPECT_EQ(doc["attempts"].get<int>(), 2) << doc.dump();
  EXPECT_NE(sid_of(doc), sid_of(first)) << "the resumed run is a new Slurm job";
  const std::string jobdir = dir.file("data") + "/jobs/" + id;
  std::string outs;
  for (const auto& e : std::filesystem::directory_iterator(jobdir))
    if (e.path().filename().string().rfind("slurm-", 0) == 0 && e.path().extension() == ".out")
      outs += read_text(e.path().string());
  EXPECT_NE(outs.find("stopped by SIGUSR1"), std::string::npos) << outs << d.log();
  EXPECT_NE(outs.find("resumed from ckpt-"), std::string::npos) << outs;
  const auto rows = rows_of(http.get("/v1/jobs/" + id + "/timeseries").json());
  const auto direct = run_engine_directly(spec);
  EXPECT_LE(max_relative_difference(rows, direct), 1e-10);
  std::printf("[figure] batch USR1 case took %.1f s over %d Slurm jobs\n", seconds_since(t0),
              doc["attempts"].get<int>());
}

TEST(SlurmE2E, ASweepCompletes) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  TempDir dir;
  DaemonProcess d(dir.file("data"), slurm_flags());
  ASSERT_TRUE(d.start()) << d.log();
  Http http(d.port());
  json body = {{"name", "s"}, {"base", small_spec(0.1, 0.05)},
               {"axes", {{"control.stress", {0.5, 2.0}}}}};
  HttpReply r = http.post_json("/v1/sweeps", body);
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string sweep = r.json()["id"];
  json s;
  for (int i = 0; i < 600; ++i) {
    s = http.get("/v1/sweeps/" + sweep).json();
    if (s["state"] == "completed" || s["state"] == "failed") break;
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_EQ(s["state"], "completed") << s.dump();
  for (const auto& p : s["points"]) {
    const json job = http.get("/v1/jobs/" + p["job_id"].get<std::string>()).json();
    EXPECT_EQ(job["executor"], "slurm");
    EXPECT_FALSE(sid_of(job).empty());
  }
}

TEST(SlurmE2E, StartupErrorsAreOneClearLine) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  TempDir dir;
  // No sbatch on PATH.
  ShellResult r = shell("env PATH=/nonexistent '" + std::string(LFDEMD_PATH) + "' --data-dir '" +
                        dir.file("a") + "' --listen 127.0.0.1:0 --executor slurm");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("sbatch is not on PATH"), std::string::npos) << r.out;
  // A controller that does not answer (a port nobody listens on).
  const std::string conf = dir.file("dead.conf");
  shell("sed 's/^SlurmctldPort=.*/SlurmctldPort=16899/' \"$SLURM_CONF\" > '" + conf + "'");
  const auto t0 = std::chrono::steady_clock::now();
  r = shell("env SLURM_CONF='" + conf + "' '" + std::string(LFDEMD_PATH) + "' --data-dir '" +
            dir.file("b") + "' --listen 127.0.0.1:0 --executor slurm");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("cannot reach the Slurm controller"), std::string::npos) << r.out;
  EXPECT_LT(seconds_since(t0), 60.0);
}

}  // namespace
}  // namespace lfdem::testing

namespace lfdem::testing {
namespace {

// configuration.from_job through Slurm: lfdemd stages each parent's pinned checkpoint in the
// child's directory (lfdem/driver/staged_parent.hpp) and `lfdem worker` starts from it, so a
// chain of three (a stress ramp) gives the local executor's series exactly. Before the one run
// driver, the worker refused every from_job run.
TEST(SlurmE2E, AFromJobChainGivesTheLocalExecutorsSeries) {
  SlurmCluster cluster;
  LFDEM_REQUIRE_SLURM(cluster);
  TempDir dir;
  DaemonProcess slurm(dir.file("slurm"), slurm_flags());
  ASSERT_TRUE(slurm.start()) << slurm.log();
  DaemonProcess local(dir.file("local"));
  ASSERT_TRUE(local.start()) << local.log();
  Http hs(slurm.port()), hl(local.port());
  std::string ps = submit(hs, small_spec(0.1, 0.05)), pl = submit(hl, small_spec(0.1, 0.05));
  for (double stress : {2.0, 4.0}) {
    ASSERT_EQ(wait_for_job(hs, ps, is_terminal, 120s, 200ms)["state"], "completed") << slurm.log();
    ASSERT_EQ(wait_for_job(hl, pl, is_terminal, 120s, 200ms)["state"], "completed") << local.log();
    json child = small_spec(0.05, 0.05);
    child["configuration"] = {{"from_job", ps}};
    child["control"] = {{"stress", stress}};
    const std::string cs = submit(hs, child);
    child["configuration"] = {{"from_job", pl}};
    const std::string cl = submit(hl, child);
    ASSERT_FALSE(cs.empty());
    ASSERT_FALSE(cl.empty());
    ps = cs;
    pl = cl;
  }
  json ds = wait_for_job(hs, ps, is_terminal, 120s, 200ms);
  ASSERT_EQ(ds["state"], "completed") << ds.dump() << slurm.log();
  ASSERT_EQ(wait_for_job(hl, pl, is_terminal, 120s, 200ms)["state"], "completed") << local.log();
  EXPECT_EQ(ds["executor"], "slurm");
  const auto rs = rows_of(hs.get("/v1/jobs/" + ps + "/timeseries").json());
  const auto rl = rows_of(hl.get("/v1/jobs/" + pl + "/timeseries").json());
  ASSERT_EQ(rs.size(), 6u);
  EXPECT_EQ(max_relative_difference(rs, rl), 0.0);
}

}  // namespace
}  // namespace lfdem::testing
