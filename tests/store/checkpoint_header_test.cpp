// The checkpoint header (store/src/checkpoint_header.hpp): damaged files are refused before
// HDF5 parses them, headerless (pre-header) files only with a recorded checksum, the worker's
// search skips what fails, and stock HDF5 tools still open the files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "checkpoint_header.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/checksum.hpp"
#include "sample_state.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using checkpoint_header::kUserBlockBytes;
using testing::sample_state;
using testing::TempDir;

// A file written by the checkpoint writer before the header existed (the old fuzz seed, 6600
// bytes, strain 0.5, two particles and one pair; fuzz/make_seeds.cpp made it).
const std::string kLegacyFile = std::string(LFDEM_STORE_TEST_DATA) + "/legacy-ckpt-00000.5000.h5";

// A message from the header check: HDF5 was never handed the bytes.
bool from_header(const Status& s) {
  return s.message().find("checkpoint header: ") != std::string::npos;
}

class CheckpointHeaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto w = write_checkpoint(*env_, dir_.path(), sample_state(1.0), spec_, "v");
    LFDEM_ASSERT_OK(w);
    written_ = *w;
    image_ = *env_->read_file(w->path);
    ASSERT_GT(image_.size(), 2 * kUserBlockBytes);
  }
  Status parse(std::string bytes) { return parse_checkpoint(std::move(bytes), "t").status(); }

  TempDir dir_;
  std::shared_ptr<Env> env_ = make_posix_env();
  const std::string spec_ = R"({"strain": 3})";
  CheckpointWritten written_;
  std::string image_;
};

TEST_F(CheckpointHeaderTest, HeaderSitsInTheUserBlockBeforeTheHdf5Superblock) {
  EXPECT_EQ(image_.substr(0, 8), "LFDEMCKP");
  EXPECT_EQ(image_.substr(kUserBlockBytes, 8), checkpoint_header::kHdf5Signature);
  auto kind = checkpoint_header::check(image_);
  LFDEM_ASSERT_OK(kind);
  EXPECT_EQ(*kind, checkpoint_header::ImageKind::kSealed);
  LFDEM_ASSERT_OK(parse(image_));
}

TEST_F(CheckpointHeaderTest, EveryFlippedByteOfTheHdf5PartFailsTheHeaderChecksum) {
  for (std::size_t i = kUserBlockBytes; i < image_.size(); ++i) {
    std::string bytes = image_;
    bytes[i] = static_cast<char>(bytes[i] ^ (1 << (i % 8)));
    const Status s = parse(std::move(bytes));
    ASSERT_EQ(s.code(), ErrorCode::kCorruption) << "byte " << i;
    ASSERT_NE(s.message().find("checkpoint header: checksum of bytes 512.."), std::string::npos)
        << "byte " << i << ": " << s.to_string();
  }
}

TEST_F(CheckpointHeaderTest, DamagedHeaderFieldsAreNamed) {
  auto with = [&](std::size_t at, char v) {
    std::string b = image_;
    b[at] = v;
    return parse(std::move(b));
  };
  EXPECT_NE(with(0, 'X').message().find("missing"), std::string::npos);
  EXPECT_NE(with(8, 9).message().find("version 9"), std::string::npos);
  EXPECT_NE(with(13, 4).message().find("user block of 1024 bytes"), std::string::npos);
  EXPECT_NE(with(100, 1).message().find("byte 100 of the padding"), std::string::npos);
  const Status sum = with(24, static_cast<char>(image_[24] ^ 0x80));
  EXPECT_TRUE(from_header(sum) && sum.message().find("checksum") != std::string::npos)
      << sum.to_string();
}

TEST_F(CheckpointHeaderTest, TruncatedOrGrownFilesFailTheLengthBeforeHdf5) {
  for (std::size_t n : {std::size_t{0}, std::size_t{7}, std::size_t{100}, kUserBlockBytes - 1}) {
    const Status s = parse(image_.substr(0, n));
    EXPECT_EQ(s.code(), ErrorCode::kCorruption) << n;
    EXPECT_NE(s.message().find("shorter than the 512-byte header"), std::string::npos)
        << n << ": " << s.to_string();
  }
  for (std::size_t n : {kUserBlockBytes, kUserBlockBytes + 8, image_.size() / 2,
                        image_.size() - 1}) {
    const Status s = parse(image_.substr(0, n));
    EXPECT_EQ(s.code(), ErrorCode::kCorruption) << n;
    EXPECT_NE(s.message().find("length says " + std::to_string(image_.size()) +
                               " bytes, the file has " + std::to_string(n)),
              std::string::npos)
        << n << ": " << s.to_string();
  }
  EXPECT_NE(parse(image_ + '\0').message().find("length says"), std::string::npos);
  // On disk, read_checkpoint says the same with the path in front.
  LFDEM_ASSERT_OK(env_->write_file(written_.path, image_.substr(0, image_.size() - 10)));
  const Status disk = read_checkpoint(*env_, written_.path).status();
  EXPECT_EQ(disk.message().rfind(written_.path + ": checkpoint header: length says", 0), 0u)
      << disk.to_string();
}

TEST_F(CheckpointHeaderTest, AWrongLengthFieldIsRefused) {
  for (std::size_t len : {image_.size() - 1, image_.size() + 1, std::size_t{1} << 40}) {
    std::string b = image_;
    for (int k = 0; k < 8; ++k) b[16 + k] = static_cast<char>((len >> (8 * k)) & 0xff);
    const Status s = parse(std::move(b));
    EXPECT_NE(s.message().find("length says " + std::to_string(len)), std::string::npos)
        << s.to_string();
  }
}

// The HDF5 reader still checks what it parses: the content checksum catches a changed value
// that HDF5 itself reads without complaint (only reachable past the header by the fuzz target).
TEST_F(CheckpointHeaderTest, ContentChecksumStillGuardsTheHdf5Part) {
  const EngineState st = sample_state(1.0);
  const std::string needle(reinterpret_cast<const char*>(&st.positions[4]), sizeof(double));
  const std::size_t at = image_.find(needle);
  ASSERT_NE(at, std::string::npos);
  std::string b = image_;
  b[at + 3] ^= 0x10;
  const Status s = parse_checkpoint_hdf5_unverified(b, "t").status();
  EXPECT_NE(s.message().find("content checksum mismatch"), std::string::npos) << s.to_string();
}

TEST_F(CheckpointHeaderTest, LegacyFileIsReadOnlyWithItsRecordedChecksum) {
  auto bytes = env_->read_file(kLegacyFile);
  LFDEM_ASSERT_OK(bytes);
  ASSERT_EQ(bytes->substr(0, 8), checkpoint_header::kHdf5Signature);
  const std::string recorded = fnv1a64_hex(*bytes);

  auto ok = read_checkpoint(*env_, kLegacyFile, recorded);
  LFDEM_ASSERT_OK(ok);
  EXPECT_EQ(ok->strain, 0.5);
  EXPECT_EQ(ok->state.radii, (std::vector<double>{1.0, 1.4}));
  EXPECT_EQ(ok->state.pair_i.size(), 1u);

  const Status unrecorded = read_checkpoint(*env_, kLegacyFile).status();
  EXPECT_EQ(unrecorded.code(), ErrorCode::kCorruption);
  EXPECT_NE(unrecorded.message().find("no checkpoint header"), std::string::npos)
      << unrecorded.to_string();
  EXPECT_NE(unrecorded.message().find("no checksum recorded"), std::string::npos);

  const Status other = read_checkpoint(*env_, kLegacyFile, written_.checksum).status();
  EXPECT_NE(other.message().find("recorded " + written_.checksum), std::string::npos)
      << other.to_string();

  // Through the job store's search: a record with its checksum resumes from it.
  const CheckpointRecord rec{"j-000001", 0.5, "legacy-ckpt-00000.5000.h5", "", bytes->size(),
                             recorded};
  CheckpointSearch found =
      load_latest_good_checkpoint(*env_, {rec}, std::string(LFDEM_STORE_TEST_DATA));
  ASSERT_TRUE(found.record.has_value());
  EXPECT_EQ(found.data->state.output_index, 6u);
}

// The image fuzz/checkpoint_hdf5 found (a mutation of the headerless seed) on which libhdf5's
// H5C_protect asks malloc for 0x1a800000000 bytes (about 1.8 TB): the reader refuses it before
// HDF5 both as it is and behind the header of a real checkpoint whose HDF5 part it replaced.
TEST_F(CheckpointHeaderTest, ImageThatMakesHdf5AllocateTerabytesNeverReachesHdf5) {
  auto oom = env_->read_file(std::string(LFDEM_STORE_TEST_DATA) + "/hdf5-oom-image.bin");
  LFDEM_ASSERT_OK(oom);
  const Status bare = parse(*oom);
  EXPECT_NE(bare.message().find("no checkpoint header"), std::string::npos) << bare.to_string();

  std::string sealed = image_.substr(0, kUserBlockBytes) + *oom;
  const std::uint64_t len = sealed.size();
  for (int k = 0; k < 8; ++k) sealed[16 + k] = static_cast<char>((len >> (8 * k)) & 0xff);
  const Status behind = parse(sealed);
  EXPECT_NE(behind.message().find("checkpoint header: checksum"), std::string::npos)
      << behind.to_string();
}

// `lfdem worker` picks the newest checkpoint of its directory that verifies: a newest file with
// one damaged byte, and a newer headerless one that nothing vouches for, are both skipped.
TEST_F(CheckpointHeaderTest, WorkerSearchSkipsDamagedAndHeaderlessNewerFiles) {
  for (double s : {2.0, 3.0}) LFDEM_ASSERT_OK(write_checkpoint(*env_, dir_.path(), sample_state(s), spec_, "v"));
  const std::string newest = dir_.file(checkpoint_file_name(3.0));
  std::string b = *env_->read_file(newest);
  b[kUserBlockBytes + (b.size() - kUserBlockBytes) / 2] ^= 0x04;
  LFDEM_ASSERT_OK(env_->write_file(newest, b));
  LFDEM_ASSERT_OK(env_->write_file(dir_.file(checkpoint_file_name(4.0)), *env_->read_file(kLegacyFile)));

  auto found = load_latest_good_checkpoint_in_dir(*env_, dir_.path());
  LFDEM_ASSERT_OK(found);
  ASSERT_TRUE(found->record.has_value());
  EXPECT_EQ(found->record->file, checkpoint_file_name(2.0));
  testing::expect_same(sample_state(2.0), found->data->state);
  ASSERT_EQ(found->skipped.size(), 2u);
  EXPECT_EQ(found->skipped[0].record.file, checkpoint_file_name(4.0));
  EXPECT_NE(found->skipped[0].why.message().find("no checkpoint header"), std::string::npos)
      << found->skipped[0].why.to_string();
  EXPECT_EQ(found->skipped[1].record.file, checkpoint_file_name(3.0));
  EXPECT_NE(found->skipped[1].why.message().find("checkpoint header: checksum"), std::string::npos)
      << found->skipped[1].why.to_string();
}

// HDF5 skips the user block: h5py (Debian's python3-h5py) and h5dump open a checkpoint.
TEST_F(CheckpointHeaderTest, H5pyAndH5dumpOpenACheckpoint) {
  const bool ci = std::getenv("CI") != nullptr;
  const std::string python = LFDEM_SYSTEM_PYTHON, h5dump = LFDEM_H5DUMP;
  const std::string out = dir_.file("out.txt");
  auto run = [&](const std::string& cmd) {
    const int rc = std::system((cmd + " > " + out + " 2>&1").c_str());
    auto text = env_->read_file(out);
    return std::make_pair(rc, text.ok() ? *text : std::string());
  };
  if (python.empty() || run(python + " -c 'import h5py'").first != 0) {
    if (ci) FAIL() << "python3 with h5py is required under CI";
    GTEST_SKIP() << "python3-h5py not installed";
  }
  auto [rc, text] = run(python + " -c 'import sys, h5py\n"
                        "f = h5py.File(sys.argv[1], \"r\")\n"
                        "print(f.userblock_size, f.attrs[\"strain\"], f[\"positions\"].shape)' " +
                        written_.path);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_EQ(text, "512 1.0 (5, 3)\n");
  if (h5dump.empty()) {
    if (ci) FAIL() << "h5dump is required under CI";
    GTEST_SKIP() << "h5dump not installed";
  }
  auto [rc2, text2] = run(h5dump + " -B -a /strain " + written_.path);
  EXPECT_EQ(rc2, 0) << text2;
  EXPECT_NE(text2.find("USERBLOCK_SIZE 512"), std::string::npos) << text2;
  EXPECT_NE(text2.find("(0): 1"), std::string::npos) << text2;
}

}  // namespace
}  // namespace lfdem::store
