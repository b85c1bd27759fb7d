// The database is not trusted blindly at start (issue 9, item 7): a truncated or damaged
// jobs.db is refused with a message, and a job directory is never reused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

NewJob job_named(const std::string& name) {
  NewJob nj;
  nj.name = name;
  nj.spec = R"({"strain": 2, "name": ")" + name + R"("})";
  nj.target_strain = 2.0;
  return nj;
}

// A store with `n` jobs, each with its directory and a file in it (as a worker leaves them).
void fill(const std::string& data_dir, int n) {
  auto env = make_posix_env();
  auto st = JobStore::open(database_path(data_dir), env);
  ASSERT_TRUE(st.ok()) << st.status().to_string();
  for (int i = 0; i < n; ++i) {
    auto made = (*st)->create(job_named("job-" + std::to_string(i) + std::string(100, 'x')));
    ASSERT_TRUE(made.ok()) << made.status().to_string();
    const std::string dir = job_dir(data_dir, made->job.id);
    ASSERT_TRUE(env->create_dirs(dir).ok());
    ASSERT_TRUE(env->write_file(join_path(dir, "results.log"), "rows of " + made->job.id).ok());
  }
}

TEST(StartCheck, ZeroByteDatabaseBesideJobDirectoriesIsRefused) {
  TempDir dir;
  fill(dir.path(), 3);
  std::filesystem::resize_file(database_path(dir.path()), 0);
  std::filesystem::remove(database_path(dir.path()) + "-wal");
  std::filesystem::remove(database_path(dir.path()) + "-shm");
  auto st = JobStore::open(database_path(dir.path()), make_posix_env());
  ASSERT_FALSE(st.ok()) << "an empty jobs.db beside 3 job directories started as an empty store";
  EXPECT_EQ(st.status().code(), ErrorCode::kCorruption);
  EXPECT_NE(st.status().message().find("refusing to serve"), std::string::npos)
      << st.status().message();
  EXPECT_NE(st.status().message().find("3 job directories"), std::string::npos)
      << st.status().message();
  // Refusing must not have destroyed anything: the old job's rows are still there.
  auto kept = make_posix_env()->read_file(join_path(job_dir(dir.path(), "j-000001"),
                                                    "results.log"));
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(*kept, "rows of j-000001");
}

TEST(StartCheck, EmptyDataDirectoryStillStarts) {
  TempDir dir;
  auto env = make_posix_env();
  ASSERT_TRUE(env->create_dirs(join_path(dir.path(), "jobs")).ok());
  auto st = JobStore::open(database_path(dir.path()), env);
  ASSERT_TRUE(st.ok()) << st.status().to_string();
}

TEST(StartCheck, FlippedBytesAreRefused) {
  TempDir dir;
  fill(dir.path(), 200);
  const std::string db = database_path(dir.path());
  const auto size = std::filesystem::file_size(db);
  ASSERT_GT(size, 16384u);
  std::mt19937_64 rng(9);
  {
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    // 200 bytes flipped past the 100-byte header, across the used pages.
    std::uniform_int_distribution<std::uint64_t> at(100, size - 1);
    for (int i = 0; i < 200; ++i) {
      const auto pos = at(rng);
      f.seekg(static_cast<std::streamoff>(pos));
      char c = 0;
      f.read(&c, 1);
      c = static_cast<char>(~c);
      f.seekp(static_cast<std::streamoff>(pos));
      f.write(&c, 1);
    }
  }
  auto st = JobStore::open(db, make_posix_env());
  ASSERT_FALSE(st.ok()) << "a jobs.db with 200 flipped bytes started ok";
  EXPECT_EQ(st.status().code(), ErrorCode::kCorruption);
  EXPECT_NE(st.status().message().find("refusing to serve"), std::string::npos)
      << st.status().message();
}

TEST(StartCheck, HealthyDatabaseReopensWithItsJobs) {
  TempDir dir;
  fill(dir.path(), 5);
  auto st = JobStore::open(database_path(dir.path()), make_posix_env());
  ASSERT_TRUE(st.ok()) << st.status().to_string();
  auto six = (*st)->create(job_named("sixth"));
  ASSERT_TRUE(six.ok()) << six.status().to_string();
  EXPECT_EQ(six->job.id, "j-000006");
}

TEST(StartCheck, CreationRefusesAnExistingJobDirectory) {
  TempDir dir;
  auto env = make_posix_env();
  auto st = JobStore::open(database_path(dir.path()), env);
  ASSERT_TRUE(st.ok()) << st.status().to_string();
  // A directory an earlier store left for the id the next job would get.
  const std::string stale = job_dir(dir.path(), "j-000001");
  ASSERT_TRUE(env->create_dirs(stale).ok());
  ASSERT_TRUE(env->write_file(join_path(stale, "ckpt-00001.0000.h5"), "old job").ok());
  auto made = (*st)->create(job_named("new"));
  ASSERT_FALSE(made.ok()) << "job got " << made->job.id << " and inherited " << stale;
  EXPECT_EQ(made.status().code(), ErrorCode::kConflict);
  EXPECT_NE(made.status().message().find("refusing to reuse"), std::string::npos);
  // Nothing was stored, and the old files are untouched.
  auto page = (*st)->list({});
  ASSERT_TRUE(page.ok());
  EXPECT_TRUE(page->jobs.empty());
  EXPECT_EQ(*env->read_file(join_path(stale, "ckpt-00001.0000.h5")), "old job");
}

}  // namespace
}  // namespace lfdem::store
