// The lfdem subcommands. Each returns the process exit status: 0 success, 1 the run failed
// after it started (numerical failure, I/O), 2 bad usage or a rejected spec (nothing ran).
#pragma once

#include <string>
#include <vector>

namespace lfdem::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;
// lfdem worker only: stopped on SIGTERM/SIGUSR1 after writing a checkpoint (resume it).
constexpr int kExitCheckpointed = 3;

int run_command(const std::vector<std::string>& args);
int generate_command(const std::vector<std::string>& args);
// Exit 2 on unreadable or malformed input (the error names the line and column).
int fit_jamming_command(const std::vector<std::string>& args);
// export_command.cpp, fit_relaxation_command.cpp: exit 2 on bad flags or unreadable input.
int export_command(const std::vector<std::string>& args);
int fit_relaxation_command(const std::vector<std::string>& args);
int fit_wyart_cates_command(const std::vector<std::string>& args);
// lfdem worker --job-dir DIR (worker_command.cpp): 0 completed, 1 failed (reason in
// DIR/status.json), 2 bad usage, 3 checkpointed on a signal.
int worker_command(const std::vector<std::string>& args);
// Blocks SIGTERM and SIGUSR1, first thing in main for `lfdem worker`: a signal that Slurm sends
// before the worker's watcher thread runs then waits for it instead of killing the process.
void block_stop_signals();

}  // namespace lfdem::cli
