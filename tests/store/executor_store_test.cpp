// Schema version 3 (issue 8): the executor and Slurm job id of a claim, the release that keeps
// an sbatch error, the orphan requeue that leaves the Slurm executor's claims to it, and the
// in-place migration of a version-2 database. Also the worker's files (worker_files.hpp).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/worker_files.hpp"
#include "lfdem/store/checksum.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

bool exec_sql(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) return false;
  const bool ok = sqlite3_exec(db, sql, nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(db);
  return ok;
}

NewJob a_job() {
  NewJob j;
  j.name = "n";
  j.spec = R"({"strain":1})";
  j.target_strain = 1;
  return j;
}

TEST(ExecutorStore, ClaimRecordsTheExecutorAndTheSlurmJobIdClearsTheError) {
  testing::TempDir dir;
  auto st = JobStore::open(database_path(dir.path()), make_posix_env());
  ASSERT_TRUE(st.ok()) << st.status().to_string();
  JobStore& s = **st;
  ASSERT_TRUE(s.create(a_job()).ok());
  auto c = s.claim_next("slurm", "slurm");
  ASSERT_TRUE(c.ok() && c->has_value());
  EXPECT_EQ((*c)->executor, "slurm");
  EXPECT_FALSE((*c)->slurm_job_id.has_value());
  auto r = s.release_with_error("j-000001", "slurm", "sbatch failed: invalid partition");
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->state, JobState::kQueued);
  EXPECT_EQ(r->error, "sbatch failed: invalid partition");
  c = s.claim_next("slurm", "slurm");
  ASSERT_TRUE(c.ok() && c->has_value());
  EXPECT_EQ((*c)->attempts, 2);
  EXPECT_EQ((*c)->error, "sbatch failed: invalid partition");  // kept until sbatch succeeds
  EXPECT_EQ(s.set_slurm_job_id("j-000001", "other", "77").code(), ErrorCode::kConflict);
  ASSERT_TRUE(s.set_slurm_job_id("j-000001", "slurm", "77").ok());
  auto j = s.get("j-000001");
  EXPECT_EQ(j->slurm_job_id, "77");
  EXPECT_FALSE(j->error.has_value());
  // A local claim later records "local" and no Slurm job id.
  ASSERT_TRUE(s.release("j-000001", "slurm").ok());
  c = s.claim_next("w0");
  EXPECT_EQ((*c)->executor, "local");
  EXPECT_FALSE((*c)->slurm_job_id.has_value());
}

TEST(ExecutorStore, RequeueOrphansLeavesTheKeptOwnersClaims) {
  testing::TempDir dir;
  auto st = JobStore::open(database_path(dir.path()), make_posix_env());
  ASSERT_TRUE(st.ok());
  JobStore& s = **st;
  ASSERT_TRUE(s.create(a_job()).ok());
  ASSERT_TRUE(s.create(a_job()).ok());
  ASSERT_TRUE(s.claim_next("slurm", "slurm").ok());
  ASSERT_TRUE(s.claim_next("w0-pid1").ok());
  auto ids = s.requeue_orphans("slurm");
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(ids.value(), std::vector<std::string>{"j-000002"});
  EXPECT_EQ(s.get("j-000001")->state, JobState::kRunning);
  EXPECT_EQ(s.get("j-000002")->state, JobState::kQueued);
  ids = s.requeue_orphans();
  EXPECT_EQ(ids.value(), std::vector<std::string>{"j-000001"});
}

TEST(ExecutorStore, AVersion2DatabaseIsMigratedToVersion3) {
  testing::TempDir dir;
  const std::string path = database_path(dir.path());
  {
    auto st = JobStore::open(path, make_posix_env());
    ASSERT_TRUE(st.ok());
    ASSERT_TRUE((*st)->create(a_job()).ok());
  }
  // Back to what a version-2 build wrote: no executor columns, no chains, version 2.
  ASSERT_TRUE(exec_sql(path,
                       "DROP TABLE study_decisions; DROP TABLE studies; "
                       "DROP TABLE sweep_links; DROP TABLE sweep_chains; "
                       "ALTER TABLE jobs DROP COLUMN executor; "
                       "ALTER TABLE jobs DROP COLUMN slurm_job_id; "
                       "UPDATE schema_version SET version = 2;"));
  auto st = JobStore::open(path, make_posix_env());
  ASSERT_TRUE(st.ok()) << st.status().to_string();
  auto j = (*st)->get("j-000001");
  ASSERT_TRUE(j.ok());
  EXPECT_EQ(j->name, "n");
  EXPECT_FALSE(j->executor.has_value());
  EXPECT_FALSE(j->slurm_job_id.has_value());
  auto c = (*st)->claim_next("slurm", "slurm");
  ASSERT_TRUE(c.ok() && c->has_value());
  EXPECT_EQ((*c)->executor, "slurm");
}

TEST(WorkerFiles, StatusRoundTripsAndAMalformedOneNamesTheField) {
  testing::TempDir dir;
  auto env = make_posix_env();
  EXPECT_EQ(read_worker_status(*env, dir.path()).status().code(), ErrorCode::kNotFound);
  WorkerStatus w;
  w.state = "checkpointed";
  w.reason = "stopped by SIGUSR1";
  w.strain = 0.25;
  w.eta_r = 12.5;
  w.rows = 26;
  w.slurm_job_id = "9";
  ASSERT_TRUE(write_worker_status(*env, dir.path(), w).ok());
  auto r = read_worker_status(*env, dir.path());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->state, "checkpointed");
  EXPECT_EQ(r->strain, 0.25);
  EXPECT_EQ(r->eta_r, 12.5);
  EXPECT_EQ(r->rows, 26u);
  EXPECT_EQ(r->slurm_job_id, "9");
  EXPECT_FALSE(r->updated_at.empty());
  ASSERT_TRUE(env->write_file(join_path(dir.path(), kStatusFileName),
                              R"({"state":"running","reason":"","strain":"x"})")
                  .ok());
  r = read_worker_status(*env, dir.path());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kCorruption);
  EXPECT_NE(r.status().message().find("strain"), std::string::npos) << r.status().to_string();
}

// status.json and spec.json are written on a compute node: a FIFO, a device or a huge file in
// their place must give an error at once, not block the daemon's poll or fill its memory.
TEST(WorkerFiles, StatusAndSpecAreReadOnlyAsBoundedRegularFiles) {
  testing::TempDir dir;
  auto env = make_posix_env();
  const std::string status = join_path(dir.path(), kStatusFileName);
  ASSERT_EQ(::mkfifo(status.c_str(), 0600), 0);
  auto r = read_worker_status(*env, dir.path());  // would block in open() without O_NONBLOCK
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not a regular file"), std::string::npos)
      << r.status().to_string();
  ASSERT_EQ(std::remove(status.c_str()), 0);
  std::filesystem::create_symlink("/dev/zero", status);
  r = read_worker_status(*env, dir.path());  // would read without end
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not a regular file"), std::string::npos)
      << r.status().to_string();
  ASSERT_EQ(std::remove(status.c_str()), 0);
  ASSERT_TRUE(env->write_file(status, "{\"state\":\"running\",\"reason\":\"" +
                                          std::string(100000, 'x') + "\"}")
                  .ok());
  r = read_worker_status(*env, dir.path());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kCorruption);
  EXPECT_NE(r.status().message().find("more than the 65536"), std::string::npos)
      << r.status().to_string();
  const std::string spec = join_path(dir.path(), kSpecFileName);
  ASSERT_EQ(::mkfifo(spec.c_str(), 0600), 0);
  auto sp = read_job_spec(*env, dir.path());
  ASSERT_FALSE(sp.ok());
  EXPECT_NE(sp.status().message().find("not a regular file"), std::string::npos);
}

// Found by reading status.json's parsing for fuzz/worker_status (the target reports it as UB
// at once, fuzz/corpus/worker_status/*-out-of-range.json): nlohmann's get<int> on 1e99 or
// get<uint64_t> on -1e30 is an out-of-range float-to-integer conversion, and -1 wrapped to
// 2^64-1 rows. Each integer field must be an integer within its type's range.
TEST(WorkerFiles, OutOfRangeIntegerFieldsAreCorruptionNamingTheField) {
  const std::string good =
      R"({"checkpoint":"","eta_r":null,"host":"n1","pid":7,"reason":"","restart_count":0,)"
      R"("rows":3,"slurm_job_id":"","state":"running","steps_per_second":1.0,"strain":0.1,)"
      R"("target_strain":1.0,"updated_at":"2026-12-14T08:00:00Z","wall_seconds":1.0})";
  ASSERT_TRUE(parse_worker_status(good, "status.json").ok());
  const std::pair<std::string, std::string> cases[] = {
      {"\"restart_count\":0", "\"restart_count\":1e99"},
      {"\"restart_count\":0", "\"restart_count\":4294967296"},
      {"\"rows\":3", "\"rows\":-1e30"},
      {"\"rows\":3", "\"rows\":-1"},
      {"\"rows\":3", "\"rows\":2.5"},
      {"\"pid\":7", "\"pid\":1e300"},
  };
  for (const auto& [from, to] : cases) {
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    auto r = parse_worker_status(text, "status.json");
    ASSERT_FALSE(r.ok()) << to;
    EXPECT_EQ(r.status().code(), ErrorCode::kCorruption) << to;
    const std::string field = from.substr(1, from.find('"', 1) - 1);
    EXPECT_NE(r.status().message().find("status.json: " + field + ": must be an integer"),
              std::string::npos)
        << r.status().to_string();
  }
}

TEST(WorkerFiles, ScanFindsCommittedCheckpointsOnlyWithTheirChecksums) {
  testing::TempDir dir;
  auto env = make_posix_env();
  ASSERT_TRUE(env->write_file(join_path(dir.path(), "ckpt-00000.2000.h5"), "bbb").ok());
  ASSERT_TRUE(env->write_file(join_path(dir.path(), "ckpt-00000.1000.h5"), "aa").ok());
  ASSERT_TRUE(env->write_file(join_path(dir.path(), "ckpt-00000.3000.h5.tmp"), "c").ok());
  ASSERT_TRUE(env->write_file(join_path(dir.path(), "results.log"), "d").ok());
  auto found = scan_checkpoints(*env, dir.path(), "j-000009");
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->size(), 2u);
  EXPECT_EQ((*found)[0].file, "ckpt-00000.1000.h5");
  EXPECT_EQ((*found)[0].strain, 0.1);
  EXPECT_EQ((*found)[0].bytes, 2u);
  EXPECT_EQ((*found)[0].checksum, fnv1a64_hex("aa"));
  EXPECT_EQ((*found)[1].job_id, "j-000009");
}

}  // namespace
}  // namespace lfdem::store
