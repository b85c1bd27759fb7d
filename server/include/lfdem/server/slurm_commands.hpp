// The Slurm commands lfdemd calls (sbatch, squeue, scancel, scontrol) as child processes, and
// the parsing of their answers. No Slurm library is linked: a cluster's own client tools are
// the interface, so any Slurm version whose squeue/sbatch flags match works.
//
// Free functions; run_process forks and waits, so it is safe from any thread (each call has
// its own pipes). Times in seconds.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace lfdem::server {

struct ProcessResult {
  int exit_code = -1;   // -1: could not start, killed by a signal, or timed out
  bool timed_out = false;
  bool not_found = false;  // the program is not on PATH
  std::string out;
  std::string err;
  // "sbatch: error: invalid partition ..." or "timed out after 30 s": one line for errors.
  std::string one_line() const;
};

// Runs argv (argv[0] looked up on PATH) with stdin closed; kills it after timeout_s.
ProcessResult run_process(const std::vector<std::string>& argv, double timeout_s);

// One line of `squeue -h -t all -o %i|%j|%T|%r`.
struct SlurmJobEntry {
  std::string id;      // "1234"
  std::string name;    // "lfdem-j-000001-2"
  std::string state;   // PENDING, RUNNING, COMPLETED, CANCELLED, ...
  std::string reason;  // None, Priority, BeginTime, ...
};

// The squeue arguments of the one poll, and its parsing (lines that do not split into four
// fields are ignored).
std::vector<std::string> squeue_argv();
std::vector<SlurmJobEntry> parse_squeue(const std::string& out);

// The Slurm job id in the output of `sbatch --parsable` ("1234" or "1234;cluster"): the text
// before the first ';' or newline, "" when there is none.
std::string parse_sbatch_id(const std::string& out);

// True for the states in which a Slurm job still holds or will get a node (PENDING, RUNNING,
// REQUEUED, SUSPENDED, COMPLETING, CONFIGURING, ...); false for the finished ones.
bool slurm_state_alive(const std::string& state);

// "lfdem-<id>-<attempt>" and back (nullopt for names lfdemd did not make).
std::string slurm_job_name(const std::string& job_id, int attempt);
std::optional<std::pair<std::string, int>> parse_slurm_job_name(const std::string& name);

// Splits --slurm-sbatch-args on white space (no quoting: one flag per word, "--time=10").
std::vector<std::string> split_words(const std::string& text);

}  // namespace lfdem::server
