// jobs.db and its -wal and -shm files are readable by their owner only,
// whatever the umask (they were 0644 under umask 022); a cursor too long for a
// number is a bad cursor, not a throw.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

mode_t mode_of(const std::string &path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return 07777;
  return st.st_mode & 07777;
}

TEST(DatabaseMode, JobsDbAndItsWalAndShmAre0600UnderAnyUmask) {
  testing::TempDir dir;
  const mode_t old = ::umask(022);
  const std::string path = database_path(dir.path());
  {
    auto st = JobStore::open(path, make_posix_env());
    ::umask(old);
    LFDEM_ASSERT_OK(st);
    NewJob nj;
    nj.spec = R"({"strain":1})";
    LFDEM_ASSERT_OK(
        (*st)->create(nj)); // a write: the -wal and -shm files exist now
    EXPECT_EQ(mode_of(path), 0600u);
    EXPECT_EQ(mode_of(path + "-wal"), 0600u);
    EXPECT_EQ(mode_of(path + "-shm"), 0600u);
    auto page = (*st)->list({std::nullopt, 10, "c99999999999999999999"});
    EXPECT_FALSE(page.ok());
    EXPECT_EQ(page.status().code(), ErrorCode::kInvalidArgument);
  }
  // An existing database left world-readable by an older build is tightened on
  // open.
  ASSERT_EQ(::chmod(path.c_str(), 0644), 0);
  auto again = JobStore::open(path, make_posix_env());
  LFDEM_ASSERT_OK(again);
  EXPECT_EQ(mode_of(path), 0600u);
}

} // namespace
} // namespace lfdem::store
