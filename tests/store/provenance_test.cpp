// The provenance attributes (file_attributes.hpp) on a checkpoint, results.h5 and snapshots.h5:
// written, read back, replaced, and absent from a file written without them.
#include <gtest/gtest.h>

#include <map>

#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/results_file.hpp"
#include "lfdem/store/snapshot_file.hpp"
#include "sample_state.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::sample_state;
using testing::TempDir;

FileAttributes provenance(const std::string& finished) {
  return {{"code_version", "0.1.0+abc"}, {"job_id", "j-000007"}, {"spec_hash", "0123456789abcdef"},
          {"host", "node1"},            {"executor", "local"}, {"started_at", "2026-12-23T22:00:00Z"},
          {"finished_at", finished}};
}

std::map<std::string, std::string> as_map(const FileAttributes& a) { return {a.begin(), a.end()}; }

TEST(Provenance, ACheckpointKeepsItOutsideTheContentChecksum) {
  TempDir dir;
  auto env = make_posix_env();
  const std::string spec = R"({"strain": 3, "control": {"stress": 10}})";
  auto w = write_checkpoint(*env, dir.path(), sample_state(1.0), spec, "0.1.0+abc",
                            provenance("2026-12-23T22:05:00Z"));
  ASSERT_TRUE(w.ok()) << w.status().to_string();
  auto back = read_checkpoint(*env, w->path, w->checksum);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->code_version, "0.1.0+abc");
  FileAttributes without_version = provenance("2026-12-23T22:05:00Z");
  without_version.erase(without_version.begin());
  EXPECT_EQ(back->provenance, without_version);
  auto read = read_provenance(w->path);
  ASSERT_TRUE(read.ok()) << read.status().to_string();
  EXPECT_EQ(*read, provenance("2026-12-23T22:05:00Z"));  // in kProvenanceNames order

  // Written without: it reads, with no provenance but the code version.
  TempDir other;
  auto plain = write_checkpoint(*env, other.path(), sample_state(1.0), spec, "0.1.0");
  ASSERT_TRUE(plain.ok());
  auto plain_back = read_checkpoint(*env, plain->path, plain->checksum);
  ASSERT_TRUE(plain_back.ok()) << plain_back.status().to_string();
  EXPECT_TRUE(plain_back->provenance.empty());
  EXPECT_EQ(as_map(*read_provenance(plain->path)), (std::map<std::string, std::string>{{"code_version", "0.1.0"}}));
  EXPECT_EQ(read_provenance(other.file("none.h5")).status().code(), ErrorCode::kNotFound);
}

TEST(Provenance, ResultsAndSnapshotsTakeItAndReplaceFinishedAt) {
  TempDir dir;
  auto env = make_posix_env();
  {
    auto results = ResultsFile::open(env, dir.path(), "{}");
    ASSERT_TRUE(results.ok()) << results.status().to_string();
    ASSERT_TRUE((*results)->set_attributes(provenance("")).ok());
    ASSERT_TRUE((*results)->set_attributes(provenance("2026-12-23T22:09:00Z")).ok());
    ASSERT_TRUE((*results)->close().ok());
  }
  auto r = read_provenance(dir.file("results.h5"));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r, provenance("2026-12-23T22:09:00Z"));
  {
    auto snaps = SnapshotFile::open(env, dir.path(), {{"spec", "{}"}});
    ASSERT_TRUE(snaps.ok()) << snaps.status().to_string();
    ASSERT_TRUE((*snaps)->set_attributes(provenance("x")).ok());
    ASSERT_TRUE((*snaps)->close().ok());
  }
  auto s = read_provenance(dir.file("snapshots.h5"));
  ASSERT_TRUE(s.ok()) << s.status().to_string();
  EXPECT_EQ(as_map(*s)["finished_at"], "x");
  EXPECT_EQ(s->size(), std::size(kProvenanceNames));
}

}  // namespace
}  // namespace lfdem::store
