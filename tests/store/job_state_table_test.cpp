// The job lifecycle is one table (job_states.def). The frozen schema CHECK must accept exactly
// its state names, the derived functions must agree with it, and its "follow" column must obey
// the followers' rule (stop exactly where only a user's action leads on).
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

TEST(JobLifecycleTable, FollowersStopExactlyWhereOnlyAUserLeadsOn) {
  for (JobState s : all_job_states()) {
    bool moves_by_itself = false;
    for (const JobTransition& t : job_transitions())
      if (t.from == s && job_action_actor(t.action) != JobActor::kUser) moves_by_itself = true;
    EXPECT_EQ(follower_stops(s), !moves_by_itself)
        << job_state_name(s) << ": its follow column disagrees with its transitions";
  }
  // The paused bug (issue 15): a paused job waits for a user's resume; followers stop there.
  EXPECT_TRUE(follower_stops(JobState::kPaused));
  EXPECT_EQ(job_follow(JobState::kPaused), JobFollow::kStopOk);
  EXPECT_EQ(job_follow(JobState::kFailed), JobFollow::kStopError);
}

TEST(JobLifecycleTable, ActionsAreNamedOnceAndEachHasItsRows) {
  std::set<std::string> names;
  for (JobAction a : all_job_actions()) {
    EXPECT_TRUE(names.insert(job_action_name(a)).second) << job_action_name(a) << " twice";
    EXPECT_EQ(parse_job_action(job_action_name(a)), a);
    int rows = 0;
    for (const JobTransition& t : job_transitions()) rows += t.action == a;
    EXPECT_GT(rows, 0) << job_action_name(a) << " has no transition";
  }
  std::set<std::pair<JobAction, JobState>> sources;
  for (const JobTransition& t : job_transitions()) {
    EXPECT_TRUE(sources.insert({t.action, t.from}).second)
        << job_action_name(t.action) << " from " << job_state_name(t.from) << " twice";
    EXPECT_NE(t.from, t.to) << job_action_name(t.action);
  }
  EXPECT_FALSE(parse_job_action("finish").has_value());
}

TEST(JobLifecycleTable, ClosedStatesAreLeftOnlyByAUser) {
  // A worker's late update never changes a closed job: no worker or system action leaves one.
  for (const JobTransition& t : job_transitions())
    if (is_closed(t.from))
      EXPECT_EQ(job_action_actor(t.action), JobActor::kUser) << job_action_name(t.action);
}

TEST(JobLifecycleTable, SqlStateListsComeFromTheTable) {
  EXPECT_EQ(job_state_sql_list(is_closed), "('completed','failed','cancelled')");
  EXPECT_EQ(job_state_sql(JobState::kQueued), "'queued'");
  EXPECT_EQ(transition_target(JobAction::kResume, JobState::kPaused), JobState::kQueued);
  EXPECT_FALSE(transition_target(JobAction::kResume, JobState::kRunning).has_value());
  EXPECT_TRUE(plain_transition_allowed(JobState::kRunning, JobState::kQueued));  // release
  EXPECT_FALSE(plain_transition_allowed(JobState::kQueued, JobState::kRunning));  // claim only
  EXPECT_FALSE(plain_transition_allowed(JobState::kCompleted, JobState::kQueued));  // extend
}

}  // namespace
}  // namespace lfdem::store
