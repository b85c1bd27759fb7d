// Checkpoint files: round trip, validation of damaged files, fallback, atomic commit.
#include "lfdem/store/checkpoint.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "lfdem/store/fault_env.hpp"
#include "lfdem/store/layout.hpp"
#include "sample_state.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::expect_same;
using testing::sample_state;
using testing::TempDir;

CheckpointRecord record_of(const CheckpointWritten& w, const std::string& job = "j-000001") {
  return {job, w.strain, w.file, "2024-01-01T00:00:00.000Z", w.bytes, w.checksum};
}

class CheckpointTest : public ::testing::Test {
 protected:
  TempDir dir_;
  std::shared_ptr<Env> posix_ = make_posix_env();
  const std::string spec_ = R"({"strain": 3, "control": {"stress": 10}})";
};

TEST_F(CheckpointTest, FileNameFormat) {
  EXPECT_EQ(checkpoint_file_name(1.0), "ckpt-00001.0000.h5");
  EXPECT_EQ(checkpoint_file_name(12.34567), "ckpt-00012.3457.h5");
  EXPECT_TRUE(is_servable_file_name(checkpoint_file_name(2.5)));
  EXPECT_TRUE(is_servable_file_name("results.h5"));
  EXPECT_TRUE(is_servable_file_name("snapshots.h5"));
  EXPECT_FALSE(is_servable_file_name("snapshots.log"));
  EXPECT_FALSE(is_servable_file_name("snapshots.h5.attrs"));
  EXPECT_FALSE(is_servable_file_name("../jobs.db"));
  EXPECT_FALSE(is_servable_file_name("results.log"));
}

TEST_F(CheckpointTest, RoundTripKeepsEveryField) {
  const EngineState state = sample_state(1.0);
  auto w = write_checkpoint(*posix_, dir_.path(), state, spec_, "0.1.0-test");
  LFDEM_ASSERT_OK(w);
  EXPECT_EQ(w->file, "ckpt-00001.0000.h5");
  EXPECT_EQ(w->bytes, *posix_->file_size(w->path));
  EXPECT_FALSE(posix_->file_exists(w->path + ".tmp"));
  auto back = read_checkpoint(*posix_, w->path, w->checksum);
  LFDEM_ASSERT_OK(back);
  expect_same(state, back->state);
  EXPECT_EQ(back->spec, spec_);
  EXPECT_EQ(back->code_version, "0.1.0-test");
  EXPECT_EQ(back->strain, 1.0);
  EXPECT_EQ(back->format_version, kCheckpointFormatVersion);
}

TEST_F(CheckpointTest, SpecLargerThanAnAttributeRoundTrips) {
  const std::string big = R"({"strain": 1, "note": ")" + std::string(100000, 'x') + "\"}";
  auto w = write_checkpoint(*posix_, dir_.path(), sample_state(1.0), big, "v");
  LFDEM_ASSERT_OK(w);
  auto back = read_checkpoint(*posix_, w->path, w->checksum);
  LFDEM_ASSERT_OK(back);
  EXPECT_EQ(back->spec, big);
}

TEST_F(CheckpointTest, EmptyPairListRoundTrips) {
  const EngineState state = sample_state(0.0, 2, 0);
  auto w = write_checkpoint(*posix_, dir_.path(), state, spec_, "v");
  LFDEM_ASSERT_OK(w);
  auto back = read_checkpoint(*posix_, w->path);
  LFDEM_ASSERT_OK(back);
  expect_same(state, back->state);
}

TEST_F(CheckpointTest, InconsistentStateIsRefusedBeforeWriting) {
  EngineState bad = sample_state(1.0);
  bad.pair_stretch.pop_back();
  auto w = write_checkpoint(*posix_, dir_.path(), bad, spec_, "v");
  EXPECT_EQ(w.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_FALSE(posix_->file_exists(dir_.file(checkpoint_file_name(1.0))));
}

TEST_F(CheckpointTest, TruncatedAndFlippedFilesAreRejected) {
  auto w = write_checkpoint(*posix_, dir_.path(), sample_state(2.0), spec_, "v");
  LFDEM_ASSERT_OK(w);
  const std::string bytes = *posix_->read_file(w->path);

  LFDEM_ASSERT_OK(posix_->write_file(w->path, bytes.substr(0, bytes.size() / 2)));
  auto t = read_checkpoint(*posix_, w->path, w->checksum);
  EXPECT_EQ(t.status().code(), ErrorCode::kCorruption);
  // Without the recorded checksum, the file's own header notices.
  EXPECT_EQ(read_checkpoint(*posix_, w->path).status().code(), ErrorCode::kCorruption);

  // Flip one byte inside the positions data: HDF5 would read it without complaint; the
  // header's checksum refuses it first (checkpoint_header_test.cpp has every byte).
  const EngineState st = sample_state(2.0);
  const std::string needle(reinterpret_cast<const char*>(&st.positions[4]), sizeof(double));
  const std::size_t at = bytes.find(needle);
  ASSERT_NE(at, std::string::npos);
  std::string flipped = bytes;
  flipped[at + 3] ^= 0x10;
  LFDEM_ASSERT_OK(posix_->write_file(w->path, flipped));
  auto f = read_checkpoint(*posix_, w->path);
  EXPECT_EQ(f.status().code(), ErrorCode::kCorruption);
  EXPECT_NE(f.status().message().find("checksum"), std::string::npos) << f.status().to_string();
  EXPECT_EQ(read_checkpoint(*posix_, w->path, w->checksum).status().code(),
            ErrorCode::kCorruption);
  // Any byte, even one HDF5 never reads, fails the recorded whole-file checksum.
  for (std::size_t i = 0; i < bytes.size(); i += bytes.size() / 7) {
    std::string one = bytes;
    one[i] = static_cast<char>(one[i] ^ 0x01);
    LFDEM_ASSERT_OK(posix_->write_file(w->path, one));
    EXPECT_FALSE(read_checkpoint(*posix_, w->path, w->checksum).ok()) << "byte " << i;
  }
  EXPECT_EQ(read_checkpoint(*posix_, dir_.file("nope.h5")).status().code(),
            ErrorCode::kNotFound);
}

TEST_F(CheckpointTest, LatestGoodFallsBackPastDamagedNewest) {
  std::vector<CheckpointRecord> records;
  for (double s : {1.0, 2.0, 3.0}) {
    auto w = write_checkpoint(*posix_, dir_.path(), sample_state(s), spec_, "v");
    LFDEM_ASSERT_OK(w);
    records.push_back(record_of(*w));
  }
  // Newest truncated, second newest with one flipped byte.
  const std::string p3 = dir_.file(records[2].file), p2 = dir_.file(records[1].file);
  std::string b3 = *posix_->read_file(p3), b2 = *posix_->read_file(p2);
  LFDEM_ASSERT_OK(posix_->write_file(p3, b3.substr(0, b3.size() - 100)));
  b2[b2.size() / 2] ^= 0x40;
  LFDEM_ASSERT_OK(posix_->write_file(p2, b2));

  CheckpointSearch found = load_latest_good_checkpoint(*posix_, records, dir_.path());
  ASSERT_TRUE(found.record.has_value());
  EXPECT_EQ(found.record->strain, 1.0);
  ASSERT_TRUE(found.data.has_value());
  expect_same(sample_state(1.0), found.data->state);
  ASSERT_EQ(found.skipped.size(), 2u);
  EXPECT_EQ(found.skipped[0].record.strain, 3.0);
  EXPECT_EQ(found.skipped[0].why.code(), ErrorCode::kCorruption);
  EXPECT_EQ(found.skipped[1].record.strain, 2.0);

  LFDEM_ASSERT_OK(posix_->remove_file(dir_.file(records[0].file)));
  CheckpointSearch none = load_latest_good_checkpoint(*posix_, records, dir_.path());
  EXPECT_FALSE(none.record.has_value());
  EXPECT_EQ(none.skipped.size(), 3u);
  EXPECT_EQ(none.skipped[2].why.code(), ErrorCode::kNotFound);
  EXPECT_TRUE(load_latest_good_checkpoint(*posix_, {}, dir_.path()).skipped.empty());
}

// The whole commit protocol with the job store: a failed rename leaves the previous
// checkpoint intact, and the caller records nothing.
TEST_F(CheckpointTest, FailedRenameLeavesPreviousCheckpointAndNothingRecorded) {
  auto env = std::make_shared<FaultInjectionEnv>(posix_);
  auto store = JobStore::open(database_path(dir_.path()), env);
  LFDEM_ASSERT_OK(store);
  NewJob nj;
  nj.spec = spec_;
  auto job = (*store)->create(nj);
  LFDEM_ASSERT_OK(job);
  const std::string id = job->job.id;
  ASSERT_TRUE((*store)->claim_next("w")->has_value());
  const std::string jdir = lfdem::store::job_dir(dir_.path(), id);

  // Commit one checkpoint at strain 1 the normal way.
  auto first = write_checkpoint(*env, jdir, sample_state(1.0), spec_, "v");
  LFDEM_ASSERT_OK(first);
  LFDEM_ASSERT_OK((*store)->record_checkpoint(record_of(*first, id)));
  const std::string before = *env->read_file(first->path);

  // Rewriting the same name fails at the rename: old bytes stay.
  env->fail_renames("ckpt-", 1);
  auto again = write_checkpoint(*env, jdir, sample_state(1.0, 7, 1), spec_, "v");
  EXPECT_EQ(again.status().code(), ErrorCode::kIoError);
  EXPECT_EQ(env->renames_failed(), 1);
  EXPECT_EQ(*env->read_file(first->path), before);

  // A new strain whose rename fails: no file, and the caller has nothing to record.
  env->fail_renames("ckpt-", 1);
  auto second = write_checkpoint(*env, jdir, sample_state(2.0), spec_, "v");
  EXPECT_FALSE(second.ok());
  EXPECT_FALSE(env->file_exists(join_path(jdir, checkpoint_file_name(2.0))));
  EXPECT_FALSE(env->file_exists(join_path(jdir, checkpoint_file_name(2.0)) + ".tmp"));
  auto cps = (*store)->list_checkpoints(id);
  LFDEM_ASSERT_OK(cps);
  ASSERT_EQ(cps->size(), 1u);
  CheckpointSearch found = load_latest_good_checkpoint(*env, *cps, jdir);
  ASSERT_TRUE(found.record.has_value());
  EXPECT_EQ(found.record->strain, 1.0);
  EXPECT_TRUE(found.skipped.empty());
}

// A torn write that the disk acknowledged is caught on read by the recorded checksum.
TEST_F(CheckpointTest, TornWriteIsCaughtOnRead) {
  auto env = std::make_shared<FaultInjectionEnv>(posix_);
  auto good = write_checkpoint(*env, dir_.path(), sample_state(1.0), spec_, "v");
  LFDEM_ASSERT_OK(good);
  env->truncate_next_write("ckpt-00002", 1000);
  auto torn = write_checkpoint(*env, dir_.path(), sample_state(2.0), spec_, "v");
  LFDEM_ASSERT_OK(torn);  // the lie: it reported success
  EXPECT_EQ(env->writes_truncated(), 1);
  std::vector<CheckpointRecord> records = {record_of(*good), record_of(*torn)};
  CheckpointSearch found = load_latest_good_checkpoint(*env, records, dir_.path());
  ASSERT_TRUE(found.record.has_value());
  EXPECT_EQ(found.record->strain, 1.0);
  ASSERT_EQ(found.skipped.size(), 1u);
  EXPECT_NE(found.skipped[0].why.message().find("checksum"), std::string::npos);
}

}  // namespace
}  // namespace lfdem::store
