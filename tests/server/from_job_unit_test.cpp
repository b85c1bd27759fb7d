// load_parent_state (server/from_job.hpp) against a real job table and real checkpoint files,
// for the refusals an end-to-end run cannot reach: a checkpoint whose particles disagree with
// its job's spec, a chain of from_job links, and the radii comparison itself.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "harness.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/server/from_job.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/layout.hpp"

namespace lfdem::server {
namespace {

using nlohmann::json;
using lfdem::testing::small_spec;
using lfdem::testing::TempDir;

// The exported state of a spec's configuration at strain 0.
EngineState state_of(const json& spec) {
  auto parsed = parse_run_spec(spec);
  EXPECT_TRUE(parsed.ok()) << parsed.error().message();
  auto conf = build_configuration(*parsed);
  EXPECT_TRUE(conf.ok()) << conf.error().message();
  auto sim_owned = Simulation::create(parsed->run, *conf).value();
  Simulation& sim = *sim_owned;
  return sim.export_state();
}

class FromJob : public ::testing::Test {
 protected:
  void SetUp() override {
    env_ = store::make_posix_env();
    auto s = store::JobStore::open(store::database_path(dir_.path()), env_);
    ASSERT_TRUE(s.ok()) << s.status().to_string();
    store_ = std::move(s).value();
  }

  // A job with `spec`, claimed and completed with a checkpoint of `state` at `strain`.
  std::string completed_job(const json& spec, EngineState state, double strain) {
    store::NewJob nj;
    nj.spec = spec.dump();
    nj.target_strain = strain;
    auto created = store_->create(nj);
    EXPECT_TRUE(created.ok());
    const std::string id = created->job.id;
    auto claimed = store_->claim_next("w");
    EXPECT_TRUE(claimed.ok() && claimed->has_value());
    state.strain = strain;
    auto w = store::write_checkpoint(*env_, store::job_dir(dir_.path(), id), state, nj.spec, "test");
    EXPECT_TRUE(w.ok()) << w.status().to_string();
    store::CheckpointRecord rec;
    rec.job_id = id;
    rec.strain = w->strain;
    rec.file = w->file;
    rec.bytes = w->bytes;
    rec.checksum = w->checksum;
    EXPECT_TRUE(store_->record_checkpoint(rec).ok());
    store::Progress p;
    p.strain = strain;
    EXPECT_TRUE(store_->update_progress(id, "w", p).ok());
    EXPECT_TRUE(store_->complete(id, "w", p).ok());
    return id;
  }

  Outcome<ParentState> load(const std::string& id, std::optional<double> from = std::nullopt) {
    return load_parent_state(*store_, *env_, dir_.path(), id, from, true);
  }

  TempDir dir_;
  std::shared_ptr<store::Env> env_;
  std::unique_ptr<store::JobStore> store_;
};

TEST_F(FromJob, AMatchingCheckpointLoads) {
  const json spec = small_spec(0.3, 1.0, 30);
  const std::string id = completed_job(spec, state_of(spec), 0.3);
  auto p = load(id);
  ASSERT_TRUE(p.ok()) << p.problem().detail;
  EXPECT_EQ(p->job_id, id);
  EXPECT_DOUBLE_EQ(p->strain, 0.3);
  EXPECT_EQ(p->file, store::checkpoint_file_name(0.3));
  EXPECT_EQ(p->state.radii.size(), 30u);
}

TEST_F(FromJob, ACheckpointWithOtherParticlesIsRefusedNamingTheField) {
  const json spec = small_spec(0.3, 1.0, 30);
  const json other = small_spec(0.3, 1.0, 20);
  const std::string id = completed_job(spec, state_of(other), 0.3);
  auto p = load(id);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.problem().status, 400);
  EXPECT_EQ(p.problem().field, "configuration.from_job");
  EXPECT_NE(p.problem().detail.find("holds 20 particles where its spec describes 30"),
            std::string::npos)
      << p.problem().detail;

  // Same count, one radius changed.
  EngineState st = state_of(spec);
  st.radii[3] = 1.2;
  const std::string id2 = completed_job(spec, st, 0.3);
  auto q = load(id2);
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.problem().field, "configuration.from_job");
  EXPECT_NE(q.problem().detail.find("particle 3 radius 1.2"), std::string::npos)
      << q.problem().detail;
}

TEST_F(FromJob, RadiiFollowTheChainToTheGeneratedConfiguration) {
  const json spec = small_spec(0.3, 1.0, 30);
  const std::string a = completed_job(spec, state_of(spec), 0.3);
  json child = spec;
  child["configuration"] = {{"from_job", a}, {"from_strain", 0.3}};
  const std::string b = completed_job(child, state_of(spec), 0.2);
  auto ok = load(b);
  ASSERT_TRUE(ok.ok()) << ok.problem().detail;
  // The grandchild checkpoint with other radii is caught through the chain.
  json grandchild = spec;
  grandchild["configuration"] = {{"from_job", b}, {"from_strain", 0.2}};
  const std::string c = completed_job(grandchild, state_of(small_spec(0.3, 1.0, 40)), 0.1);
  auto bad = load(c);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.problem().detail.find("holds 40 particles where its spec describes 30"),
            std::string::npos)
      << bad.problem().detail;
}

TEST_F(FromJob, FromStrainMustBeARecordedCheckpoint) {
  const json spec = small_spec(0.3, 1.0, 30);
  const std::string id = completed_job(spec, state_of(spec), 0.3);
  EXPECT_TRUE(load(id, 0.3).ok());
  auto p = load(id, 0.25);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.problem().field, "configuration.from_strain");
  EXPECT_NE(p.problem().detail.find("it has: 0.3"), std::string::npos) << p.problem().detail;
}

TEST(RadiiMismatch, ComparesCountThenEachRadius) {
  EngineState s;
  s.radii = {1.0, 1.0, 1.4};
  EXPECT_EQ(radii_mismatch(s, {1.0, 1.0, 1.4}), "");
  EXPECT_EQ(radii_mismatch(s, {1.0, 1.0, 1.4 * (1 + 1e-14)}), "");
  EXPECT_NE(radii_mismatch(s, {1.0, 1.0}), "");
  EXPECT_NE(radii_mismatch(s, {1.0, 1.4, 1.0}).find("particle 1"), std::string::npos);
}

}  // namespace
}  // namespace lfdem::server
