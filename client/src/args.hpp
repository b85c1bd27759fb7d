// lfdemctl's command line: global options, a command name, its positional arguments and its
// options. Parsing (CLI11, from one table of commands in args.cpp) is pure and returns errors
// as values; the error names the flag or argument and the reason. Plain data.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

namespace lfdemctl {

struct Invocation {
  std::string server = "http://127.0.0.1:8080";  // --server, or $LFDEM_SERVER
  std::string token_file;                        // --token-file, or $LFDEM_TOKEN_FILE
  bool json = false;                             // --json: machine-readable output
  std::string command;
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;  // "--name" -> value
  std::set<std::string> flags;                 // "--wait"
  bool has(const std::string& opt) const { return options.count(opt) > 0; }
  std::string get(const std::string& opt, const std::string& fallback = {}) const {
    auto it = options.find(opt);
    return it == options.end() ? fallback : it->second;
  }
};

struct ArgsOutcome {
  Invocation inv;
  std::string error;  // empty on success
  bool help = false;
  std::string help_text;  // with help: the usage of all commands, or of the one named
};

// env_server / env_token_file are the environment's defaults (may be empty).
ArgsOutcome parse_args(const std::vector<std::string>& args, const std::string& env_server,
                       const std::string& env_token_file);

// Every command's usage line, generated from the same table.
std::string usage_text();

}  // namespace lfdemctl
