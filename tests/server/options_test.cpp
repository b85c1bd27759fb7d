// lfdemd's command line (CLI11, server/src/daemon/options.cpp): --help lists every flag with its
// default, each bad value is refused with an error naming the flag, and the rules between flags
// still hold after the parse. Pure parsing, plus the real lfdemd for --help and exit statuses.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "lfdem/server/options.hpp"

namespace lfdem::server {
namespace {

using Args = std::vector<std::string>;

TEST(FlagsCli, HelpListsEveryFlagWithItsDefault) {
  const std::string help = usage_text();
  for (const char* flag :
       {"--data-dir", "--listen", "--workers", "--token-file", "--allow-remote", "--http-threads",
        "--max-connections", "--max-watchers", "--max-body-bytes", "--read-timeout",
        "--write-timeout", "--header-timeout", "--max-connections-per-client",
        "--progress-interval", "--port-file", "--config-root", "--tls-cert", "--tls-key",
        "--executor", "--slurm-partition", "--slurm-max-jobs", "--slurm-sbatch-args",
        "--slurm-poll-seconds", "--slurm-worker", "--slurm-max-resubmits", "--allowed-host",
        "--threads-per-job"})
    EXPECT_NE(help.find(flag), std::string::npos) << flag << " missing from:\n" << help;
  // Defaults shown are the struct's.
  for (const char* shown : {"./lfdem-data", "127.0.0.1:8080", "=16", "=256", "=8", "=1048576",
                            "=local"})
    EXPECT_NE(help.find(shown), std::string::npos) << shown << " missing from:\n" << help;
  EXPECT_TRUE(parse_flags({"--help"}).help);
  EXPECT_TRUE(parse_flags({"-h"}).help);
}

TEST(FlagsCli, EveryBadValueNamesItsFlag) {
  struct Case {
    Args args;
    std::string says;
  };
  const Case cases[] = {
      {{"--workers", "-1"}, "--workers: needs an integer in [0, 1024]"},
      {{"--workers", "two"}, "--workers"},
      {{"--threads-per-job", "0"}, "--threads-per-job"},
      {{"--threads-per-job", "65"}, "--threads-per-job"},
      {{"--listen", "nonsense"}, "--listen: needs HOST:PORT"},
      {{"--listen", "127.0.0.1:70000"}, "--listen"},
      {{"--http-threads", "1"}, "--http-threads: needs an integer >= 2"},
      {{"--max-connections", "x"}, "--max-connections"},
      {{"--max-watchers", "-2"}, "--max-watchers: needs an integer >= 0"},
      {{"--max-body-bytes", "100"}, "--max-body-bytes: needs an integer >= 1024"},
      {{"--read-timeout", "0"}, "--read-timeout: needs seconds >= 1"},
      {{"--write-timeout", "soon"}, "--write-timeout"},
      {{"--header-timeout", "0"}, "--header-timeout: needs seconds >= 1"},
      {{"--max-connections-per-client", "0"}, "--max-connections-per-client: needs an integer >= 1"},
      {{"--progress-interval", "-1"}, "--progress-interval: needs seconds >= 0"},
      {{"--progress-interval", "nan"}, "--progress-interval"},
      {{"--data-dir", ""}, "--data-dir: needs a directory"},
      {{"--token-file", ""}, "--token-file"},
      {{"--config-root", ""}, "--config-root: needs a directory"},
      {{"--tls-cert", ""}, "--tls-cert: needs a PEM file"},
      {{"--executor", "cloud"}, "--executor"},
      {{"--slurm-max-jobs", "0"}, "--slurm-max-jobs: needs an integer >= 1"},
      {{"--slurm-poll-seconds", "0.1"}, "--slurm-poll-seconds: needs seconds >= 0.2"},
      {{"--slurm-max-resubmits", "-1"}, "--slurm-max-resubmits"},
      {{"--slurm-worker", ""}, "--slurm-worker"},
      {{"--allowed-host", "evil.example/x"}, "--allowed-host: needs a host name"},
      {{"--allowed-host", ""}, "--allowed-host"},
      {{"--workers"}, "--workers"},
      {{"--bogus"}, "--bogus"},
      {{"--tls-cert", "c.pem"}, "--tls-cert and --tls-key go together"},
      {{"--max-connections", "4", "--http-threads", "8", "--max-watchers", "2"},
       "--max-connections must be at least"},
  };
  for (const Case& c : cases) {
    const ParseOutcome r = parse_flags(c.args);
    EXPECT_NE(r.error.find(c.says), std::string::npos) << c.args[0] << " -> '" << r.error << "'";
  }
}

// As with the hand-written parser before CLI11: a repeated flag takes its last value (the test
// harness and wrapper scripts append to a default command line), and each value is checked.
TEST(FlagsCli, ARepeatedFlagTakesItsLastValue) {
  const ParseOutcome r = parse_flags({"--workers", "2", "--listen", "127.0.0.1:0", "--workers",
                                      "3", "--listen", "127.0.0.1:9000"});
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.options.workers, 3);
  EXPECT_EQ(r.options.port, 9000);
  EXPECT_NE(parse_flags({"--workers", "-1", "--workers", "3"}).error.find("--workers"),
            std::string::npos);
}

TEST(FlagsCli, AllowedHostIsRepeatableAndTheListenAddressIsServed) {
  const ParseOutcome r =
      parse_flags({"--allowed-host", "a.example", "--listen", "127.0.0.5:0", "--allowed-host", "b"});
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.options.allowed_hosts, (std::vector<std::string>{"a.example", "b"}));
  EXPECT_EQ(served_host_names(r.options), (std::vector<std::string>{"a.example", "b", "127.0.0.5"}));
}

TEST(FlagsCli, ValuesReachTheirFields) {
  const ParseOutcome r = parse_flags(
      {"--listen", "[::1]:0", "--max-body-bytes", "4096", "--progress-interval", "0.25",
       "--executor", "slurm", "--slurm-partition", "debug", "--slurm-max-jobs", "7",
       "--slurm-sbatch-args", "--time=1:00 --mem=1G", "--slurm-poll-seconds", "0.5",
       "--slurm-max-resubmits", "0", "--tls-cert", "c.pem", "--tls-key", "k.pem",
       "--config-root", "/confs", "--port-file", "p", "--header-timeout", "3",
       "--max-connections-per-client", "5", "--threads-per-job", "2"});
  ASSERT_TRUE(r.error.empty()) << r.error;
  const ServerOptions& o = r.options;
  EXPECT_EQ(o.host, "::1");
  EXPECT_EQ(o.port, 0);
  EXPECT_EQ(o.max_body_bytes, 4096u);
  EXPECT_DOUBLE_EQ(o.progress_interval_s, 0.25);
  EXPECT_EQ(o.executor, "slurm");
  EXPECT_EQ(o.slurm.partition, "debug");
  EXPECT_EQ(o.slurm.max_jobs, 7);
  EXPECT_EQ(o.slurm.sbatch_args, "--time=1:00 --mem=1G");
  EXPECT_DOUBLE_EQ(o.slurm.poll_seconds, 0.5);
  EXPECT_EQ(o.slurm.max_lost, 0);
  EXPECT_EQ(o.tls_cert, "c.pem");
  EXPECT_EQ(o.tls_key, "k.pem");
  EXPECT_EQ(o.config_root, "/confs");
  EXPECT_EQ(o.port_file, "p");
  EXPECT_EQ(o.header_timeout_s, 3);
  EXPECT_EQ(o.max_connections_per_client, 5);
  EXPECT_EQ(o.threads_per_job, 2);
  EXPECT_EQ(parse_flags({}).options.threads_per_job, 1);
}

int run_lfdemd(const std::string& args, std::string& out) {
  // Named after the process: ctest runs tests two at a time, each in a process of its own.
  const std::string file = ::testing::TempDir() + "lfdemd_flags_" + std::to_string(getpid()) + ".out";
  const std::string cmd = "'" LFDEMD_PATH "' " + args + " >'" + file + "' 2>&1";
  const int raw = std::system(cmd.c_str());
  out.clear();
  if (FILE* f = std::fopen(file.c_str(), "r")) {
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) out.append(buf, n);
    std::fclose(f);
  }
  std::remove(file.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

TEST(FlagsCli, TheDaemonsExitStatuses) {
  std::string out;
  EXPECT_EQ(run_lfdemd("--help", out), 0);
  EXPECT_NE(out.find("--slurm-poll-seconds"), std::string::npos) << out;
  EXPECT_EQ(run_lfdemd("--read-timeout 0", out), 2) << out;
  EXPECT_NE(out.find("--read-timeout: needs seconds >= 1"), std::string::npos) << out;
}

}  // namespace
}  // namespace lfdem::server

namespace lfdem::server {
namespace {

// A token file others can read is accepted with a warning the daemon logs (documented in
// server/README.md); an owner-only one gives none.
TEST(TokenFile, OneReadableByOthersIsAcceptedWithAWarning) {
  char tmpl[] = "/tmp/lfdem-token-XXXXXX";
  const int fd = ::mkstemp(tmpl);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::write(fd, "s3cret\n", 7), 7);
  ::close(fd);
  std::string token, error, warning;
  ASSERT_EQ(::chmod(tmpl, 0644), 0);
  ASSERT_TRUE(read_token_file(tmpl, token, error, &warning)) << error;
  EXPECT_EQ(token, "s3cret");
  EXPECT_NE(warning.find("0644"), std::string::npos) << warning;
  EXPECT_NE(warning.find("chmod 600"), std::string::npos) << warning;
  warning.clear();
  ASSERT_EQ(::chmod(tmpl, 0600), 0);
  ASSERT_TRUE(read_token_file(tmpl, token, error, &warning)) << error;
  EXPECT_TRUE(warning.empty()) << warning;
  ::unlink(tmpl);
}

}  // namespace
}  // namespace lfdem::server
