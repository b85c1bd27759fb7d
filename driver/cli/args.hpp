// The lfdem subcommands' command lines, defined with CLI11: each subcommand declares its flags
// once (name, value type, check, help text) on a CLI::App, and parse_command_line() turns the
// result into the process exit status. Not thread-safe (CLI11 apps are not).
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace lfdem::cli {

// Parses `args` (the words after the subcommand name) with `app`. Returns nothing when the
// command should go on. Otherwise the exit status: 0 after printing the help to stdout for
// --help, 2 (kExitUsage) after printing "error: <the flag>: <the reason>" and a pointer to
// --help to stderr.
std::optional<int> parse_command_line(CLI::App& app, const std::vector<std::string>& args);

// Checks for flag values CLI11 would otherwise let through: "nan" and "inf" read as doubles,
// and CLI11's own range messages print the double limits in full.
CLI::Validator finite_number();
CLI::Validator non_negative_integer();

// Strict number parsing: the whole string must be the number.
std::optional<double> to_double(const std::string& s);
std::optional<long long> to_integer(const std::string& s);

}  // namespace lfdem::cli
