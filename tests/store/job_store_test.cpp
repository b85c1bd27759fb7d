// JobStore against a real SQLite file in a temporary directory.
#include "lfdem/store/job_store.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "lfdem/store/fault_env.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

class JobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    env_ = std::make_shared<FaultInjectionEnv>(make_posix_env());
    auto s = JobStore::open(database_path(dir_.path()), env_);
    ASSERT_TRUE(s.ok()) << s.status().to_string();
    store_ = std::move(*s);
  }

  Job make(const std::string& name, int priority = 0, double strain = 2.0) {
    NewJob nj;
    nj.name = name;
    nj.priority = priority;
    nj.spec = R"({"strain": )" + std::to_string(strain) + R"(, "control": {"stress": 1}})";
    nj.target_strain = strain;
    auto r = store_->create(nj);
    EXPECT_TRUE(r.ok()) << r.status().to_string();
    return r.ok() ? r->job : Job{};
  }

  TempDir dir_;
  std::shared_ptr<FaultInjectionEnv> env_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(JobStoreTest, CreateAndGet) {
  Job a = make("first", 3, 5.0);
  EXPECT_EQ(a.id, "j-000001");
  EXPECT_EQ(a.name, "first");
  EXPECT_EQ(a.priority, 3);
  EXPECT_EQ(a.state, JobState::kQueued);
  EXPECT_EQ(a.progress.target_strain, 5.0);
  EXPECT_EQ(a.attempts, 0);
  EXPECT_FALSE(a.started_at.has_value());
  EXPECT_EQ(a.spec_hash.rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(a.created_at.size(), 24u);  // 2024-01-01T00:00:00.000Z
  EXPECT_EQ(a.created_at.back(), 'Z');
  Job b = make("second");
  EXPECT_EQ(b.id, "j-000002");

  auto got = store_->get(a.id);
  LFDEM_ASSERT_OK(got);
  EXPECT_EQ(got->spec, a.spec);
  EXPECT_EQ(got->created_at, a.created_at);
  EXPECT_EQ(store_->get("j-999999").status().code(), ErrorCode::kNotFound);
}

TEST_F(JobStoreTest, RejectsSpecThatIsNotAJsonObject) {
  NewJob nj;
  nj.spec = "[1, 2";
  EXPECT_EQ(store_->create(nj).status().code(), ErrorCode::kInvalidArgument);
  nj.spec = "[1, 2]";
  EXPECT_EQ(store_->create(nj).status().code(), ErrorCode::kInvalidArgument);
  auto page = store_->list({});
  LFDEM_ASSERT_OK(page);
  EXPECT_TRUE(page->jobs.empty());
}

TEST_F(JobStoreTest, IdempotencyKeyReturnsTheFirstJob) {
  NewJob nj;
  nj.spec = R"({"strain": 1})";
  nj.idempotency_key = "key-1";
  auto first = store_->create(nj);
  LFDEM_ASSERT_OK(first);
  EXPECT_TRUE(first->created);
  // Same spec, other formatting: the canonical hash matches.
  nj.spec = R"({ "strain" : 1 })";
  auto again = store_->create(nj);
  LFDEM_ASSERT_OK(again);
  EXPECT_FALSE(again->created);
  EXPECT_EQ(again->job.id, first->job.id);
  nj.spec = R"({"strain": 2})";
  EXPECT_EQ(store_->create(nj).status().code(), ErrorCode::kConflict);
  nj.idempotency_key.reset();
  auto other = store_->create(nj);
  LFDEM_ASSERT_OK(other);
  EXPECT_NE(other->job.id, first->job.id);
}

TEST_F(JobStoreTest, ListPaginatesAndFilters) {
  for (int i = 0; i < 7; ++i) make("job" + std::to_string(i));
  ASSERT_TRUE(store_->pause("j-000003").ok());
  std::vector<std::string> seen;
  ListOptions o;
  o.limit = 3;
  int pages = 0;
  do {
    auto page = store_->list(o);
    LFDEM_ASSERT_OK(page);
    for (const Job& j : page->jobs) seen.push_back(j.id);
    o.cursor = page->next_cursor;
    ++pages;
  } while (!o.cursor.empty());
  EXPECT_EQ(pages, 3);
  ASSERT_EQ(seen.size(), 7u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_LT(seen[i - 1], seen[i]);

  ListOptions paused;
  paused.state = JobState::kPaused;
  auto p = store_->list(paused);
  LFDEM_ASSERT_OK(p);
  ASSERT_EQ(p->jobs.size(), 1u);
  EXPECT_EQ(p->jobs[0].id, "j-000003");
  EXPECT_TRUE(p->next_cursor.empty());

  ListOptions bad;
  bad.cursor = "garbage";
  EXPECT_EQ(store_->list(bad).status().code(), ErrorCode::kInvalidArgument);
}

TEST_F(JobStoreTest, ClaimTakesPriorityThenAge) {
  make("low", 0);
  make("high-old", 5);
  make("high-new", 5);
  auto c1 = store_->claim_next("w1");
  LFDEM_ASSERT_OK(c1);
  ASSERT_TRUE(c1->has_value());
  EXPECT_EQ((*c1)->name, "high-old");
  EXPECT_EQ((*c1)->state, JobState::kRunning);
  EXPECT_EQ((*c1)->owner, "w1");
  EXPECT_EQ((*c1)->attempts, 1);
  EXPECT_TRUE((*c1)->started_at.has_value());
  auto c2 = store_->claim_next("w1");
  EXPECT_EQ((*c2)->name, "high-new");
  auto c3 = store_->claim_next("w1");
  EXPECT_EQ((*c3)->name, "low");
  auto none = store_->claim_next("w1");
  LFDEM_ASSERT_OK(none);
  EXPECT_FALSE(none->has_value());
}

TEST_F(JobStoreTest, ProgressOnlyFromTheOwningWorkerWhileRunning) {
  Job j = make("p");
  auto c = store_->claim_next("w1");
  ASSERT_TRUE(c.ok() && c->has_value());
  Progress p;
  p.strain = 0.5;
  p.eta_r = 12.5;
  p.wall_seconds = 3;
  p.steps_per_second = 100;
  LFDEM_ASSERT_OK(store_->update_progress(j.id, "w1", p));
  auto got = store_->get(j.id);
  EXPECT_EQ(got->progress.strain, 0.5);
  EXPECT_EQ(got->progress.eta_r, 12.5);
  EXPECT_EQ(got->progress.target_strain, 2.0);  // not the worker's to change
  EXPECT_EQ(store_->update_progress(j.id, "w2", p).code(), ErrorCode::kConflict);
  LFDEM_ASSERT_OK(store_->cancel(j.id));
  p.strain = 0.9;
  EXPECT_EQ(store_->update_progress(j.id, "w1", p).code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->complete(j.id, "w1", p).status().code(), ErrorCode::kConflict);
  got = store_->get(j.id);
  EXPECT_EQ(got->state, JobState::kCancelled);
  EXPECT_EQ(got->progress.strain, 0.5);
  EXPECT_TRUE(got->finished_at.has_value());
  EXPECT_EQ(store_->update_progress("j-000099", "w1", p).code(), ErrorCode::kNotFound);
}

TEST_F(JobStoreTest, TransitionRules) {
  Job q = make("q");
  // queued: no complete/fail/resume; pause and cancel are fine.
  EXPECT_EQ(store_->resume(q.id).status().code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->set_state(q.id, JobState::kCompleted).status().code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->set_state(q.id, JobState::kRunning).status().code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->extend(q.id, 10).status().code(), ErrorCode::kConflict);
  auto paused = store_->pause(q.id);
  LFDEM_ASSERT_OK(paused);
  EXPECT_EQ(paused->state, JobState::kPaused);
  EXPECT_EQ(store_->pause(q.id).status().code(), ErrorCode::kConflict);
  auto resumed = store_->resume(q.id);
  LFDEM_ASSERT_OK(resumed);
  EXPECT_EQ(resumed->state, JobState::kQueued);

  // running: complete only by the owner; then extend back to queued with a new strain.
  auto c = store_->claim_next("w1");
  ASSERT_TRUE(c.ok() && c->has_value());
  EXPECT_EQ(store_->resume(q.id).status().code(), ErrorCode::kConflict);
  Progress p;
  p.strain = 2.0;
  EXPECT_EQ(store_->complete(q.id, "w2", p).status().code(), ErrorCode::kConflict);
  LFDEM_ASSERT_OK(store_->update_progress(q.id, "w1", p));
  LFDEM_ASSERT_OK(store_->record_checkpoint({q.id, 2.0, "ckpt-00002.0000.h5", "", 10, "x"}));
  auto done = store_->complete(q.id, "w1", p);
  LFDEM_ASSERT_OK(done);
  EXPECT_EQ(done->state, JobState::kCompleted);
  EXPECT_FALSE(done->owner.has_value());
  EXPECT_TRUE(done->finished_at.has_value());
  EXPECT_EQ(store_->cancel(q.id).status().code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->pause(q.id).status().code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->extend(q.id, 1.5).status().code(), ErrorCode::kInvalidArgument);
  auto ext = store_->extend(q.id, 4.0);
  LFDEM_ASSERT_OK(ext);
  EXPECT_EQ(ext->state, JobState::kQueued);
  EXPECT_EQ(ext->progress.target_strain, 4.0);
  EXPECT_FALSE(ext->finished_at.has_value());
  EXPECT_NE(ext->spec.find("\"strain\":4.0"), std::string::npos) << ext->spec;
  EXPECT_NE(ext->spec.find("\"stress\":1"), std::string::npos) << ext->spec;
  EXPECT_NE(ext->spec_hash, q.spec_hash);

  // failed keeps its error and is final.
  auto c2 = store_->claim_next("w3");
  ASSERT_TRUE(c2.ok() && c2->has_value());
  EXPECT_EQ((*c2)->attempts, 2);
  auto failed = store_->fail(q.id, "w3", "factorisation failed at strain 3.1");
  LFDEM_ASSERT_OK(failed);
  EXPECT_EQ(failed->error, "factorisation failed at strain 3.1");
  EXPECT_EQ(store_->resume(q.id).status().code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->cancel(q.id).status().code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->cancel("j-000077").status().code(), ErrorCode::kNotFound);
}

TEST_F(JobStoreTest, PauseOfRunningJobAndRelease) {
  Job a = make("a");
  Job b = make("b");
  ASSERT_TRUE(store_->claim_next("w1")->has_value());
  ASSERT_TRUE(store_->claim_next("w2")->has_value());
  auto paused = store_->pause(a.id);
  LFDEM_ASSERT_OK(paused);
  EXPECT_EQ(paused->owner, "w1");  // w1 runs on to the pause's checkpoint, then lets go
  auto released = store_->release(b.id, "w2");
  LFDEM_ASSERT_OK(released);
  EXPECT_EQ(released->state, JobState::kQueued);
  EXPECT_FALSE(released->owner.has_value());
  EXPECT_EQ(store_->release(b.id, "w2").status().code(), ErrorCode::kConflict);
}

// A job paused while running and resumed at once is held by its worker until that worker lets
// go: no claim takes it meanwhile (two workers ran it at once), the next claim after does.
TEST_F(JobStoreTest, ClaimWaitsForTheWorkerOfAPausedJobToLetGo) {
  Job a = make("a");
  ASSERT_TRUE(store_->claim_next("w1")->has_value());
  LFDEM_ASSERT_OK(store_->pause(a.id));
  auto resumed = store_->resume(a.id);
  LFDEM_ASSERT_OK(resumed);
  EXPECT_EQ(resumed->state, JobState::kQueued);
  EXPECT_EQ(resumed->owner, "w1");
  auto none = store_->claim_next("w2");
  LFDEM_ASSERT_OK(none);
  EXPECT_FALSE(none->has_value()) << "claimed while w1 still holds it";
  // w1's late progress is refused (the job is not running under it), its checkpoint is kept.
  EXPECT_EQ(store_->update_progress(a.id, "w1", Progress{}).code(), ErrorCode::kConflict);
  CheckpointRecord r{a.id, 0.5, "ckpt-pause.h5", "", 1, "fnv1a64:0000000000000000"};
  LFDEM_ASSERT_OK(store_->record_checkpoint(r));
  LFDEM_ASSERT_OK(store_->let_go(a.id, "w2"));  // not w2's: nothing changes
  EXPECT_EQ(store_->get(a.id)->owner, "w1");
  LFDEM_ASSERT_OK(store_->let_go(a.id, "w1"));
  EXPECT_FALSE(store_->get(a.id)->owner.has_value());
  auto next = store_->claim_next("w2");
  ASSERT_TRUE(next.ok() && next->has_value());
  EXPECT_EQ((*next)->owner, "w2");
  EXPECT_EQ((*next)->progress.strain, 0.5);  // from the pause's checkpoint
  // let_go never takes a running job from its worker: its end is the worker's action.
  LFDEM_ASSERT_OK(store_->let_go(a.id, "w2"));
  EXPECT_EQ(store_->get(a.id)->state, JobState::kRunning);
  EXPECT_EQ(store_->get(a.id)->owner, "w2");
  // A cancel keeps the hold too; the worker's release after it is refused, its let_go clears.
  auto cancelled = store_->cancel(a.id);
  LFDEM_ASSERT_OK(cancelled);
  EXPECT_EQ(cancelled->owner, "w2");
  EXPECT_EQ(store_->release(a.id, "w2").status().code(), ErrorCode::kConflict);
  LFDEM_ASSERT_OK(store_->let_go(a.id, "w2"));
  EXPECT_FALSE(store_->get(a.id)->owner.has_value());
}

// A daemon killed while a worker held a paused job: the next start clears the hold (that
// worker is gone) and the job is claimed once resumed; a hold by the kept owner stays.
TEST_F(JobStoreTest, RequeueOrphansClearsTheHoldsOfADeadProcess) {
  Job a = make("a");
  Job b = make("b");
  ASSERT_TRUE(store_->claim_next("w0-pid1")->has_value());
  ASSERT_TRUE(store_->claim_next("slurm", "slurm")->has_value());
  LFDEM_ASSERT_OK(store_->pause(a.id));
  LFDEM_ASSERT_OK(store_->pause(b.id));
  auto ids = store_->requeue_orphans("slurm");
  LFDEM_ASSERT_OK(ids);
  EXPECT_TRUE(ids->empty());  // nothing was running
  EXPECT_FALSE(store_->get(a.id)->owner.has_value());
  EXPECT_EQ(store_->get(b.id)->owner, "slurm");
  EXPECT_EQ(store_->get(a.id)->state, JobState::kPaused);
  LFDEM_ASSERT_OK(store_->resume(a.id));
  LFDEM_ASSERT_OK(store_->resume(b.id));
  auto next = store_->claim_next("w0-pid2");
  ASSERT_TRUE(next.ok() && next->has_value());
  EXPECT_EQ((*next)->id, a.id);
  EXPECT_FALSE(store_->claim_next("w1-pid2")->has_value());  // b is still slurm's
}

TEST_F(JobStoreTest, CheckpointsAreListedByStrainAndResetClaimStrain) {
  Job j = make("c");
  ASSERT_TRUE(store_->claim_next("w1")->has_value());
  for (double s : {2.0, 1.0}) {
    CheckpointRecord r;
    r.job_id = j.id;
    r.strain = s;
    r.file = "ckpt-" + std::to_string(s) + ".h5";
    r.bytes = 100;
    r.checksum = "fnv1a64:0000000000000000";
    LFDEM_ASSERT_OK(store_->record_checkpoint(r));
  }
  auto cps = store_->list_checkpoints(j.id);
  LFDEM_ASSERT_OK(cps);
  ASSERT_EQ(cps->size(), 2u);
  EXPECT_EQ((*cps)[0].strain, 1.0);
  EXPECT_EQ((*cps)[1].strain, 2.0);
  EXPECT_FALSE((*cps)[0].committed_at.empty());
  Progress p;
  p.strain = 2.7;
  LFDEM_ASSERT_OK(store_->update_progress(j.id, "w1", p));
  LFDEM_ASSERT_OK(store_->requeue_orphans());
  auto again = store_->claim_next("w2");
  ASSERT_TRUE(again.ok() && again->has_value());
  EXPECT_EQ((*again)->progress.strain, 2.0);  // restarts at its newest checkpoint
  EXPECT_EQ((*again)->checkpoints.size(), 2u);
  LFDEM_ASSERT_OK(store_->cancel(j.id));
  CheckpointRecord late{j.id, 3.0, "ckpt-late.h5", "", 1, "fnv1a64:0"};
  EXPECT_EQ(store_->record_checkpoint(late).code(), ErrorCode::kConflict);
  late.job_id = "j-000404";
  EXPECT_EQ(store_->record_checkpoint(late).code(), ErrorCode::kNotFound);
}

TEST_F(JobStoreTest, RequeueOrphansSurvivesReopen) {
  Job a = make("a");
  Job b = make("b");
  ASSERT_TRUE(store_->claim_next("old-process:1")->has_value());
  ASSERT_TRUE(store_->pause(b.id).ok());
  store_.reset();  // the process "dies"; the database file stays
  auto reopened = JobStore::open(database_path(dir_.path()), env_);
  LFDEM_ASSERT_OK(reopened);
  auto ids = (*reopened)->requeue_orphans();
  LFDEM_ASSERT_OK(ids);
  EXPECT_EQ(*ids, std::vector<std::string>{a.id});
  auto got = (*reopened)->get(a.id);
  EXPECT_EQ(got->state, JobState::kQueued);
  EXPECT_FALSE(got->owner.has_value());
  EXPECT_EQ(got->attempts, 1);
  EXPECT_EQ((*reopened)->get(b.id)->state, JobState::kPaused);
  auto counts = (*reopened)->count_by_state();
  LFDEM_ASSERT_OK(counts);
  EXPECT_EQ(counts->size(), 6u);
  EXPECT_EQ(counts->at(JobState::kQueued), 1);
  EXPECT_EQ(counts->at(JobState::kPaused), 1);
  EXPECT_EQ(counts->at(JobState::kRunning), 0);
}

TEST_F(JobStoreTest, TimestampsComeFromTheEnvClock) {
  env_->set_now(std::chrono::system_clock::time_point(std::chrono::milliseconds(1700000000123)));
  Job j = make("t");
  EXPECT_EQ(j.created_at, "2023-11-14T22:13:20.123Z");
  EXPECT_EQ(j.updated_at, j.created_at);
}

TEST_F(JobStoreTest, AJobsErrorShowsPathsRelativeToTheDataDirectory) {
  // A worker's reason names the files it failed on with the paths it used; the
  // job's error, which every client reads, shows them below the data directory.
  Job j = make("paths");
  auto c = store_->claim_next("w1");
  ASSERT_TRUE(c.ok() && c->has_value());
  const std::string abs = std::filesystem::absolute(dir_.path()).string();
  auto failed = store_->fail(j.id, "w1",
                             "write " + job_dir(abs, j.id) + "/results.log: Input/output error");
  ASSERT_TRUE(failed.ok()) << failed.status().to_string();
  ASSERT_TRUE(failed->error.has_value());
  EXPECT_EQ(*failed->error, "write jobs/" + j.id + "/results.log: Input/output error");
  auto again = store_->get(j.id);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->error, failed->error);
  // The store's own refusals too: a job directory in the way of the next id.
  std::filesystem::create_directories(job_dir(dir_.path(), "j-000002"));
  NewJob nj;
  nj.name = "blocked";
  nj.spec = R"({"strain": 1, "control": {"stress": 2}})";
  nj.target_strain = 1;
  auto blocked = store_->create(nj);
  ASSERT_FALSE(blocked.ok());
  EXPECT_EQ(blocked.status().message().find(abs), std::string::npos)
      << blocked.status().message();
  EXPECT_NE(blocked.status().message().find("jobs/j-000002"), std::string::npos)
      << blocked.status().message();
}

}  // namespace
}  // namespace lfdem::store
