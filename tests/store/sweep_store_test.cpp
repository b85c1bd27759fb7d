// Sweeps in the JobStore against a real SQLite file: the in-place migration of a version-1
// database, one-transaction creation (nothing stored when a point fails), reuse of jobs by spec
// hash, idempotency keys, adding points, and the retry of a failed job.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

// The version-1 schema exactly as the code before sweeps created it: a frozen copy, so this
// test keeps describing the databases that exist in the field whatever the current code does.
const char* const kFrozenV1 = R"sql(
CREATE TABLE schema_version (version INTEGER NOT NULL);
CREATE TABLE jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE, name TEXT NOT NULL DEFAULT '',
  priority INTEGER NOT NULL DEFAULT 0,
  state TEXT NOT NULL CHECK (state IN
      ('queued','running','paused','completed','failed','cancelled')),
  spec TEXT NOT NULL, spec_hash TEXT NOT NULL, idempotency_key TEXT UNIQUE,
  strain REAL NOT NULL DEFAULT 0, target_strain REAL NOT NULL DEFAULT 0, eta_r REAL,
  wall_seconds REAL NOT NULL DEFAULT 0, steps_per_second REAL NOT NULL DEFAULT 0,
  created_at TEXT NOT NULL, started_at TEXT, updated_at TEXT NOT NULL, finished_at TEXT,
  attempts INTEGER NOT NULL DEFAULT 0, error TEXT, owner TEXT);
CREATE INDEX jobs_by_queue ON jobs (state, priority DESC, seq);
CREATE TABLE checkpoints (
  job_id TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE, strain REAL NOT NULL,
  file TEXT NOT NULL, committed_at TEXT NOT NULL, bytes INTEGER NOT NULL,
  checksum TEXT NOT NULL, PRIMARY KEY (job_id, file));
CREATE INDEX checkpoints_by_strain ON checkpoints (job_id, strain);
INSERT INTO schema_version (version) VALUES (1);
INSERT INTO jobs (id, name, priority, state, spec, spec_hash, strain, target_strain, eta_r,
  wall_seconds, created_at, updated_at, finished_at, attempts)
  VALUES ('j-000001', 'old run', 4, 'completed', '{"strain":2}', 'fnv1a64:00000000000000aa',
  2.0, 2.0, 31.5, 12.0, '2026-01-01T00:00:00.000Z', '2026-01-01T00:01:00.000Z',
  '2026-01-01T00:01:00.000Z', 1);
UPDATE jobs SET id = printf('j-%06d', seq);
INSERT INTO checkpoints VALUES ('j-000001', 2.0, 'ckpt-00002.0000.h5',
  '2026-01-01T00:01:00.000Z', 1234, 'fnv1a64:00000000000000bb');
)sql";

int raw_schema_version(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) return -1;
  sqlite3_stmt* st = nullptr;
  int v = -1;
  if (sqlite3_prepare_v2(db, "SELECT version FROM schema_version", -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW)
    v = sqlite3_column_int(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return v;
}

bool raw_exec(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  bool ok = sqlite3_open(path.c_str(), &db) == SQLITE_OK &&
            sqlite3_exec(db, sql, nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(db);
  return ok;
}

std::string spec_with(double stress) {
  return R"({"control":{"stress":)" + std::to_string(stress) + R"(},"strain":1})";
}

NewSweepPoint point(double stress, int replica = 0) {
  NewSweepPoint p;
  p.values = R"({"control.stress":)" + std::to_string(stress) + "}";
  p.replica = replica;
  p.job_spec = spec_with(stress);
  p.target_strain = 1;
  p.job_name = "sweep point";
  return p;
}

class SweepStoreTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(open()); }
  bool open() {
    store_.reset();
    auto s = JobStore::open(database_path(dir_.path()), make_posix_env());
    if (!s.ok()) return false;
    store_ = std::move(*s);
    return true;
  }
  NewSweep sweep_of(std::vector<NewSweepPoint> points) {
    NewSweep ns;
    ns.name = "flow curve";
    ns.base = spec_with(1);
    ns.axes = R"([["control.stress",[1,2]]])";
    ns.body_hash = "fnv1a64:0000000000000001";
    ns.points = std::move(points);
    return ns;
  }
  // Claims the queued job and moves it to completed (or failed with `error`).
  void finish_next(bool fail = false) {
    auto c = store_->claim_next("w");
    ASSERT_TRUE(c.ok() && c->has_value());
    Progress final;
    final.strain = (*c)->progress.target_strain;
    if (!fail)
      LFDEM_ASSERT_OK(store_->record_checkpoint(
          {(*c)->id, final.strain, "ckpt-final.h5", "", 10, "fnv1a64:0000000000000000"}));
    auto done = fail ? store_->fail((*c)->id, "w", "time step collapsed")
                     : store_->complete((*c)->id, "w", final);
    LFDEM_ASSERT_OK(done);
  }
  std::size_t job_count() {
    auto page = store_->list({});
    return page.ok() ? page->jobs.size() : 999;
  }
  TempDir dir_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(SweepStoreTest, AVersion1DatabaseIsMigratedInPlaceWithItsJobsIntact) {
  TempDir old;
  const std::string path = database_path(old.path());
  std::filesystem::create_directories(old.path());
  ASSERT_TRUE(raw_exec(path, kFrozenV1));
  ASSERT_EQ(raw_schema_version(path), 1);

  auto opened = JobStore::open(path, make_posix_env());
  LFDEM_ASSERT_OK(opened);
  std::unique_ptr<JobStore> st = std::move(*opened);
  auto job = st->get("j-000001");
  LFDEM_ASSERT_OK(job);
  EXPECT_EQ(job->name, "old run");
  EXPECT_EQ(job->priority, 4);
  EXPECT_EQ(job->state, JobState::kCompleted);
  EXPECT_EQ(job->spec, R"({"strain":2})");
  EXPECT_EQ(job->progress.eta_r, 31.5);
  EXPECT_EQ(job->progress.wall_seconds, 12.0);
  ASSERT_EQ(job->checkpoints.size(), 1u);
  EXPECT_EQ(job->checkpoints[0].file, "ckpt-00002.0000.h5");
  EXPECT_EQ(job->checkpoints[0].bytes, 1234u);

  // The new tables work on the migrated file, and new jobs continue the old numbering.
  NewSweep ns = sweep_of({point(1)});
  auto made = st->create_sweep(ns);
  LFDEM_ASSERT_OK(made);
  EXPECT_EQ(made->sweep.id, "s-000001");
  EXPECT_EQ(made->sweep.points.at(0).job_id, "j-000002");
  st.reset();
  EXPECT_EQ(raw_schema_version(path), JobStore::kSchemaVersion);
  auto again = JobStore::open(path, make_posix_env());  // opening at v2 again is a no-op
  LFDEM_ASSERT_OK(again);
  EXPECT_EQ((*again)->list_sweeps()->size(), 1u);
}

TEST_F(SweepStoreTest, AnUnknownNewerSchemaVersionIsRefused) {
  store_.reset();
  ASSERT_TRUE(raw_exec(database_path(dir_.path()), "UPDATE schema_version SET version = 99"));
  auto s = JobStore::open(database_path(dir_.path()), make_posix_env());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), ErrorCode::kConflict);
  EXPECT_NE(s.status().message().find("99"), std::string::npos) << s.status().to_string();
}

TEST_F(SweepStoreTest, CreationIsOneTransactionNothingStoredWhenAPointFails) {
  NewSweepPoint bad = point(3);
  bad.job_spec = "not json";  // the third point fails after two jobs were inserted
  auto r = store_->create_sweep(sweep_of({point(1), point(2), bad}));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(job_count(), 0u);
  EXPECT_TRUE(store_->list_sweeps()->empty());

  auto good = store_->create_sweep(sweep_of({point(1), point(2)}));
  LFDEM_ASSERT_OK(good);
  ASSERT_EQ(good->sweep.points.size(), 2u);
  EXPECT_EQ(good->jobs_created, 2);
  EXPECT_EQ(good->sweep.points[0].index, 0);
  EXPECT_EQ(good->sweep.points[1].index, 1);
  EXPECT_FALSE(good->sweep.points[0].reused);
  EXPECT_NE(good->sweep.points[0].job_id, good->sweep.points[1].job_id);
  EXPECT_EQ(job_count(), 2u);
  EXPECT_EQ(store_->get(good->sweep.points[1].job_id)->spec, spec_with(2));
}

TEST_F(SweepStoreTest, PointsReuseCompletedAndActiveJobsOfTheSameSpecHashButNotFailedOnes) {
  NewJob nj;
  nj.spec = spec_with(1);
  nj.target_strain = 1;
  auto first = store_->create(nj);
  LFDEM_ASSERT_OK(first);
  finish_next();  // completed
  nj.spec = spec_with(2);
  auto failed = store_->create(nj);
  LFDEM_ASSERT_OK(failed);
  finish_next(/*fail=*/true);
  nj.spec = spec_with(4);
  auto queued = store_->create(nj);
  LFDEM_ASSERT_OK(queued);

  auto found = store_->find_job_by_spec_hash(first->job.spec_hash);
  LFDEM_ASSERT_OK(found);
  ASSERT_TRUE(found->has_value());
  EXPECT_EQ((*found)->id, first->job.id);
  EXPECT_FALSE(store_->find_job_by_spec_hash(failed->job.spec_hash)->has_value());

  // Two points with one spec inside the sweep share the job the first of them created.
  auto r = store_->create_sweep(sweep_of({point(1), point(2), point(4), point(8), point(8, 1)}));
  LFDEM_ASSERT_OK(r);
  const auto& p = r->sweep.points;
  ASSERT_EQ(p.size(), 5u);
  EXPECT_TRUE(p[0].reused);
  EXPECT_EQ(p[0].job_id, first->job.id);
  EXPECT_FALSE(p[1].reused);  // the failed job is not reused
  EXPECT_NE(p[1].job_id, failed->job.id);
  EXPECT_TRUE(p[2].reused);   // queued: runs once for both
  EXPECT_EQ(p[2].job_id, queued->job.id);
  EXPECT_FALSE(p[3].reused);
  EXPECT_TRUE(p[4].reused);
  EXPECT_EQ(p[4].job_id, p[3].job_id);
  EXPECT_EQ(r->jobs_created, 2);
  EXPECT_EQ(job_count(), 5u);
}

TEST_F(SweepStoreTest, IdempotencyKeyReturnsTheFirstSweepOrConflicts) {
  NewSweep ns = sweep_of({point(1)});
  ns.idempotency_key = "k1";
  auto a = store_->create_sweep(ns);
  LFDEM_ASSERT_OK(a);
  EXPECT_TRUE(a->created);
  auto b = store_->create_sweep(ns);
  LFDEM_ASSERT_OK(b);
  EXPECT_FALSE(b->created);
  EXPECT_EQ(b->sweep.id, a->sweep.id);
  EXPECT_EQ(job_count(), 1u);
  ns.body_hash = "fnv1a64:0000000000000002";
  auto c = store_->create_sweep(ns);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->list_sweeps()->size(), 1u);
}

TEST_F(SweepStoreTest, AddingPointsCreatesOnlyTheNewOnesWithTheNextIndices) {
  auto a = store_->create_sweep(sweep_of({point(1), point(2)}));
  LFDEM_ASSERT_OK(a);
  std::vector<int> added;
  const std::string axes = R"([["control.stress",[1,2,3]]])";
  auto b = store_->add_sweep_points(a->sweep.id, axes, {point(1), point(2), point(3)}, &added);
  LFDEM_ASSERT_OK(b);
  EXPECT_EQ(added, std::vector<int>{2});
  ASSERT_EQ(b->points.size(), 3u);
  EXPECT_EQ(b->points[0].job_id, a->sweep.points[0].job_id);
  EXPECT_EQ(b->points[2].values, point(3).values);
  EXPECT_EQ(b->axes, axes);
  EXPECT_EQ(job_count(), 3u);
  EXPECT_EQ(store_->add_sweep_points("s-000099", axes, {}).status().code(), ErrorCode::kNotFound);

  LFDEM_ASSERT_OK(store_->set_point_error(a->sweep.id, 1, std::string("cannot read")));
  EXPECT_EQ(store_->get_sweep(a->sweep.id)->points[1].error, "cannot read");
  EXPECT_EQ(store_->set_point_error(a->sweep.id, 7, std::nullopt).code(), ErrorCode::kNotFound);
}

TEST_F(SweepStoreTest, RetryTakesOnlyAFailedJobBackToQueuedAndClearsItsError) {
  NewJob nj;
  nj.spec = spec_with(1);
  auto j = store_->create(nj);
  LFDEM_ASSERT_OK(j);
  EXPECT_EQ(store_->retry(j->job.id).status().code(), ErrorCode::kConflict);  // queued
  finish_next(/*fail=*/true);
  auto failed = store_->get(j->job.id);
  ASSERT_TRUE(failed->error.has_value());
  auto r = store_->retry(j->job.id);
  LFDEM_ASSERT_OK(r);
  EXPECT_EQ(r->state, JobState::kQueued);
  EXPECT_FALSE(r->error.has_value());
  EXPECT_FALSE(r->finished_at.has_value());
  EXPECT_EQ(r->attempts, 1);
  auto again = store_->claim_next("w");
  ASSERT_TRUE(again.ok() && again->has_value());
  EXPECT_EQ((*again)->attempts, 2);
}

// A chain's links: the first point has its job, the second waits until submit_link (one
// transaction: job, point, state), a stopped link keeps its reason; the links survive reopening.
TEST_F(SweepStoreTest, ChainLinksWaitThenGetTheirJobOrStopAndSurviveReopening) {
  NewSweep ns = sweep_of({point(1)});
  ns.points[0].index = 0;
  ns.chain = SweepChain{"control.stress", "up"};
  for (int i = 0; i < 3; ++i) {
    ChainLink l;
    l.index = i;
    l.step = i;
    if (i > 0) l.after = i - 1;
    l.values = point(i + 1).values;
    l.job_spec = spec_with(i + 1);
    l.target_strain = 1;
    l.job_name = "link";
    l.state = i == 0 ? "submitted" : "waiting";
    ns.links.push_back(l);
  }
  auto made = store_->create_sweep(ns);
  LFDEM_ASSERT_OK(made);
  const std::string id = made->sweep.id;
  EXPECT_EQ(made->sweep.points.size(), 1u);
  ASSERT_EQ(made->sweep.links.size(), 3u);
  auto ready = store_->ready_links();
  LFDEM_ASSERT_OK(ready);
  ASSERT_EQ(ready->size(), 1u);  // link 2 waits on a waiting link
  EXPECT_EQ((*ready)[0].link.index, 1);
  EXPECT_EQ((*ready)[0].parent_job, made->sweep.points[0].job_id);
  auto job = store_->submit_link(id, 1, spec_with(2), 1);
  LFDEM_ASSERT_OK(job);
  EXPECT_EQ(store_->submit_link(id, 1, spec_with(2), 1).status().code(), ErrorCode::kConflict);
  LFDEM_ASSERT_OK(store_->stop_link(id, 2, "its predecessor failed"));
  ASSERT_TRUE(open());
  auto w = store_->get_sweep(id);
  LFDEM_ASSERT_OK(w);
  ASSERT_TRUE(w->chain.has_value());
  EXPECT_EQ(w->chain->order, "up");
  ASSERT_EQ(w->points.size(), 2u);
  EXPECT_EQ(w->points[1].index, 1);
  EXPECT_EQ(w->points[1].job_id, *job);
  EXPECT_EQ(w->links[1].state, "submitted");
  EXPECT_EQ(w->links[2].state, "stopped");
  EXPECT_EQ(w->links[2].reason, "its predecessor failed");
  EXPECT_EQ(store_->ready_links()->size(), 0u);
}

// A version-4 database (before chains) opens and is migrated: its sweeps have no chain.
TEST_F(SweepStoreTest, AVersion4DatabaseIsMigratedToChains) {
  auto made = store_->create_sweep(sweep_of({point(1)}));
  LFDEM_ASSERT_OK(made);
  store_.reset();
  const std::string path = database_path(dir_.path());
  ASSERT_TRUE(raw_exec(path, "DROP TABLE study_decisions; DROP TABLE studies; "
                             "DROP TABLE sweep_links; DROP TABLE sweep_chains; "
                             "UPDATE schema_version SET version = 4;"));
  ASSERT_TRUE(open());
  EXPECT_EQ(raw_schema_version(path), JobStore::kSchemaVersion);
  auto w = store_->get_sweep(made->sweep.id);
  LFDEM_ASSERT_OK(w);
  EXPECT_FALSE(w->chain.has_value());
  EXPECT_EQ(w->points.size(), 1u);
}

}  // namespace
}  // namespace lfdem::store
