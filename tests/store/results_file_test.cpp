// ResultsFile: append/truncate/read, crash recovery from the log, h5dump readability.
#include "lfdem/store/results_file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "lfdem/store/fault_env.hpp"
#include "lfdem/store/layout.hpp"
#include "results_log.hpp"
#include "test_util.hpp"

namespace lfdem::store {
namespace {

using testing::TempDir;

Sample row(double strain) {
  Sample s;
  for (const SampleColumn& c : sample_columns()) s.*c.member = strain * 100 + (&c - &sample_columns()[0]);
  s.strain = strain;
  s.eta_r = 10 + strain;
  return s;
}

std::vector<Sample> rows(int from, int to) {  // strains from/100 .. (to-1)/100
  std::vector<Sample> out;
  for (int i = from; i < to; ++i) out.push_back(row(i / 100.0));
  return out;
}

void expect_rows(const std::vector<Sample>& got, const std::vector<Sample>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    for (const SampleColumn& c : sample_columns())
      EXPECT_EQ(got[i].*c.member, want[i].*c.member) << "row " << i << " column " << c.name;
}

class ResultsFileTest : public ::testing::Test {
 protected:
  std::unique_ptr<ResultsFile> open_file() {
    auto f = ResultsFile::open(env_, dir_.path() + "/jobs/j-000001", spec_);
    EXPECT_TRUE(f.ok()) << f.status().to_string();
    return f.ok() ? std::move(*f) : nullptr;
  }
  std::string jdir() const { return dir_.path() + "/jobs/j-000001"; }

  TempDir dir_;
  std::shared_ptr<FaultInjectionEnv> env_ = std::make_shared<FaultInjectionEnv>(make_posix_env());
  const std::string spec_ = R"({"strain": 1})";
};

TEST_F(ResultsFileTest, AppendReadTruncate) {
  auto f = open_file();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->recovery().rebuilt_h5);  // a new file is "rebuilt" from an empty log
  EXPECT_EQ(f->recovery().rows_replayed, 0u);
  LFDEM_ASSERT_OK(f->append(rows(0, 4)));
  LFDEM_ASSERT_OK(f->append(rows(4, 10)));
  EXPECT_EQ(f->rows(), 10u);
  EXPECT_EQ(f->last_strain(), 0.09);
  auto all = f->read();
  LFDEM_ASSERT_OK(all);
  expect_rows(*all, rows(0, 10));
  auto tail = f->read(0.05);
  LFDEM_ASSERT_OK(tail);
  expect_rows(*tail, rows(5, 10));

  // Duplicates and reordering are refused, and nothing of the batch is written.
  EXPECT_EQ(f->append({row(0.10), row(0.09)}).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(f->append({row(0.09)}).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(f->rows(), 10u);

  // Resume from a checkpoint at 0.045: rows 0.05.. are dropped and written again.
  LFDEM_ASSERT_OK(f->truncate_after(0.045));
  EXPECT_EQ(f->rows(), 5u);
  LFDEM_ASSERT_OK(f->append(rows(5, 12)));
  expect_rows(*f->read(), rows(0, 12));
  auto from_log = read_timeseries(*env_, jdir());
  LFDEM_ASSERT_OK(from_log);
  expect_rows(*from_log, rows(0, 12));
  expect_rows(*read_timeseries(*env_, jdir(), 0.1), rows(10, 12));
  LFDEM_ASSERT_OK(f->truncate_rows(11));  // as a resume at output_index 11 would
  EXPECT_EQ(f->last_strain(), 0.10);
  LFDEM_ASSERT_OK(f->append(rows(11, 12)));
  LFDEM_ASSERT_OK(f->truncate_after(100));  // nothing after it: no-op
  EXPECT_EQ(f->rows(), 12u);
  LFDEM_ASSERT_OK(f->close());
  EXPECT_EQ(f->append(rows(12, 13)).code(), ErrorCode::kConflict);

  auto again = open_file();
  ASSERT_TRUE(again);
  EXPECT_FALSE(again->recovery().rebuilt_h5);
  EXPECT_TRUE(again->recovery().note.empty()) << again->recovery().note;
  expect_rows(*again->read(), rows(0, 12));
}

// A results.log written by an older build, whose columns are fewer than this build's (a
// column appended since): its rows are read with the missing columns NaN, the job resumes
// (the log rewritten in this build's columns, no row lost) and its download copy is made. A log
// with a column this build lacks is refused, naming the column, and left as it was.
TEST_F(ResultsFileTest, AnOlderBuildsLogIsReadResumedAndCopied) {
  const std::vector<std::string> now = results_log::current_columns();
  ASSERT_GE(now.size(), 3u);
  const std::vector<std::string> old(now.begin(), now.end() - 2);  // the last two added since
  std::vector<double> values;
  for (const Sample& s : rows(0, 5))
    for (std::size_t c = 0; c < old.size(); ++c) values.push_back(s.*sample_columns()[c].member);
  LFDEM_ASSERT_OK(env_->create_dirs(jdir()));
  LFDEM_ASSERT_OK(env_->write_file_atomic(jdir() + "/results.log", results_log::encode_header(old) +
                                                                       results_log::encode_records(values, old.size())));
  auto read = read_timeseries(*env_, jdir());
  LFDEM_ASSERT_OK(read);
  ASSERT_EQ(read->size(), 5u);
  const SampleColumn& last = sample_columns().back();
  for (std::size_t r = 0; r < 5; ++r) {
    EXPECT_EQ((*read)[r].strain, r / 100.0);
    EXPECT_TRUE(std::isnan((*read)[r].*last.member)) << "row " << r;
  }
  const std::string copy = dir_.path() + "/copy.h5";
  LFDEM_ASSERT_OK(write_results_copy(env_, jdir(), spec_, copy));
  EXPECT_TRUE(env_->file_exists(copy));

  auto f = open_file();
  ASSERT_TRUE(f);
  EXPECT_NE(f->recovery().note.find("rewritten in this build's columns"), std::string::npos)
      << f->recovery().note;
  EXPECT_EQ(f->rows(), 5u);
  LFDEM_ASSERT_OK(f->append(rows(5, 8)));
  auto all = f->read();
  LFDEM_ASSERT_OK(all);
  ASSERT_EQ(all->size(), 8u);
  for (std::size_t r = 0; r < 8; ++r) {
    EXPECT_EQ((*all)[r].strain, r / 100.0);
    EXPECT_EQ(std::isnan((*all)[r].*last.member), r < 5) << "row " << r;
  }
  LFDEM_ASSERT_OK(f->close());

  std::vector<std::string> future = now;
  future.push_back("a_column_from_a_later_build");
  LFDEM_ASSERT_OK(env_->create_dirs(dir_.path() + "/jobs/j-000002"));
  const std::string bytes = results_log::encode_header(future);
  LFDEM_ASSERT_OK(env_->write_file_atomic(dir_.path() + "/jobs/j-000002/results.log", bytes));
  auto refused = ResultsFile::open(env_, dir_.path() + "/jobs/j-000002", spec_);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), ErrorCode::kConflict);
  EXPECT_NE(refused.status().message().find("a_column_from_a_later_build"), std::string::npos);
  auto kept = env_->read_file(dir_.path() + "/jobs/j-000002/results.log");
  LFDEM_ASSERT_OK(kept);
  EXPECT_EQ(*kept, bytes);
}

TEST_F(ResultsFileTest, NoLogMeansNoRows) {
  auto r = read_timeseries(*env_, jdir());
  LFDEM_ASSERT_OK(r);
  EXPECT_TRUE(r->empty());
}

// A writer killed without closing: every acknowledged row is there after reopen.
TEST_F(ResultsFileTest, KilledWriterLosesNoAcknowledgedRow) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    auto f = ResultsFile::open(make_posix_env(), jdir(), spec_);
    if (!f.ok()) ::_exit(2);
    for (int i = 0; i < 50; i += 5)
      if (!(*f)->append(rows(i, i + 5)).ok()) ::_exit(3);
    ::_exit(0);  // like kill -9: no close, no destructors
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(env_->file_exists(jdir() + "/results.h5.open"));

  auto f = open_file();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->recovery().rebuilt_h5);
  EXPECT_EQ(f->recovery().rows_replayed, 50u);
  expect_rows(*f->read(), rows(0, 50));
  LFDEM_ASSERT_OK(f->close());
  EXPECT_FALSE(env_->file_exists(jdir() + "/results.h5.open"));
}

TEST_F(ResultsFileTest, TornLogTailAndDamagedH5AreRepaired) {
  {
    auto f = open_file();
    ASSERT_TRUE(f);
    LFDEM_ASSERT_OK(f->append(rows(0, 20)));
  }
  // The destructor closed cleanly; now damage both files as a crash mid-write might, and put
  // back the open-marker that such a crash would have left.
  const std::string log = jdir() + "/results.log", h5 = jdir() + "/results.h5";
  LFDEM_ASSERT_OK(env_->append_file(log, std::string(100, '\x5a'), true));
  std::string bytes = *env_->read_file(h5);
  for (std::size_t i = 0; i < bytes.size(); i += 3) bytes[i] = '\xff';
  LFDEM_ASSERT_OK(env_->write_file(h5, bytes));
  LFDEM_ASSERT_OK(env_->write_file(h5 + ".open", "x"));

  auto f = open_file();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->recovery().log_bytes_dropped, 100u);
  EXPECT_TRUE(f->recovery().rebuilt_h5);
  expect_rows(*f->read(), rows(0, 20));
  LFDEM_ASSERT_OK(f->append(rows(20, 25)));
  expect_rows(*read_timeseries(*env_, jdir()), rows(0, 25));
}

TEST_F(ResultsFileTest, DeletedH5IsRebuiltFromLog) {
  {
    auto f = open_file();
    ASSERT_TRUE(f);
    LFDEM_ASSERT_OK(f->append(rows(0, 7)));
    LFDEM_ASSERT_OK(f->close());
  }
  LFDEM_ASSERT_OK(env_->remove_file(jdir() + "/results.h5"));
  auto f = open_file();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->recovery().rebuilt_h5);
  expect_rows(*f->read(), rows(0, 7));
}

TEST_F(ResultsFileTest, FailedLogAppendIsNotAcknowledgedAndLeavesNoGarbage) {
  auto f = open_file();
  ASSERT_TRUE(f);
  LFDEM_ASSERT_OK(f->append(rows(0, 3)));
  env_->fail_appends("results.log", 1);
  EXPECT_EQ(f->append(rows(3, 6)).code(), ErrorCode::kIoError);
  EXPECT_EQ(f->rows(), 3u);
  LFDEM_ASSERT_OK(f->append(rows(3, 6)));  // the retry goes through
  LFDEM_ASSERT_OK(f->close());
  auto again = open_file();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->recovery().log_bytes_dropped, 0u);
  expect_rows(*again->read(), rows(0, 6));
}

// Stock h5dump reads the file, with units, both while the writer has it open and after.
TEST_F(ResultsFileTest, ReadableWithH5dump) {
  const std::string h5dump = LFDEM_H5DUMP;
  if (h5dump.empty()) GTEST_SKIP() << "h5dump not installed";
  auto f = open_file();
  ASSERT_TRUE(f);
  LFDEM_ASSERT_OK(f->append(rows(0, 3)));
  auto run = [&](const std::string& args) {
    const std::string out = dir_.file("dump.txt");
    const std::string cmd = h5dump + " " + args + " " + jdir() + "/results.h5 > " + out + " 2>&1";
    const int rc = std::system(cmd.c_str());
    auto text = env_->read_file(out);
    return std::make_pair(rc, text.ok() ? *text : std::string());
  };
  auto [rc, text] = run("-d /timeseries/strain -a /timeseries/eta_r/units -a /timeseries/rows");
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("0.01, 0.02"), std::string::npos) << text;
  EXPECT_NE(text.find("\"1\""), std::string::npos) << text;
  LFDEM_ASSERT_OK(f->close());
  auto [rc2, text2] = run("-a /timeseries/msd_y_small/units -a /spec");
  EXPECT_EQ(rc2, 0) << text2;
  EXPECT_NE(text2.find("a_s^2"), std::string::npos) << text2;
  EXPECT_NE(text2.find("strain"), std::string::npos) << text2;
}

}  // namespace
}  // namespace lfdem::store
