// Completing a job against a real SQLite file: a job is completed only with a
// checkpoint recorded at its final strain, written in the same transaction as
// its final progress.
//
// The failure this guards against (issue 14 item 7): while another connection
// held the write lock (a sweep's 5000-point insert, 24-58 s), a worker's final
// record_checkpoint and progress update failed with "database is locked", the
// lock then went away, and the bare completion that followed succeeded: the job
// was completed at strain 0 with no checkpoint.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

// Another process's connection holding SQLite's write lock until release().
class WriteLock {
public:
  explicit WriteLock(const std::string &path) {
    sqlite3_open(path.c_str(), &db_);
    ok_ = sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) ==
          SQLITE_OK;
  }
  ~WriteLock() { release(); }
  bool ok() const { return ok_; }
  void release() {
    if (db_) {
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
      sqlite3_close(db_);
      db_ = nullptr;
    }
  }

private:
  sqlite3 *db_ = nullptr;
  bool ok_ = false;
};

TEST(Completion, LockedFinalWritesThenCompletionLeavesTheJobRunning) {
  TempDir dir;
  StoreOptions o;
  o.busy_timeout_ms = 50;
  auto opened = JobStore::open(database_path(dir.path()), make_posix_env(), o);
  LFDEM_ASSERT_OK(opened);
  JobStore &store = **opened;
  NewJob nj;
  nj.spec = R"({"strain":1})";
  nj.target_strain = 1;
  auto made = store.create(nj);
  LFDEM_ASSERT_OK(made);
  const std::string id = made->job.id;
  auto claimed = store.claim_next("w");
  ASSERT_TRUE(claimed.ok() && claimed->has_value());

  Progress final;
  final.strain = 1;
  final.target_strain = 1;
  final.eta_r = 7.5;
  const CheckpointRecord ckpt{id, 1.0, "ckpt-00001.0000.h5",
                              "", 100, "fnv1a64:0123456789abcdef"};
  {
    WriteLock lock(database_path(dir.path()));
    ASSERT_TRUE(lock.ok());
    EXPECT_EQ(store.record_checkpoint(ckpt).code(), ErrorCode::kBusy);
    EXPECT_EQ(store.update_progress(id, "w", final).code(), ErrorCode::kBusy);
  }
  // The lock is gone; the worker's completion must not land without the final
  // checkpoint.
  auto premature = store.complete(id, "w", final);
  ASSERT_FALSE(premature.ok())
      << "completed without a checkpoint at its final strain";
  EXPECT_EQ(premature.status().code(), ErrorCode::kInvalidArgument);
  auto still = store.get(id);
  LFDEM_ASSERT_OK(still);
  EXPECT_EQ(still->state, JobState::kRunning);

  LFDEM_ASSERT_OK(store.record_checkpoint(ckpt));
  auto done = store.complete(id, "w", final);
  LFDEM_ASSERT_OK(done);
  EXPECT_EQ(done->state, JobState::kCompleted);
  EXPECT_EQ(done->progress.strain, 1.0)
      << "the final progress is recorded with the completion";
  EXPECT_EQ(done->progress.eta_r, 7.5);
  ASSERT_EQ(done->checkpoints.size(), 1u);
}

TEST(Completion, ACheckpointAtAnEarlierStrainIsNotEnough) {
  TempDir dir;
  auto opened = JobStore::open(database_path(dir.path()), make_posix_env());
  LFDEM_ASSERT_OK(opened);
  JobStore &store = **opened;
  NewJob nj;
  nj.spec = R"({"strain":2})";
  nj.target_strain = 2;
  auto made = store.create(nj);
  LFDEM_ASSERT_OK(made);
  auto claimed = store.claim_next("w");
  ASSERT_TRUE(claimed.ok() && claimed->has_value());
  LFDEM_ASSERT_OK(
      store.record_checkpoint({made->job.id, 1.0, "ckpt-1.h5", "", 1, "x"}));
  Progress final;
  final.strain = 2;
  EXPECT_EQ(store.complete(made->job.id, "w", final).status().code(),
            ErrorCode::kInvalidArgument);
}

} // namespace
} // namespace lfdem::store
