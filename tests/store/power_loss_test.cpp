// Power loss, not just process death (as LevelDB's fault-injection test): a worker's sequence
// (job store, results log, checkpoints) runs on FaultInjectionEnv, the power goes at a random
// call, everything not fsynced is dropped, and the store is reopened with a fresh env. No
// acknowledged job, recorded checkpoint or acknowledged row may be lost, and the checkpoint a
// resume would use must validate. Also: ENOSPC and failing fsyncs lose nothing acknowledged.
#include <gtest/gtest.h>

#include <random>

#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/fault_env.hpp"
#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/results_file.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

constexpr const char* kSpec = R"({"strain": 100})";

Sample row_at(double strain) {
  Sample s;
  s.strain = strain;
  s.time = 2 * strain;
  s.eta_r = 10 + strain;
  return s;
}

EngineState state_at(double strain, std::uint64_t rows) {
  EngineState s;
  s.radii = {1.0, 1.4};
  s.positions = {1, 1, 1, 3, 1, 1};
  s.displacement = {strain, 0, 0, 0, 0, 0};
  s.box = {8, 8, 8};
  s.strain = strain;
  s.output_index = rows;
  s.rng_state = "7";
  return s;
}

// What the run acknowledged before the power went.
struct Acknowledged {
  std::vector<std::string> jobs;
  std::uint64_t rows = 0;
  std::vector<CheckpointRecord> checkpoints;
};

// The worker's sequence until the first failure; returns what was acknowledged.
Acknowledged run_until_failure(const std::string& data_dir, std::shared_ptr<FaultInjectionEnv> env) {
  Acknowledged ack;
  auto st = JobStore::open(database_path(data_dir), env);
  if (!st.ok()) return ack;
  for (int j = 0; j < 2; ++j) {
    NewJob nj;
    nj.name = "job" + std::to_string(j);
    nj.spec = R"({"strain": 100, "n": )" + std::to_string(j) + "}";
    nj.target_strain = 100;
    auto made = (*st)->create(nj);
    if (!made.ok()) return ack;
    ack.jobs.push_back(made->job.id);
  }
  auto job = (*st)->claim_next("w1");
  if (!job.ok() || !*job) return ack;
  const std::string dir = job_dir(data_dir, (*job)->id);
  auto results = ResultsFile::open(env, dir, kSpec);
  if (!results.ok()) return ack;
  for (int batch = 1; batch <= 20; ++batch) {
    std::vector<Sample> rows;
    for (int k = 0; k < 3; ++k) rows.push_back(row_at(0.1 * (3 * (batch - 1) + k + 1)));
    if (!(*results)->append(rows).ok()) return ack;
    ack.rows += rows.size();
    if (batch % 4 == 0) {
      auto w = write_checkpoint(*env, dir, state_at(rows.back().strain, ack.rows), kSpec, "test");
      if (!w.ok()) return ack;
      CheckpointRecord rec{(*job)->id, w->strain, w->file, "", w->bytes, w->checksum};
      if (!(*st)->record_checkpoint(rec).ok()) return ack;
      ack.checkpoints.push_back(rec);
    }
  }
  return ack;
}

// Reopens after the crash with a fresh env and checks nothing acknowledged is lost.
void check_after_crash(const std::string& data_dir, const Acknowledged& ack) {
  auto env = make_posix_env();
  auto st = JobStore::open(database_path(data_dir), env);
  ASSERT_TRUE(st.ok()) << st.status().to_string();
  for (const std::string& id : ack.jobs) {
    auto job = (*st)->get(id);
    ASSERT_TRUE(job.ok()) << "acknowledged job " << id << " lost: " << job.status().to_string();
  }
  if (ack.jobs.empty()) return;
  auto job = (*st)->get(ack.jobs[0]);
  ASSERT_TRUE(job.ok());
  ASSERT_GE(job->checkpoints.size(), ack.checkpoints.size());
  const std::string dir = job_dir(data_dir, ack.jobs[0]);
  for (const CheckpointRecord& rec : ack.checkpoints) {
    auto data = read_checkpoint(*env, join_path(dir, rec.file), rec.checksum);
    EXPECT_TRUE(data.ok()) << "recorded checkpoint " << rec.file << " lost or damaged: "
                           << data.status().to_string();
  }
  CheckpointSearch found = load_latest_good_checkpoint(*env, job->checkpoints, dir);
  if (!ack.checkpoints.empty()) {
    ASSERT_TRUE(found.data.has_value());
    EXPECT_GE(found.record->strain, ack.checkpoints.back().strain);
  }
  if (found.data) {  // the one a resume uses validates, and its rows exist
    auto again = read_checkpoint(*env, join_path(dir, found.record->file), found.record->checksum);
    EXPECT_TRUE(again.ok());
  }
  if (!env->file_exists(dir)) {
    EXPECT_EQ(ack.rows, 0u);
    return;
  }
  auto results = ResultsFile::open(env, dir, kSpec);
  ASSERT_TRUE(results.ok()) << results.status().to_string();
  ASSERT_GE((*results)->rows(), ack.rows) << "acknowledged rows lost";
  auto rows = (*results)->read();
  ASSERT_TRUE(rows.ok());
  for (std::uint64_t i = 0; i < ack.rows; ++i) {
    EXPECT_EQ((*rows)[i].strain, row_at(0.1 * static_cast<double>(i + 1)).strain) << "row " << i;
    EXPECT_EQ((*rows)[i].eta_r, row_at(0.1 * static_cast<double>(i + 1)).eta_r) << "row " << i;
  }
  if (found.data) EXPECT_LE(found.data->state.output_index, (*results)->rows());
}

TEST(PowerLoss, NothingAcknowledgedIsLostAtARandomPoint) {
  std::mt19937 rng(20240901);
  int crashes = 0, files_dropped = 0;
  for (int trial = 0; trial < 40; ++trial) {
    TempDir dir;
    auto env = std::make_shared<FaultInjectionEnv>(make_posix_env());
    const int at = std::uniform_int_distribution<int>(0, 42)(rng);
    env->power_off_after(at);
    const Acknowledged ack = run_until_failure(dir.path(), env);
    if (env->powered_off()) ++crashes;
    files_dropped += env->drop_unsynced_data();
    SCOPED_TRACE("power lost after " + std::to_string(at) + " calls; rows acknowledged " +
                 std::to_string(ack.rows) + ", checkpoints " +
                 std::to_string(ack.checkpoints.size()));
    check_after_crash(dir.path(), ack);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(crashes, 30) << "the power loss should land inside most runs";
  std::printf("[power-loss] 40 runs, %d crashed mid-run, %d unsynced files dropped or cut\n",
              crashes, files_dropped);
}

TEST(PowerLoss, DropRemovesUnsyncedBytesAndEntries) {
  TempDir dir;
  auto env = std::make_shared<FaultInjectionEnv>(make_posix_env());
  const std::string durable = dir.file("durable"), fresh = dir.file("fresh");
  ASSERT_TRUE(env->write_file_atomic(durable, "abc").ok());      // renamed: entry durable
  ASSERT_TRUE(env->append_file(durable, "def", /*sync=*/true).ok());
  ASSERT_TRUE(env->append_file(durable, "ghi", /*sync=*/false).ok());  // not durable
  ASSERT_TRUE(env->write_file(fresh, "xyz").ok());  // content synced, entry not
  EXPECT_EQ(env->drop_unsynced_data(), 2);
  EXPECT_EQ(*env->read_file(durable), "abcdef");
  EXPECT_FALSE(env->file_exists(fresh));
}

TEST(PowerLoss, NoSpaceOnAppendLosesNoAcknowledgedRow) {
  TempDir dir;
  auto env = std::make_shared<FaultInjectionEnv>(make_posix_env());
  auto results = ResultsFile::open(env, dir.path(), kSpec);
  ASSERT_TRUE(results.ok()) << results.status().to_string();
  ASSERT_TRUE((*results)->append({row_at(0.1), row_at(0.2)}).ok());
  env->fail_writes_no_space("results.log");
  Status full = (*results)->append({row_at(0.3), row_at(0.4)});
  ASSERT_FALSE(full.ok());
  EXPECT_NE(full.message().find("No space left"), std::string::npos) << full.to_string();
  ASSERT_TRUE((*results)->append({row_at(0.3)}).ok()) << "the disk has room again";
  results->reset();
  env->drop_unsynced_data();
  auto reopened = ResultsFile::open(make_posix_env(), dir.path(), kSpec);
  ASSERT_TRUE(reopened.ok());
  auto rows = (*reopened)->read();
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 3u) << "half-written batch must not sit between acknowledged rows";
  EXPECT_EQ((*rows)[2].strain, 0.3);
}

TEST(PowerLoss, FailedFsyncOfACheckpointIsNotRecordedAndThePreviousOneIsUsed) {
  TempDir dir;
  auto env = std::make_shared<FaultInjectionEnv>(make_posix_env());
  auto first = write_checkpoint(*env, dir.path(), state_at(1.0, 11), kSpec, "t");
  ASSERT_TRUE(first.ok());
  env->fail_syncs("ckpt-00002");
  auto second = write_checkpoint(*env, dir.path(), state_at(2.0, 21), kSpec, "t");
  ASSERT_FALSE(second.ok()) << "a checkpoint whose fsync failed was acknowledged";
  env->fail_writes_no_space("ckpt-00003");
  auto third = write_checkpoint(*env, dir.path(), state_at(3.0, 31), kSpec, "t");
  ASSERT_FALSE(third.ok());
  EXPECT_NE(third.status().message().find("No space left"), std::string::npos);
  env->drop_unsynced_data();
  std::vector<CheckpointRecord> records{{"j", 1.0, first->file, "", first->bytes, first->checksum}};
  auto penv = make_posix_env();
  CheckpointSearch found = load_latest_good_checkpoint(*penv, records, dir.path());
  ASSERT_TRUE(found.data.has_value());
  EXPECT_EQ(found.data->state.output_index, 11u);
  EXPECT_GE(env->faults_injected(), 2);
}

}  // namespace
}  // namespace lfdem::store
