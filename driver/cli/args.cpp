#include "args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "commands.hpp"

namespace lfdem::cli {

std::optional<int> parse_command_line(CLI::App& app, const std::vector<std::string>& args) {
  // CLI11 takes the words last first.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n(see %s --help)\n", e.what(), app.get_name().c_str());
    return kExitUsage;
  }
  return std::nullopt;
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& v) {
        return to_double(v) ? std::string() : "'" + v + "' is not a finite number";
      },
      "FINITE");
}

CLI::Validator non_negative_integer() {
  return CLI::Validator(
      [](std::string& v) {
        const std::optional<long long> n = to_integer(v);
        return n && *n >= 0 ? std::string() : "'" + v + "' is not a non-negative integer";
      },
      "INTEGER >= 0");
}

std::optional<double> to_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (*end != '\0' || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long long> to_integer(const std::string& s) {
  if (s.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (*end != '\0' || errno == ERANGE) return std::nullopt;
  return v;
}

}  // namespace lfdem::cli
