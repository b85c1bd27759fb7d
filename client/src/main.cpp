// lfdemctl: command-line client of lfdemd. Speaks only HTTP.
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "api.hpp"
#include "args.hpp"
#include "commands.hpp"

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

std::string read_token(const std::string& path, std::string& error) {
  if (path.empty()) return {};
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) {
    error = "cannot read token file " + path;
    return {};
  }
  std::string line;
  int ch;
  while ((ch = std::fgetc(f)) != EOF && ch != '\n') line.push_back(static_cast<char>(ch));
  std::fclose(f);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t'))
    line.pop_back();
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  lfdemctl::ArgsOutcome parsed =
      lfdemctl::parse_args(args, env("LFDEM_SERVER"), env("LFDEM_TOKEN_FILE"));
  if (parsed.help) {
    std::cout << parsed.help_text;
    return lfdemctl::kExitOk;
  }
  if (!parsed.error.empty()) {
    std::cerr << "error: " << parsed.error << "\n" << lfdemctl::usage_text();
    return lfdemctl::kExitUsage;
  }
  std::string error;
  std::string token = read_token(parsed.inv.token_file, error);
  if (!error.empty()) {
    std::cerr << "error: " << error << "\n";
    return lfdemctl::kExitUsage;
  }
  lfdemctl::ApiClient api(parsed.inv.server, token);
  return lfdemctl::run_command(parsed.inv, api, std::cout, std::cerr);
}
