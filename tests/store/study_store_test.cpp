// Studies in the JobStore against a real SQLite file: a study and its sweep are stored in one
// transaction, decisions are appended in order and never twice, a decision's job is recorded
// once, a closed study decides nothing more, all of it survives reopening; and a version-5
// database (before studies) is migrated in place with its sweeps intact.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

NewSweepPoint study_point(double phi) {
  NewSweepPoint p;
  p.values = R"({"configuration.generate.phi":)" + std::to_string(phi) + "}";
  p.job_spec = R"({"configuration":{"generate":{"phi":)" + std::to_string(phi) +
               R"(}},"strain":1})";
  p.target_strain = 1;
  p.job_name = "study point";
  return p;
}

NewStudy study_of(std::vector<double> phis) {
  NewStudy ns;
  ns.request = R"({"phi_range":[0.5,0.6]})";
  ns.sweep.name = "study";
  ns.sweep.mode = "zip";
  ns.sweep.base = "{}";
  ns.sweep.axes = R"([["configuration.generate.phi",[]]])";
  ns.sweep.body_hash = "fnv1a64:0000000000000002";
  for (double phi : phis) {
    ns.sweep.points.push_back(study_point(phi));
    StudyDecisionRecord d;
    d.action = "add_phi";
    d.detail = R"({"reason":"initial design"})";
    ns.decisions.push_back(d);
  }
  return ns;
}

class StudyStoreTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(open()); }
  bool open() {
    store_.reset();
    auto s = JobStore::open(database_path(dir_.path()), make_posix_env());
    if (!s.ok()) return false;
    store_ = std::move(*s);
    return true;
  }
  TempDir dir_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(StudyStoreTest, DecisionsAreAppendedInOrderOnceAndSurviveReopening) {
  auto made = store_->create_study(study_of({0.5, 0.52, 0.54}));
  LFDEM_ASSERT_OK(made);
  const Study& t = *made;
  EXPECT_EQ(t.id, "st-000001");
  EXPECT_EQ(t.state, "running");
  ASSERT_EQ(t.decisions.size(), 3u);
  auto sweep = store_->get_sweep(t.sweep_id);
  LFDEM_ASSERT_OK(sweep);
  ASSERT_EQ(sweep->points.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(t.decisions[i].index, i);
    EXPECT_EQ(t.decisions[i].job_id, sweep->points[i].job_id);
    EXPECT_TRUE(t.decisions[i].applied_at.has_value());
  }
  // The next decision is index 3; any other is refused, and so is a second 3.
  StudyDecisionRecord d;
  d.index = 5;
  d.action = "extend";
  d.detail = R"({"reason":"noisy"})";
  EXPECT_EQ(store_->add_study_decision(t.id, d).code(), ErrorCode::kConflict);
  d.index = 3;
  LFDEM_ASSERT_OK(store_->add_study_decision(t.id, d));
  EXPECT_EQ(store_->add_study_decision(t.id, d).code(), ErrorCode::kConflict);
  // Carried out once.
  ASSERT_TRUE(open());
  auto back = store_->get_study(t.id);
  LFDEM_ASSERT_OK(back);
  ASSERT_EQ(back->decisions.size(), 4u);
  EXPECT_FALSE(back->decisions[3].job_id.has_value());
  EXPECT_EQ(back->decisions[3].detail, R"({"reason":"noisy"})");
  LFDEM_ASSERT_OK(store_->set_study_decision_job(t.id, 3, sweep->points[1].job_id));
  EXPECT_EQ(store_->set_study_decision_job(t.id, 3, sweep->points[2].job_id).code(),
            ErrorCode::kConflict);
  // Closed: nothing more is decided, and it is closed once.
  LFDEM_ASSERT_OK(store_->close_study(t.id, "stopped", std::string("budget"), "spent"));
  d.index = 4;
  EXPECT_EQ(store_->add_study_decision(t.id, d).code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->close_study(t.id, "stopped", std::string("target"), "x").code(),
            ErrorCode::kConflict);
  ASSERT_TRUE(open());
  auto list = store_->list_studies();
  LFDEM_ASSERT_OK(list);
  ASSERT_EQ(list->size(), 1u);
  EXPECT_EQ((*list)[0].state, "stopped");
  EXPECT_EQ((*list)[0].stopped, "budget");
  EXPECT_EQ((*list)[0].reason, "spent");
  EXPECT_EQ((*list)[0].decisions[3].job_id, sweep->points[1].job_id);
  EXPECT_EQ(store_->get_study("st-000009").status().code(), ErrorCode::kNotFound);
}

TEST_F(StudyStoreTest, AStudyWhosePointsCannotAllBeStoredStoresNothing) {
  // Two equal points: one sweep point only, so the decisions cannot be matched one to one.
  NewStudy ns = study_of({0.5, 0.5});
  EXPECT_FALSE(store_->create_study(ns).ok());
  EXPECT_EQ(store_->list_studies()->size(), 0u);
  EXPECT_EQ(store_->list_sweeps()->size(), 0u);
  EXPECT_EQ(store_->list({})->jobs.size(), 0u);
}

bool raw_exec(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  bool ok = sqlite3_open(path.c_str(), &db) == SQLITE_OK &&
            sqlite3_exec(db, sql, nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(db);
  return ok;
}

// A version-5 database (before studies) opens and is migrated: its sweeps and jobs are as they
// were, and it takes studies.
TEST_F(StudyStoreTest, AVersion5DatabaseIsMigratedToStudies) {
  NewSweep ns = study_of({0.5}).sweep;
  auto sweep = store_->create_sweep(ns);
  LFDEM_ASSERT_OK(sweep);
  store_.reset();
  const std::string path = database_path(dir_.path());
  ASSERT_TRUE(raw_exec(path, "DROP TABLE study_decisions; DROP TABLE studies; "
                             "UPDATE schema_version SET version = 5;"));
  ASSERT_FALSE(raw_exec(path, "SELECT COUNT(*) FROM studies"));
  ASSERT_TRUE(open());
  ASSERT_TRUE(raw_exec(path, "SELECT COUNT(*) FROM studies"));
  auto w = store_->get_sweep(sweep->sweep.id);
  LFDEM_ASSERT_OK(w);
  EXPECT_EQ(w->points.size(), 1u);
  EXPECT_EQ(w->points[0].job_id, sweep->sweep.points[0].job_id);
  auto made = store_->create_study(study_of({0.55, 0.57, 0.59}));
  LFDEM_ASSERT_OK(made);
  EXPECT_EQ(made->decisions.size(), 3u);
}

}  // namespace
}  // namespace lfdem::store
