// Command-line parsing of lfdemctl.
#include "args.hpp"

namespace lfdemctl {
namespace {

struct CommandShape {
  std::size_t positional;               // exact number of positional arguments
  std::set<std::string> value_options;  // options that take a value
  std::set<std::string> flag_options;   // options without a value
};

const std::map<std::string, CommandShape>& shapes() {
  static const std::map<std::string, CommandShape> s = {
      {"submit", {1, {"--name", "--priority", "--idempotency-key"}, {"--wait"}}},
      {"list", {0, {"--state", "--limit"}, {}}},
      {"status", {1, {}, {}}},
      {"watch", {1, {}, {"--poll"}}},
      {"timeseries", {1, {"--csv", "--columns", "--from-strain"}, {}}},
      {"result", {1, {}, {}}},
      {"cancel", {1, {}, {}}},
      {"pause", {1, {}, {}}},
      {"resume", {1, {}, {}}},
      {"extend", {1, {"--strain"}, {}}},
      {"download", {2, {"-o"}, {}}},
      // "sweep SUB": the sub-command is part of the command name.
      {"sweep submit", {1, {"--name", "--idempotency-key"}, {}}},
      {"sweep list", {0, {}, {}}},
      {"sweep status", {1, {}, {}}},
      {"sweep table", {1, {"--csv"}, {}}},
      {"sweep watch", {1, {}, {}}},
      {"sweep add", {2, {}, {}}},
      {"sweep cancel", {1, {}, {}}},
      {"sweep pause", {1, {}, {}}},
      {"sweep resume", {1, {}, {}}},
      {"sweep retry", {1, {}, {}}},
  };
  return s;
}

}  // namespace

std::string usage_text() {
  return "usage: lfdemctl [--server URL] [--token-file F] [--json] COMMAND ...\n"
         "  submit SPEC.json [--wait] [--name N] [--priority P] [--idempotency-key K]\n"
         "  list [--state S] [--limit N]\n"
         "  status ID\n"
         "  watch ID [--poll]\n"
         "  timeseries ID [--csv FILE|-] [--columns a,b,...] [--from-strain X]\n"
         "  result ID\n"
         "  cancel ID | pause ID | resume ID\n"
         "  extend ID --strain S\n"
         "  download ID NAME [-o FILE]\n"
         "  sweep submit FILE [--name N] [--idempotency-key K]   (FILE: {name, base, axes, ...})\n"
         "  sweep list | sweep status ID | sweep watch ID (one line per point change)\n"
         "  sweep table ID [--csv FILE|-]\n"
         "  sweep cancel ID | sweep pause ID | sweep resume ID | sweep retry ID\n"
         "  sweep add ID FILE   (FILE: {\"axes\": {...}} or {\"points\": [...]})\n"
         "The server defaults to $LFDEM_SERVER or http://127.0.0.1:8080; the token file to\n"
         "$LFDEM_TOKEN_FILE. Exit status: 0 ok, 1 server error or failed job (sweep watch: a point\n"
         "failed or was cancelled), 2 usage, 3 no server.\n";
}

ArgsOutcome parse_args(const std::vector<std::string>& args, const std::string& env_server,
                       const std::string& env_token_file) {
  ArgsOutcome r;
  Invocation& inv = r.inv;
  if (!env_server.empty()) inv.server = env_server;
  inv.token_file = env_token_file;
  auto fail = [&](std::string msg) {
    r.error = std::move(msg);
    return r;
  };
  std::size_t i = 0;
  // Global options come before the command.
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      r.help = true;
      return r;
    } else if (a == "--json") {
      inv.json = true;
    } else if (a == "--server" || a == "--token-file") {
      if (i + 1 >= args.size()) return fail(a + " needs a value");
      (a == "--server" ? inv.server : inv.token_file) = args[++i];
    } else if (!a.empty() && a[0] == '-') {
      return fail("unknown option " + a);
    } else {
      break;
    }
  }
  if (i >= args.size()) return fail("no command given");
  inv.command = args[i++];
  if (inv.command == "sweep") {
    if (i >= args.size() || args[i].empty() || args[i][0] == '-')
      return fail("sweep needs a sub-command (submit, list, status, table, watch, add, cancel, "
                  "pause, resume, retry)");
    inv.command += " " + args[i++];
  }
  auto shape_it = shapes().find(inv.command);
  if (shape_it == shapes().end()) return fail("unknown command " + inv.command);
  const CommandShape& shape = shape_it->second;
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--json") {
      inv.json = true;
    } else if (shape.value_options.count(a)) {
      if (i + 1 >= args.size()) return fail(a + " needs a value");
      inv.options[a] = args[++i];
    } else if (shape.flag_options.count(a)) {
      inv.flags.insert(a);
    } else if (a.size() > 1 && a[0] == '-' && a != "-") {
      return fail("unknown option " + a + " for " + inv.command);
    } else {
      inv.positional.push_back(a);
    }
  }
  if (inv.positional.size() != shape.positional)
    return fail(inv.command + " takes " + std::to_string(shape.positional) +
                " argument(s), got " + std::to_string(inv.positional.size()));
  if (inv.command == "extend" && !inv.has("--strain")) return fail("extend needs --strain S");
  if (inv.server.rfind("http://", 0) != 0 && inv.server.rfind("https://", 0) != 0)
    return fail("--server must be a URL like http://127.0.0.1:8080");
  return r;
}

}  // namespace lfdemctl
