// Minimal "--flag value" / "--flag=value" parsing for the lfdem subcommands.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace lfdem::cli {

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> flags;  // flag name including dashes -> value
  std::string error;                         // non-empty if the command line is malformed
};

// Every flag in `known` takes exactly one value; any other argument starting with '-' is an error.
ParsedArgs parse_args(const std::vector<std::string>& args, const std::vector<std::string>& known);

// Strict number parsing: the whole string must be the number.
std::optional<double> to_double(const std::string& s);
std::optional<long long> to_integer(const std::string& s);

}  // namespace lfdem::cli
