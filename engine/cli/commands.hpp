// The lfdem subcommands. Each returns the process exit status: 0 success, 1 the run failed
// after it started (numerical failure, I/O), 2 bad usage or a rejected spec (nothing ran).
#pragma once

#include <string>
#include <vector>

namespace lfdem::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

int run_command(const std::vector<std::string>& args);
int generate_command(const std::vector<std::string>& args);
// Exit 2 on unreadable or malformed input (the error names the line and column).
int fit_jamming_command(const std::vector<std::string>& args);

}  // namespace lfdem::cli
