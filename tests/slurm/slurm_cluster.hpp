// A one-node Slurm for the end-to-end tests: start-slurm.sh in a temporary directory, SLURM_CONF
// exported to this process (and so to the lfdemd children and the Slurm commands they run),
// stop-slurm.sh in the destructor. Not thread-safe; one per test.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include "harness.hpp"

namespace lfdem::testing {

// The output of a shell command (stderr included) and its exit status.
struct ShellResult {
  int status = -1;
  std::string out;
};

inline ShellResult shell(const std::string& cmd) {
  ShellResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

class SlurmCluster {
 public:
  // Ports away from Slurm's defaults (6817/6818) and from a developer's own test cluster.
  SlurmCluster() {
    const ShellResult r = shell(std::string("'") + LFDEM_SLURM_SCRIPTS + "/start-slurm.sh' '" +
                                dir_.path() + "' 16837 16838");
    status_ = r.status;
    output_ = r.out;
    if (status_ == 0) setenv("SLURM_CONF", (dir_.path() + "/slurm.conf").c_str(), 1);
  }
  ~SlurmCluster() {
    shell("scancel --full --quiet --user=$(id -un) >/dev/null");
    shell(std::string("'") + LFDEM_SLURM_SCRIPTS + "/stop-slurm.sh' '" + dir_.path() + "'");
    unsetenv("SLURM_CONF");
  }
  bool up() const { return status_ == 0; }
  bool not_installed() const { return status_ == 77; }
  const std::string& output() const { return output_; }
  const std::string& dir() const { return dir_.path(); }

 private:
  TempDir dir_;
  int status_ = -1;
  std::string output_;
};

// Skip only where Slurm is not installed and CI is unset; under CI the tests must run.
#define LFDEM_REQUIRE_SLURM(cluster)                                                         \
  do {                                                                                       \
    if ((cluster).not_installed() && std::getenv("CI") == nullptr)                           \
      GTEST_SKIP() << "slurmctld is not installed (apt-get install slurm-wlm munge); set CI " \
                      "to make this a failure";                                              \
    ASSERT_TRUE((cluster).up()) << "could not start Slurm: " << (cluster).output();          \
  } while (0)

}  // namespace lfdem::testing
