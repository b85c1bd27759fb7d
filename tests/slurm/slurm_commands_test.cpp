// The parsing of squeue's answer, the job names, and the child-process runner of the slurm
// executor (slurm_commands.hpp), with real processes (sh, a missing program).
#include <gtest/gtest.h>

#include "lfdem/server/slurm_commands.hpp"

namespace lfdem::server {
namespace {

TEST(SlurmCommands, SqueueLinesSplitIntoFourFieldsAndOthersAreIgnored) {
  const auto jobs = parse_squeue(
      "12|lfdem-j-000001-2|RUNNING|None\n"
      "13|lfdem-j-000002-1|PENDING|BeginTime\n"
      "garbage line\n"
      "|no-id|PENDING|x\n"
      "14|a|b\n");
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].id, "12");
  EXPECT_EQ(jobs[0].name, "lfdem-j-000001-2");
  EXPECT_EQ(jobs[1].state, "PENDING");
  EXPECT_EQ(jobs[1].reason, "BeginTime");
}

TEST(SlurmCommands, SbatchParsableIdIsTheTextBeforeTheClusterOrTheNewline) {
  EXPECT_EQ(parse_sbatch_id("5678\n"), "5678");
  EXPECT_EQ(parse_sbatch_id("5679;cluster2\n"), "5679");
  EXPECT_EQ(parse_sbatch_id(""), "");
  EXPECT_EQ(parse_sbatch_id("\n5680\n"), "");
}

TEST(SlurmCommands, JobNamesRoundTripAndForeignNamesAreRejected) {
  EXPECT_EQ(slurm_job_name("j-000007", 3), "lfdem-j-000007-3");
  auto p = parse_slurm_job_name("lfdem-j-000007-3");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->first, "j-000007");
  EXPECT_EQ(p->second, 3);
  EXPECT_FALSE(parse_slurm_job_name("j.sh").has_value());
  EXPECT_FALSE(parse_slurm_job_name("lfdem-j-000007-x").has_value());
  EXPECT_FALSE(parse_slurm_job_name("lfdem-3").has_value());
}

TEST(SlurmCommands, AliveStatesAreThoseThatStillHoldOrWillGetANode) {
  for (const char* s : {"PENDING", "RUNNING", "REQUEUED", "COMPLETING", "SUSPENDED", "CONFIGURING"})
    EXPECT_TRUE(slurm_state_alive(s)) << s;
  for (const char* s : {"COMPLETED", "CANCELLED", "FAILED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY"})
    EXPECT_FALSE(slurm_state_alive(s)) << s;
  EXPECT_EQ(split_words("  --time=10   --account=a "),
            (std::vector<std::string>{"--time=10", "--account=a"}));
}

TEST(SlurmCommands, RunProcessCapturesOutputStatusMissingProgramsAndTimeouts) {
  ProcessResult r = run_process({"sh", "-c", "echo out; echo err >&2; exit 4"}, 10);
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.one_line(), "err");
  r = run_process({"no-such-program-lfdem"}, 10);
  EXPECT_TRUE(r.not_found);
  EXPECT_NE(r.exit_code, 0);
  r = run_process({"sleep", "30"}, 0.3);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.exit_code, -1);
}

}  // namespace
}  // namespace lfdem::server
