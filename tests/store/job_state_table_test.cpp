// The job states are one table (job_states.def). The frozen schema CHECK must accept exactly
// its names, and the derived functions must agree with it.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <set>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

TEST(JobStateTable, NamesParseBackAndAreDistinct) {
  std::set<std::string> seen;
  for (JobState s : all_job_states()) {
    const std::string name = job_state_name(s);
    EXPECT_TRUE(seen.insert(name).second) << name << " twice";
    ASSERT_TRUE(parse_job_state(name).has_value()) << name;
    EXPECT_EQ(*parse_job_state(name), s);
  }
  EXPECT_EQ(job_state_names().size(), all_job_states().size());
  EXPECT_FALSE(parse_job_state("unknown").has_value());
  EXPECT_EQ(job_state_list(), "queued, running, paused, completed, failed, cancelled");
}

TEST(JobStateTable, SchemaCheckAcceptsEveryNameAndNothingElse) {
  testing::TempDir dir;
  auto st = JobStore::open(database_path(dir.path()), make_posix_env());
  ASSERT_TRUE(st.ok()) << st.status().to_string();
  NewJob nj;
  nj.name = "x";
  nj.spec = R"({"strain": 1})";
  nj.target_strain = 1;
  ASSERT_TRUE((*st)->create(nj).ok());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(database_path(dir.path()).c_str(), &db), SQLITE_OK);
  auto set_state = [&](const std::string& name) {
    const std::string sql = "UPDATE jobs SET state = '" + name + "'";
    return sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  };
  for (const std::string& name : job_state_names())
    EXPECT_EQ(set_state(name), SQLITE_OK) << "the schema's CHECK rejects state " << name;
  EXPECT_NE(set_state("finished"), SQLITE_OK) << "the schema's CHECK accepts a state not in the table";
  sqlite3_close(db);
}

}  // namespace
}  // namespace lfdem::store
