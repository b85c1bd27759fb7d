// The study service in-process against a real store (no workers, so its runs stay queued):
// every bad body is a 400 naming its field with nothing stored; a decision stored but not
// carried out when the daemon died is carried out on the next pass, once (its point is not
// added twice when the sweep already holds it), and no further decision is made while runs
// are pending; a closed study decides nothing.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/server/study_service.hpp"
#include "lfdem/store/job_store.hpp"
#include "lfdem/store/layout.hpp"
#include "parse/study_body.hpp"

namespace lfdem::server {
namespace {

using nlohmann::json;

json study_body() {
  json base = lfdem::testing::small_spec(0.3, 0.1, 60, 3);
  return json{{"base", base},
              {"phi_range", {0.45, 0.6}},
              {"windows", {{"frictionless", {0.2, 0.5}}, {"frictional", {20, 80}}}},
              {"target_error", 0.005},
              {"budget_core_hours", 0.01}};
}

class StudyUnit : public ::testing::Test {
 protected:
  void SetUp() override { open(); }
  void open() {
    studies_.reset();
    jobs_.reset();
    store_.reset();
    auto st = store::JobStore::open(store::database_path(dir_.path()), env_);
    ASSERT_TRUE(st.ok()) << st.status().to_string();
    store_ = std::move(st).value();
    jobs_ = std::make_unique<JobService>(*store_, env_, dir_.path(), board_, counters_);
    studies_ = std::make_unique<StudyService>(*jobs_, *store_, board_);
  }
  int advance() {
    return studies_->advance([this](const std::string& l) { log_ += l + "\n"; });
  }
  lfdem::testing::TempDir dir_;
  std::shared_ptr<store::Env> env_ = store::make_posix_env();
  ControlBoard board_;
  Counters counters_;
  std::unique_ptr<store::JobStore> store_;
  std::unique_ptr<JobService> jobs_;
  std::unique_ptr<StudyService> studies_;
  std::string log_;
};

TEST_F(StudyUnit, EveryBadBodyIsA400NamingItsFieldAndStoresNothing) {
  struct Case {
    const char* field;
    std::function<void(json&)> spoil;
  };
  const std::vector<Case> cases = {
      {"base", [](json& b) { b.erase("base"); }},
      {"base.configuration.generate", [](json& b) { b["base"]["configuration"] = {{"file", "x"}}; }},
      {"base.until", [](json& b) { b["base"]["until"] = {{"rel_error", 0.05}}; }},
      {"base.control.rate", [](json& b) { b["base"]["control"] = {{"rate", 1.0}}; }},
      {"base.strain", [](json& b) { b["base"]["strain"] = 0.04; }},
      {"phi_range", [](json& b) { b.erase("phi_range"); }},
      {"phi_range", [](json& b) { b["phi_range"] = {0.6, 0.5}; }},
      {"phi_range", [](json& b) { b["phi_range"] = {0.5, 0.8}; }},
      {"phi_range", [](json& b) { b["phi_range"] = "0.5-0.6"; }},
      {"windows", [](json& b) { b["windows"] = {0.1, 0.3}; }},
      {"windows.frictional", [](json& b) { b["windows"].erase("frictional"); }},
      {"windows.frictionless", [](json& b) { b["windows"]["frictionless"] = {0.3, 0.1}; }},
      {"windows.frictionless", [](json& b) { b["windows"]["frictionless"] = {-1, 0.1}; }},
      {"windows.frictional", [](json& b) { b["windows"]["frictional"] = {0.3, 70}; }},
      {"windows.mixed", [](json& b) { b["windows"]["mixed"] = {1, 2}; }},
      {"target_error", [](json& b) { b.erase("target_error"); }},
      {"target_error", [](json& b) { b["target_error"] = 0; }},
      {"target_error", [](json& b) { b["target_error"] = "small"; }},
      {"budget_core_hours", [](json& b) { b["budget_core_hours"] = -2; }},
      {"budget_core_hours", [](json& b) { b.erase("budget_core_hours"); }},
      {"initial_phi", [](json& b) { b["initial_phi"] = 0; }},
      {"initial_phi", [](json& b) { b["initial_phi"] = 2.5; }},
      {"colour", [](json& b) { b["colour"] = "blue"; }},
      {"name", [](json& b) { b["name"] = 7; }},
  };
  for (const Case& c : cases) {
    json body = study_body();
    c.spoil(body);
    auto out = studies_->submit_jamming(body);
    ASSERT_FALSE(out.ok()) << c.field;
    EXPECT_EQ(out.problem().status, 400) << c.field << ": " << out.problem().detail;
    EXPECT_EQ(out.problem().field, c.field) << out.problem().detail;
    EXPECT_NE(out.problem().detail.find(c.field), std::string::npos) << out.problem().detail;
  }
  // A base the run-spec check refuses names the base's key.
  json body = study_body();
  body["base"]["integrator"] = {{"disp_max", -1}};
  auto out = studies_->submit_jamming(body);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.problem().field.rfind("base.integrator", 0), 0u) << out.problem().field;
  EXPECT_EQ(store_->list_studies()->size(), 0u);
  EXPECT_EQ(store_->list_sweeps()->size(), 0u);
  EXPECT_EQ(store_->list({})->jobs.size(), 0u);
}

TEST_F(StudyUnit, ADecisionStoredButNotCarriedOutIsCarriedOutOnce) {
  auto made = studies_->submit_jamming(study_body());
  ASSERT_TRUE(made.ok()) << made.problem().detail;
  const std::string id = made.value()["id"];
  const std::string sweep = made.value()["sweep"];
  ASSERT_EQ(made.value()["decisions"].size(), 6u);
  EXPECT_EQ(made.value()["state"], "running");
  EXPECT_TRUE(made.value()["stopped"].is_null());
  // Its runs are queued: the pass waits.
  EXPECT_EQ(advance(), 0) << log_;
  EXPECT_EQ(store_->get_study(id)->decisions.size(), 6u);

  // The daemon recorded decision 6 and died before adding its point.
  const json detail = {{"reason", "test"}, {"regime", "frictional"}, {"phi", 0.5555},
                       {"stress", 40.0}, {"strain", 0.3}, {"replica", 0}};
  store::StudyDecisionRecord rec;
  rec.index = 6;
  rec.action = "add_phi";
  rec.detail = detail.dump();
  ASSERT_TRUE(store_->add_study_decision(id, rec).ok());
  open();  // a new daemon on the same files
  EXPECT_EQ(advance(), 1) << log_;
  auto t = store_->get_study(id);
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t->decisions.size(), 7u);
  ASSERT_TRUE(t->decisions[6].job_id.has_value());
  auto w = store_->get_sweep(sweep);
  ASSERT_EQ(w->points.size(), 7u);
  EXPECT_EQ(w->points[6].job_id, *t->decisions[6].job_id);
  EXPECT_NE(w->points[6].values.find("0.5555"), std::string::npos) << w->points[6].values;

  // Decision 7 died after its point was added but before its job was recorded.
  rec.index = 7;
  json d7 = detail;
  d7["phi"] = 0.5777;
  rec.detail = d7.dump();
  ASSERT_TRUE(store_->add_study_decision(id, rec).ok());
  auto req = jamming_study_from_body(made.value()["request"], [this](const json& b) {
    return jobs_->prepare_submission(b);
  });
  ASSERT_TRUE(req.ok()) << req.problem().detail;
  auto pt = study_point(req.value(), 1, 0.5777, 0, "by hand", [this](const json& b) {
    return jobs_->prepare_submission(b);
  });
  ASSERT_TRUE(pt.ok());
  ASSERT_TRUE(store_->add_sweep_points(sweep, w->axes, {pt.value()}).ok());
  open();
  EXPECT_EQ(advance(), 1) << log_;
  w = store_->get_sweep(sweep);
  ASSERT_EQ(w->points.size(), 8u);
  t = store_->get_study(id);
  ASSERT_EQ(t->decisions.size(), 8u);
  EXPECT_EQ(t->decisions[7].job_id, w->points[7].job_id);
  // Nothing more while its runs are pending, and the document lists every decision.
  EXPECT_EQ(advance(), 0) << log_;
  auto doc = studies_->get(id);
  ASSERT_TRUE(doc.ok());
  EXPECT_EQ(doc.value()["decisions"].size(), 8u);
  EXPECT_EQ(doc.value()["decisions"][7]["point"], 7);
  EXPECT_EQ(doc.value()["decisions"][7]["job_id"], w->points[7].job_id);
  for (const char* k : {"id", "state", "stopped", "core_hours", "decisions", "fits", "sweep"})
    EXPECT_TRUE(doc.value().contains(k)) << k;
  EXPECT_TRUE(doc.value()["fits"].contains("frictionless"));
  EXPECT_TRUE(doc.value()["fits"].contains("frictional"));

  // Closed: nothing more is decided or carried out.
  rec.index = 8;
  ASSERT_TRUE(store_->add_study_decision(id, rec).ok());
  ASSERT_TRUE(store_->close_study(id, "stopped", std::string("budget"), "test").ok());
  EXPECT_EQ(advance(), 0);
  EXPECT_EQ(store_->get_sweep(sweep)->points.size(), 8u);
  auto list = studies_->list();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list.value()["studies"].size(), 1u);
  EXPECT_EQ(list.value()["studies"][0]["stopped"], "budget");
}

// Claims the next queued job and completes it at its target strain (a checkpoint recorded).
std::string complete_next(store::JobStore& st) {
  auto c = st.claim_next("w");
  if (!c.ok() || !c->has_value()) return {};
  store::Progress p;
  p.strain = (*c)->progress.target_strain;
  p.target_strain = p.strain;
  p.wall_seconds = 2;
  if (!st.record_checkpoint({(*c)->id, p.strain, "ckpt-final.h5", "", 10,
                             "fnv1a64:0000000000000000"}).ok())
    return {};
  return st.complete((*c)->id, "w", p).ok() ? (*c)->id : std::string();
}

TEST_F(StudyUnit, AnExtendIsCarriedOutOnceEvenWhenTheDaemonDiedAfterIt) {
  auto made = studies_->submit_jamming(study_body());
  ASSERT_TRUE(made.ok()) << made.problem().detail;
  const std::string id = made.value()["id"];
  const std::string a = complete_next(*store_), b = complete_next(*store_);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  auto decide = [&](int index, const std::string& job) {
    store::StudyDecisionRecord rec;
    rec.index = index;
    rec.action = "extend";
    rec.detail = json{{"reason", "test"}, {"regime", "frictionless"}, {"phi", 0.45},
                      {"strain", 0.6}, {"replica", 0}, {"extend_job", job}}.dump();
    return store_->add_study_decision(id, rec);
  };
  // Decision 6 is stored, not yet carried out: the pass extends job a to 0.6.
  ASSERT_TRUE(decide(6, a).ok());
  EXPECT_EQ(advance(), 1) << log_;
  auto ja = store_->get(a);
  EXPECT_EQ(ja->state, store::JobState::kQueued);
  EXPECT_DOUBLE_EQ(ja->progress.target_strain, 0.6);
  EXPECT_EQ(store_->get_study(id)->decisions[6].job_id, a);
  // Decision 7: job b was extended, then the daemon died before recording the decision's job.
  // Carrying it out again must not extend b a second time (an extend of the queued job would
  // be refused, and the study would fail).
  ASSERT_TRUE(decide(7, b).ok());
  ASSERT_TRUE(store_->extend(b, 0.6).ok());
  open();
  EXPECT_EQ(advance(), 1) << log_;
  auto jb = store_->get(b);
  EXPECT_DOUBLE_EQ(jb->progress.target_strain, 0.6);
  EXPECT_EQ(store_->get_study(id)->decisions[7].job_id, b);
  EXPECT_EQ(store_->get_study(id)->decisions.size(), 8u);
}

}  // namespace
}  // namespace lfdem::server
