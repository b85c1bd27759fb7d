// PosixEnv primitives and the fault-injecting wrapper.
#include "lfdem/store/env.hpp"

#include <gtest/gtest.h>

#include "lfdem/store/checksum.hpp"
#include "lfdem/store/fault_env.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

TEST(PosixEnv, FilesAndDirectories) {
  TempDir dir;
  auto env = make_posix_env();
  const std::string sub = dir.path() + "/a/b/c";
  LFDEM_ASSERT_OK(env->create_dirs(sub));
  LFDEM_ASSERT_OK(env->create_dirs(sub));  // idempotent
  LFDEM_ASSERT_OK(env->write_file_atomic(sub + "/x", "first"));
  LFDEM_ASSERT_OK(env->write_file_atomic(sub + "/x", "second"));
  EXPECT_EQ(*env->read_file(sub + "/x"), "second");
  EXPECT_FALSE(env->file_exists(sub + "/x.tmp"));
  LFDEM_ASSERT_OK(env->append_file(sub + "/log", "ab", true));
  LFDEM_ASSERT_OK(env->append_file(sub + "/log", "cd", false));
  EXPECT_EQ(*env->file_size(sub + "/log"), 4u);
  LFDEM_ASSERT_OK(env->truncate_file(sub + "/log", 3));
  EXPECT_EQ(*env->read_file(sub + "/log"), "abc");
  auto names = env->list_dir(sub);
  LFDEM_ASSERT_OK(names);
  EXPECT_EQ(*names, (std::vector<std::string>{"log", "x"}));
  LFDEM_ASSERT_OK(env->remove_file(sub + "/x"));
  LFDEM_ASSERT_OK(env->remove_file(sub + "/x"));  // already gone is fine
  EXPECT_EQ(env->read_file(sub + "/x").status().code(), ErrorCode::kNotFound);
  EXPECT_EQ(env->list_dir(sub + "/none").status().code(), ErrorCode::kNotFound);
}

TEST(PosixEnv, PathsAndTime) {
  EXPECT_EQ(join_path("/a/", "b"), "/a/b");
  EXPECT_EQ(join_path("/a", "b"), "/a/b");
  EXPECT_EQ(parent_dir("/a/b/c.h5"), "/a/b");
  EXPECT_EQ(parent_dir("c.h5"), ".");
  EXPECT_EQ(parent_dir("/c"), "/");
  EXPECT_EQ(format_utc(std::chrono::system_clock::time_point{}), "1970-01-01T00:00:00.000Z");
}

TEST(Checksum, SingleByteChangesAlwaysShow) {
  EXPECT_EQ(fnv1a64_hex(""), "fnv1a64:cbf29ce484222325");
  EXPECT_EQ(fnv1a64("b", fnv1a64("a")), fnv1a64("ab"));
  std::string s(256, 'q');
  const auto base = fnv1a64(s);
  for (std::size_t i = 0; i < s.size(); ++i) {
    std::string t = s;
    t[i] = static_cast<char>(t[i] ^ 1);
    EXPECT_NE(fnv1a64(t), base) << i;
  }
}

TEST(FaultInjectionEnv, FailsOnlyWhatItIsTold) {
  TempDir dir;
  FaultInjectionEnv env(make_posix_env());
  const std::string p = dir.file("ckpt-1.h5");
  LFDEM_ASSERT_OK(env.write_file_atomic(p, "old"));
  env.fail_renames("ckpt-", 1);
  EXPECT_EQ(env.write_file_atomic(p, "new").code(), ErrorCode::kIoError);
  EXPECT_EQ(*env.read_file(p), "old");
  EXPECT_FALSE(env.file_exists(p + ".tmp"));
  LFDEM_ASSERT_OK(env.write_file_atomic(p, "new"));  // only one failure was asked for
  EXPECT_EQ(*env.read_file(p), "new");
  env.fail_appends("log", 2);
  EXPECT_FALSE(env.append_file(dir.file("log"), "x", true).ok());
  EXPECT_FALSE(env.append_file(dir.file("log"), "x", true).ok());
  LFDEM_ASSERT_OK(env.append_file(dir.file("log"), "x", true));
  env.truncate_next_write("other", 2);
  LFDEM_ASSERT_OK(env.write_file(dir.file("keep"), "intact"));
  LFDEM_ASSERT_OK(env.write_file(dir.file("other"), "abcdef"));
  EXPECT_EQ(*env.read_file(dir.file("keep")), "intact");
  EXPECT_EQ(*env.read_file(dir.file("other")), "ab");
  EXPECT_EQ(env.renames_failed(), 1);
  EXPECT_EQ(env.writes_truncated(), 1);
}

}  // namespace
}  // namespace lfdem::store
