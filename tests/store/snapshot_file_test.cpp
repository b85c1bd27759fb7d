// snapshots.log + snapshots.h5: frames survive a torn tail, resume without gap or duplicate,
// are refused out of order, lose nothing on a full disk, and h5py reads them while the
// writer still has the file open.
#include "lfdem/store/snapshot_file.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "lfdem/store/fault_env.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

Frame make_frame(double strain, int n, int p) {
  Frame f;
  f.strain = strain;
  f.time = 2 * strain;
  f.shear_rate = 0.5;
  f.Lx = 10, f.Ly = 11, f.Lz = 12, f.shift = 0.25 * strain;
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      f.position.push_back(i + 0.1 * c + strain);
      f.displacement.push_back(-i - c);
      f.velocity.push_back(0.01 * i * c);
      f.angular_velocity.push_back(0.5 * c);
    }
    f.radius.push_back(i % 2 ? 1.4 : 1.0);
    f.species.push_back(i % 2);
  }
  for (int k = 0; k < p; ++k) {
    f.pair_i.push_back(k);
    f.pair_j.push_back(k + 1);
    f.contact_state.push_back(k % 3);
    f.gap.push_back(0.01 * k - 0.005);
    for (int c = 0; c < 3; ++c) {
      f.normal.push_back(c == 0 ? 1.0 : 0.0);
      f.lubrication_tangential.push_back(0.1 * c);
      f.contact_tangential.push_back(-0.2 * c);
    }
    f.lubrication_normal.push_back(-k);
    f.contact_normal.push_back(k % 3 ? -2.0 * k : 0.0);
    f.repulsion_normal.push_back(-0.3);
  }
  return f;
}

void expect_same(const Frame& a, const Frame& b) {
  EXPECT_EQ(a.strain, b.strain);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.shift, b.shift);
  for (const auto& f : frame_particle_fields()) EXPECT_EQ(a.*f.member, b.*f.member) << f.name;
  for (const auto& f : frame_pair_fields()) EXPECT_EQ(a.*f.member, b.*f.member) << f.name;
  for (const auto& f : frame_particle_int_fields()) EXPECT_EQ(a.*f.member, b.*f.member) << f.name;
  for (const auto& f : frame_pair_int_fields()) EXPECT_EQ(a.*f.member, b.*f.member) << f.name;
}

class SnapshotFileTest : public ::testing::Test {
 protected:
  testing::TempDir dir_;
  std::shared_ptr<Env> env_ = make_posix_env();
  FileAttributes attrs_ = {{"spec", "{\"control\":{\"stress\":1}}"}, {"code_version", "test"}};

  std::unique_ptr<SnapshotFile> open() {
    auto f = SnapshotFile::open(env_, dir_.path(), attrs_);
    EXPECT_TRUE(f.ok()) << f.status().to_string();
    return f.ok() ? std::move(*f) : nullptr;
  }
};

TEST_F(SnapshotFileTest, FramesRoundTripThroughTheLog) {
  auto f = open();
  EXPECT_EQ(f->recovery_note(), "") << "a first open repairs nothing";
  for (int k = 0; k < 3; ++k) LFDEM_ASSERT_OK(f->append(make_frame(k, 5 + k, 3 * k)));
  EXPECT_EQ(f->frames(), 3u);
  auto list = list_snapshots(*env_, dir_.path());
  LFDEM_ASSERT_OK(list);
  ASSERT_EQ(list->size(), 3u);
  EXPECT_EQ((*list)[2].index, 2u);
  EXPECT_EQ((*list)[2].strain, 2.0);
  for (int k = 0; k < 3; ++k) {
    auto back = read_snapshot(*env_, dir_.path(), k);
    LFDEM_ASSERT_OK(back);
    expect_same(*back, make_frame(k, 5 + k, 3 * k));
  }
  EXPECT_EQ(read_snapshot(*env_, dir_.path(), 3).status().code(), ErrorCode::kNotFound);
}

// read_snapshots: every frame once, in order, from one read of the log; a visitor's error
// stops the walk and comes back; a directory without a log has no frame to visit.
TEST_F(SnapshotFileTest, ReadSnapshotsVisitsEveryFrameInOrder) {
  std::vector<std::uint64_t> seen;
  LFDEM_ASSERT_OK(read_snapshots(*env_, dir_.path(), [&](const SnapshotInfo& info, const Frame&) {
    seen.push_back(info.index);
    return Status();
  }));
  EXPECT_TRUE(seen.empty());
  auto f = open();
  for (int k = 0; k < 4; ++k) LFDEM_ASSERT_OK(f->append(make_frame(k, 5 + k, 2 * k)));
  LFDEM_ASSERT_OK(read_snapshots(*env_, dir_.path(), [&](const SnapshotInfo& info, const Frame& frame) {
    seen.push_back(info.index);
    EXPECT_EQ(info.strain, frame.strain);
    expect_same(frame, make_frame(static_cast<int>(info.index), 5 + static_cast<int>(info.index),
                                  2 * static_cast<int>(info.index)));
    return Status();
  }));
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{0, 1, 2, 3}));
  seen.clear();
  const Status stopped = read_snapshots(*env_, dir_.path(), [&](const SnapshotInfo& info, const Frame&) {
    seen.push_back(info.index);
    return info.index == 1 ? Status::invalid("enough") : Status();
  });
  EXPECT_EQ(stopped.code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(stopped.message(), "enough");
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{0, 1}));
}

// snapshots.h5 on its own (lfdem export of a copy without its log): the same frames, all
// fields bit-equal, including a frame without pairs; errors for what is not a snapshots file.
TEST_F(SnapshotFileTest, TheHdf5FileAloneGivesTheSameFrames) {
  auto f = open();
  for (int k = 0; k < 3; ++k) LFDEM_ASSERT_OK(f->append(make_frame(k, 5 + k, 3 * k)));
  const std::string h5 = dir_.file(kSnapshotsFileName);
  auto count = count_h5_snapshots(h5);  // while the writer holds it open
  LFDEM_ASSERT_OK(count);
  EXPECT_EQ(*count, 3u);
  LFDEM_ASSERT_OK(f->close());
  for (int k = 0; k < 3; ++k) {
    auto back = read_h5_snapshot(h5, k);
    LFDEM_ASSERT_OK(back);
    expect_same(*back, make_frame(k, 5 + k, 3 * k));
    EXPECT_EQ(back->Lz, 12.0);
    EXPECT_EQ(back->shear_rate, 0.5);
  }
  EXPECT_EQ(read_h5_snapshot(h5, 3).status().code(), ErrorCode::kNotFound);
  // The log read once for a range of frames gives the same.
  std::vector<std::uint64_t> seen;
  LFDEM_ASSERT_OK(for_each_snapshot(*env_, dir_.path(), 1, 3, [&](std::uint64_t k, const Frame& fr) {
    expect_same(fr, *read_h5_snapshot(h5, k));
    seen.push_back(k);
    return Status();
  }));
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(for_each_snapshot(*env_, dir_.path(), 0, 4, [](std::uint64_t, const Frame&) { return Status(); }).code(),
            ErrorCode::kNotFound);
  EXPECT_EQ(count_h5_snapshots(dir_.file("none.h5")).status().code(), ErrorCode::kCorruption);
  LFDEM_ASSERT_OK(env_->write_file_atomic(dir_.file("text.h5"), "not hdf5"));
  EXPECT_EQ(read_h5_snapshot(dir_.file("text.h5"), 0).status().code(), ErrorCode::kCorruption);
}

TEST_F(SnapshotFileTest, RefusesAFrameThatDoesNotAdvance) {
  auto f = open();
  LFDEM_ASSERT_OK(f->append(make_frame(1, 4, 2)));
  const Status s = f->append(make_frame(1, 4, 2));
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(s.message().find("strain"), std::string::npos);
  EXPECT_EQ(f->frames(), 1u);
}

TEST_F(SnapshotFileTest, ATornFrameIsCutAndEarlierFramesStay) {
  {
    auto f = open();
    LFDEM_ASSERT_OK(f->append(make_frame(0, 6, 4)));
    LFDEM_ASSERT_OK(f->append(make_frame(1, 6, 4)));
    // A kill in the middle of the third frame: half its record reaches the log, snapshots.h5
    // is left open (its marker stays, as after kill -9).
    const Frame third = make_frame(2, 6, 4);
    auto bytes = env_->read_file(dir_.file(kSnapshotsLogName));
    LFDEM_ASSERT_OK(bytes);
    LFDEM_ASSERT_OK(f->append(third));
    auto whole = env_->read_file(dir_.file(kSnapshotsLogName));
    LFDEM_ASSERT_OK(whole);
    LFDEM_ASSERT_OK(env_->write_file(dir_.file(kSnapshotsLogName),
                                     whole->substr(0, bytes->size() + (whole->size() - bytes->size()) / 2)));
    f.release();  // no close: the process died
  }
  auto f = open();
  EXPECT_EQ(f->frames(), 2u);
  EXPECT_NE(f->recovery_note().find("torn"), std::string::npos) << f->recovery_note();
  EXPECT_NE(f->recovery_note().find("rebuilt"), std::string::npos) << f->recovery_note();
  LFDEM_ASSERT_OK(f->append(make_frame(2, 6, 4)));
  auto list = list_snapshots(*env_, dir_.path());
  LFDEM_ASSERT_OK(list);
  ASSERT_EQ(list->size(), 3u);
  expect_same(*read_snapshot(*env_, dir_.path(), 1), make_frame(1, 6, 4));
}

// GET /v1/jobs/{id}/snapshots lists a job's frames through list_snapshots: on a job of many
// frames it reads the header and 16 bytes per frame (and the last frame, to check it), not the
// whole log as before; a torn tail and a tail of garbage are left out as the full parse leaves
// them out.
TEST_F(SnapshotFileTest, ListingManyFramesReadsOnlyTheFrameIndex) {
  constexpr int kFrames = 150, kParticles = 120, kPairs = 60;
  const std::string log_path = dir_.file(kSnapshotsLogName);
  std::uint64_t before_last = 0;
  {
    auto f = open();
    for (int k = 0; k < kFrames; ++k) {
      if (k == kFrames - 1) before_last = *env_->file_size(log_path);
      LFDEM_ASSERT_OK(f->append(make_frame(0.01 * k, kParticles, kPairs)));
    }
    LFDEM_ASSERT_OK(f->close());
  }
  const std::uint64_t log_bytes = *env_->file_size(log_path);
  const std::uint64_t record_bytes = log_bytes - before_last;
  auto counting = std::make_shared<FaultInjectionEnv>(env_);
  // The bytes it read go to *read (ASSERTs need a void lambda).
  auto expect_listing = [&](std::size_t frames, const char* what, std::uint64_t* read = nullptr) {
    const std::uint64_t read_before = counting->bytes_read();
    auto list = list_snapshots(*counting, dir_.path());
    LFDEM_ASSERT_OK(list);
    ASSERT_EQ(list->size(), frames) << what;
    for (std::size_t k = 0; k < frames; ++k) {
      EXPECT_EQ((*list)[k].index, k);
      EXPECT_EQ((*list)[k].strain, 0.01 * static_cast<double>(k)) << what;
    }
    if (read) *read = counting->bytes_read() - read_before;
  };
  std::uint64_t read = 0;
  expect_listing(kFrames, "intact", &read);
  // The header (< 1 kB), 16 bytes per frame and the last frame whole.
  EXPECT_LE(read, 1024 + 16u * kFrames + record_bytes)
      << "read " << read << " of the log's " << log_bytes << " bytes";
  EXPECT_LT(read * 20, log_bytes) << "the listing read most of the log";

  // A torn tail: half a record.
  auto whole = env_->read_file(log_path);
  LFDEM_ASSERT_OK(whole);
  const std::string last_record = whole->substr(before_last);
  LFDEM_ASSERT_OK(env_->append_file(log_path, last_record.substr(0, last_record.size() / 2), true));
  expect_listing(kFrames, "torn tail");
  LFDEM_ASSERT_OK(env_->truncate_file(log_path, log_bytes));
  // A whole record of garbage that its framing does not betray (a later strain, the right
  // length) but its checksum does: the full parse decides, and leaves it out.
  std::string garbage = last_record;
  const double later = 99.0;
  std::memcpy(garbage.data() + 8, &later, sizeof later);
  garbage[garbage.size() / 2] ^= 0x5a;
  LFDEM_ASSERT_OK(env_->append_file(log_path, garbage, true));
  expect_listing(kFrames, "garbage tail");
  auto parsed = read_snapshot(*env_, dir_.path(), kFrames);
  EXPECT_FALSE(parsed.ok()) << "the garbage frame reads as a frame";
}

TEST_F(SnapshotFileTest, ResumeDropsLaterFramesThenContinuesWithoutGap) {
  auto f = open();
  for (int k = 0; k < 4; ++k) LFDEM_ASSERT_OK(f->append(make_frame(k, 3, 1)));
  LFDEM_ASSERT_OK(f->truncate_after(1.5));  // a checkpoint at strain 1.5
  EXPECT_EQ(f->frames(), 2u);
  LFDEM_ASSERT_OK(f->append(make_frame(2, 3, 1)));
  LFDEM_ASSERT_OK(f->close());
  auto again = open();
  EXPECT_EQ(again->frames(), 3u);
  EXPECT_TRUE(again->recovery_note().empty()) << again->recovery_note();
  EXPECT_EQ(again->last_strain(), 2.0);
}

TEST_F(SnapshotFileTest, AFullDiskLosesNoAcknowledgedFrame) {
  auto faulty = std::make_shared<FaultInjectionEnv>(env_);
  auto opened = SnapshotFile::open(faulty, dir_.path(), attrs_);
  LFDEM_ASSERT_OK(opened);
  auto& f = *opened;
  LFDEM_ASSERT_OK(f->append(make_frame(0, 8, 5)));
  faulty->fail_writes_no_space(kSnapshotsLogName);
  const Status s = f->append(make_frame(1, 8, 5));
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("No space"), std::string::npos) << s.to_string();
  LFDEM_ASSERT_OK(f->append(make_frame(1, 8, 5)));  // the space came back
  auto list = list_snapshots(*env_, dir_.path());
  LFDEM_ASSERT_OK(list);
  ASSERT_EQ(list->size(), 2u);
  expect_same(*read_snapshot(*env_, dir_.path(), 1), make_frame(1, 8, 5));
}

TEST_F(SnapshotFileTest, H5pyReadsTheFramesWhileTheWriterIsOpen) {
  const std::string python = LFDEM_SYSTEM_PYTHON;
  if (python.empty() || std::system((python + " -c 'import h5py' 2>/dev/null").c_str()) != 0) {
    if (std::getenv("CI")) FAIL() << "python3 with h5py is required under CI";
    GTEST_SKIP() << "python3-h5py not installed";
  }
  auto f = open();
  LFDEM_ASSERT_OK(f->append(make_frame(0, 4, 2)));
  LFDEM_ASSERT_OK(f->append(make_frame(1, 4, 2)));
  const std::string out = dir_.file("out.txt");
  const std::string cmd = python + " -c 'import sys, h5py\n"
                          "f = h5py.File(sys.argv[1], \"r\")\n"
                          "g = f[\"frames\"]\n"
                          "fr = g[\"000001\"]\n"
                          "print(g.attrs[\"count\"], fr.attrs[\"strain\"], fr[\"position\"].shape, "
                          "fr[\"position\"].attrs[\"units\"], fr[\"contact_normal\"].shape, "
                          "f.attrs[\"code_version\"], fr[\"species\"][1], fr.attrs[\"count_large\"])' " +
                          dir_.file(kSnapshotsFileName) + " > " + out + " 2>&1";
  const int rc = std::system(cmd.c_str());
  auto text = env_->read_file(out);
  EXPECT_EQ(rc, 0) << (text.ok() ? *text : "");
  EXPECT_EQ(text.ok() ? *text : "", "2 1.0 (4, 3) b'a_s' (2,) b'test' 1 2.0\n");
}

}  // namespace
}  // namespace lfdem::store
