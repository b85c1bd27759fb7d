// Command-line parsing of lfdemctl, with CLI11. The commands are one table: each row gives a
// command's name, its positional arguments, its options (with the check of each value) and
// its flags. The CLI11 app, the usage text and --help are all built from that table.
#include "args.hpp"

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>

namespace lfdemctl {
namespace {

enum class Check { kText, kInteger, kPositiveInteger, kNumber };

struct OptionDef {
  const char* name;     // "--name"
  const char* metavar;  // "N"
  Check check;
  const char* help;
  int values = 1;  // 2: "--phi-range LO HI", kept as "LO HI" in Invocation::options
};

struct FlagDef {
  const char* name;
  const char* help;
};

struct CommandDef {
  const char* name;  // "sweep add": the sub-command is part of the name (groups())
  std::vector<const char*> positional;
  std::vector<OptionDef> options;
  std::vector<FlagDef> flags;
  const char* help;
  std::vector<const char*> required = {};  // options that must be given
};

const std::vector<CommandDef>& commands() {
  static const std::vector<CommandDef> c = {
      {"submit",
       {"SPEC.json"},
       {{"--name", "N", Check::kText, "job name"},
        {"--priority", "P", Check::kInteger, "priority (higher runs first)"},
        {"--idempotency-key", "K", Check::kText, "a retried submit with the same key is one job"}},
       {{"--wait", "follow the job to its end"}},
       "submit a run spec (a configuration.file is read here and sent inline)"},
      {"list",
       {},
       {{"--state", "S", Check::kText, "only jobs in this state"},
        {"--limit", "N", Check::kPositiveInteger, "at most N jobs"}},
       {},
       "list jobs"},
      {"status", {"ID"}, {}, {}, "one job's document"},
      {"watch", {"ID"}, {}, {{"--poll", "poll instead of following the event stream"}},
       "follow a job to its end"},
      {"timeseries",
       {"ID"},
       {{"--csv", "FILE|-", Check::kText, "write CSV to FILE (- for stdout)"},
        {"--columns", "a,b,...", Check::kText, "only these columns"},
        {"--from-strain", "X", Check::kNumber, "only rows at strain >= X"}},
       {},
       "a job's time series"},
      {"result", {"ID"}, {}, {}, "a job's steady-state result"},
      {"cancel", {"ID"}, {}, {}, "cancel a job"},
      {"pause", {"ID"}, {}, {}, "pause a job at a checkpoint"},
      {"resume", {"ID"}, {}, {}, "resume a paused job"},
      {"extend",
       {"ID"},
       {{"--strain", "S", Check::kNumber, "the new target strain"}},
       {},
       "run a job on to a larger strain",
       {"--strain"}},
      {"download", {"ID", "NAME"}, {{"-o", "FILE", Check::kText, "write to FILE"}}, {},
       "download one of a job's files"},
      {"snapshots", {"ID"}, {}, {}, "a job's particle snapshots (index, strain)"},
      {"snapshot",
       {"ID", "K"},
       {{"--format", "json|extxyz|lammps-dump", Check::kText, "the frame's format (json)"},
        {"-o", "FILE", Check::kText, "write to FILE (default: stdout)"}},
       {},
       "one snapshot of a job (K from `snapshots`)"},
      {"structure", {"ID"}, {}, {}, "a job's layering psi, contacts by pair type and g(r)"},
      {"fit-relaxation",
       {"ID"},
       {{"--column", "C", Check::kText, "the time-series column (eta_r)"},
        {"--strain-min", "X", Check::kNumber, "only rows at strain >= X"},
        {"--strain-max", "X", Check::kNumber, "only rows at strain <= X"}},
       {},
       "fit A exp(-B strain) + C to a job's column"},
      {"sweep submit",
       {"FILE"},
       {{"--name", "N", Check::kText, "sweep name"},
        {"--idempotency-key", "K", Check::kText, "a retried submit with the same key is one sweep"}},
       {},
       "submit a sweep (FILE: {name, base, axes, ...})"},
      {"sweep list", {}, {}, {}, "list sweeps"},
      {"sweep status", {"ID"}, {}, {}, "one sweep's document"},
      {"sweep table", {"ID"}, {{"--csv", "FILE|-", Check::kText, "write CSV to FILE (- for stdout)"}},
       {}, "a sweep's table of results"},
      {"sweep watch", {"ID"}, {}, {}, "one line per point change"},
      {"sweep add", {"ID", "FILE"}, {}, {},
       "add points (FILE: {\"axes\": {...}} or {\"points\": [...]})"},
      {"sweep cancel", {"ID"}, {}, {}, "cancel a sweep"},
      {"sweep pause", {"ID"}, {}, {}, "pause a sweep"},
      {"sweep resume", {"ID"}, {}, {}, "resume a sweep"},
      {"sweep retry", {"ID"}, {}, {}, "retry a sweep's failed points"},
      {"sweep fit-jamming",
       {"ID"},
       {{"--stress-min", "S", Check::kNumber, "lowest measured stress (sigma0) fitted"},
        {"--stress-max", "S", Check::kNumber, "highest measured stress (sigma0) fitted"},
        {"--rate-min", "R", Check::kNumber, "lowest measured rate fitted (instead of stress)"},
        {"--rate-max", "R", Check::kNumber, "highest measured rate fitted"},
        {"--weights", "se|none", Check::kText, "se: by 1/eta_r_se^2 (default); none: unweighted"},
        {"--exponent", "fit|X", Check::kText, "alpha: fit, or fixed (default 2)"},
        {"--prefactor", "fit|X", Check::kText, "A: fit, or fixed (default 1)"}},
       {},
       "fit phi_J to the sweep's points in a window of measured stress or rate"},
      {"sweep wyart-cates",
       {"ID"},
       {{"--weights", "se|none", Check::kText, "se: by 1/eta_r_se^2 (default); none: unweighted"}},
       {},
       "fit the Wyart-Cates phi_J0, phi_Jmu, sigma*, beta to every point of the sweep"},
      {"study jamming",
       {},
       {{"--base", "SPEC.json", Check::kText, "the run spec each point starts from"},
        {"--phi-range", "LO HI", Check::kNumber, "the volume fractions it may place points in", 2},
        {"--frictionless", "LO HI", Check::kNumber, "the frictionless stress window (sigma0)", 2},
        {"--frictional", "LO HI", Check::kNumber, "the frictional stress window (sigma0)", 2},
        {"--target-error", "E", Check::kNumber, "the standard error wanted on each phi_J"},
        {"--budget-core-hours", "H", Check::kNumber, "stop once the jobs' core-hours reach H"},
        {"--initial-phi", "N", Check::kPositiveInteger, "the first design's phi per regime (3)"},
        {"--name", "N", Check::kText, "study name"}},
       {},
       "start a jamming study that places its own points",
       {"--base", "--phi-range", "--frictionless", "--frictional", "--target-error",
        "--budget-core-hours"}},
      {"study list", {}, {}, {}, "list studies"},
      {"study cancel", {"ID"}, {}, {}, "stop a study deciding and cancel its runs"},
      {"study show", {"ID"}, {}, {}, "a study: state, decisions with their reasons, the fits"},
  };
  return c;
}

// The command groups: "sweep submit" is sub-command "submit" of "sweep".
struct GroupDef {
  const char* name;
  const char* help;
  const char* subs;  // listed when the sub-command is missing
};
const std::vector<GroupDef>& groups() {
  static const std::vector<GroupDef> g = {
      {"sweep", "sweeps of jobs over a grid of spec values",
       "submit, list, status, table, watch, add, cancel, pause, resume, retry, fit-jamming, "
       "wyart-cates"},
      {"study", "studies that place their own points", "jamming, list, show, cancel"}};
  return g;
}
// The group of a command name ("" for none).
std::string group_of(const std::string& name) {
  for (const GroupDef& g : groups())
    if (name.rfind(std::string(g.name) + " ", 0) == 0) return g.name;
  return {};
}

const char* kFooter =
    "The server defaults to $LFDEM_SERVER or http://127.0.0.1:8080; the token file to\n"
    "$LFDEM_TOKEN_FILE. Exit status: 0 ok, 1 server error or failed job (sweep watch: a point\n"
    "failed or was cancelled), 2 usage, 3 no server.\n";

std::string check_server(const std::string& url) {
  if (url.rfind("http://", 0) == 0 || url.rfind("https://", 0) == 0) return {};
  return "must be a URL like http://127.0.0.1:8080 (got '" + url + "')";
}

CLI::Validator validator(Check check) {
  switch (check) {
    case Check::kInteger:
    case Check::kPositiveInteger:
      return CLI::Validator(
          [check](std::string& v) -> std::string {
            errno = 0;
            char* end = nullptr;
            const long long n = std::strtoll(v.c_str(), &end, 10);
            const bool whole = !v.empty() && *end == '\0' && errno != ERANGE && n >= INT32_MIN &&
                               n <= INT32_MAX;
            if (check == Check::kPositiveInteger && !(whole && n > 0))
              return "'" + v + "' is not a positive integer";
            return whole ? std::string() : "'" + v + "' is not an integer";
          },
          check == Check::kInteger ? "INTEGER" : "INTEGER > 0");
    case Check::kNumber:
      return CLI::Validator(
          [](std::string& v) -> std::string {
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            return !v.empty() && *end == '\0' && std::isfinite(x)
                       ? std::string()
                       : "'" + v + "' is not a finite number";
          },
          "NUMBER");
    case Check::kText:
      break;
  }
  return CLI::Validator([](std::string&) { return std::string(); }, "");
}

// What parsing fills in: one string per option and a count per flag, per command.
struct Slots {
  std::map<std::string, std::vector<std::string>> positional;
  std::map<std::string, std::map<std::string, std::string>> options;
  std::map<std::string, std::map<std::string, std::vector<std::string>>> multi;
  std::map<std::string, std::map<std::string, bool>> flags;
};

// Builds the app from commands(); `slots` receives the values.
std::unique_ptr<CLI::App> build_app(Invocation& inv, Slots& slots) {
  auto app = std::make_unique<CLI::App>("lfdemctl: the lfdemd client", "lfdemctl");
  app->footer(kFooter);
  app->add_option("--server", inv.server, "the daemon's URL")
      ->type_name("URL")
      ->check(CLI::Validator([](std::string& v) { return check_server(v); }, "URL"));
  app->add_option("--token-file", inv.token_file, "file holding the bearer token")
      ->type_name("F");
  // --json may come after the command too.
  app->add_flag("--json", inv.json, "machine-readable output");
  app->fallthrough();
  app->require_subcommand(1);
  for (const GroupDef& g : groups()) {
    CLI::App* group = app->add_subcommand(g.name, g.help);
    group->require_subcommand(1);
    group->fallthrough();
  }
  for (const CommandDef& d : commands()) {
    std::string name = d.name;
    CLI::App* parent = app.get();
    if (const std::string g = group_of(name); !g.empty()) {
      parent = app->get_subcommand(g);
      name = name.substr(g.size() + 1);
    }
    CLI::App* sub = parent->add_subcommand(name, d.help);
    sub->fallthrough();
    std::vector<std::string>& pos = slots.positional[d.name];
    pos.resize(d.positional.size());
    for (std::size_t k = 0; k < d.positional.size(); ++k)
      sub->add_option(d.positional[k], pos[k])->required();
    for (const OptionDef& o : d.options) {
      CLI::Option* opt =
          o.values == 1
              ? sub->add_option(o.name, slots.options[d.name][o.name], o.help)
              : sub->add_option(o.name, slots.multi[d.name][o.name], o.help)->expected(o.values);
      opt->type_name(o.metavar)->check(validator(o.check));
      for (const char* r : d.required)
        if (std::string(r) == o.name) opt->required();
    }
    for (const FlagDef& f : d.flags) sub->add_flag(f.name, slots.flags[d.name][f.name], f.help);
  }
  return app;
}

// "  submit SPEC.json [--name N] [--priority P] [--idempotency-key K] [--wait]"
std::string usage_line(const CommandDef& d) {
  std::string line = std::string("  ") + d.name;
  for (const char* p : d.positional) line += std::string(" ") + p;
  for (const OptionDef& o : d.options) {
    bool required = false;
    for (const char* r : d.required) required = required || std::string(r) == o.name;
    const std::string text = std::string(o.name) + " " + o.metavar;
    line += required ? " " + text : " [" + text + "]";
  }
  for (const FlagDef& f : d.flags) line += std::string(" [") + f.name + "]";
  return line;
}

}  // namespace

std::string usage_text() {
  std::ostringstream s;
  s << "usage: lfdemctl [--server URL] [--token-file F] [--json] COMMAND ...\n";
  for (const CommandDef& d : commands()) s << usage_line(d) << "\n";
  s << "lfdemctl COMMAND --help describes one command.\n" << kFooter;
  return s.str();
}

ArgsOutcome parse_args(const std::vector<std::string>& args, const std::string& env_server,
                       const std::string& env_token_file) {
  ArgsOutcome r;
  Invocation& inv = r.inv;
  if (!env_server.empty()) inv.server = env_server;
  inv.token_file = env_token_file;
  Slots slots;
  std::unique_ptr<CLI::App> app = build_app(inv, slots);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
  try {
    app->parse(reversed);
  } catch (const CLI::CallForHelp&) {
    r.help = true;
    // The help of the deepest command named, or the usage of all of them.
    const CLI::App* deepest = app.get();
    for (bool more = true; more;) {
      more = false;
      for (const CLI::App* sub : deepest->get_subcommands())
        if (sub->parsed()) deepest = sub, more = true;
    }
    if (deepest == app.get()) {
      r.help_text = usage_text();
    } else {
      // CLI11 names a sub-command by its own word; say the whole command.
      std::string path = deepest->get_name();
      for (const CLI::App* p = deepest->get_parent(); p != app.get(); p = p->get_parent())
        path = p->get_name() + " " + path;
      r.help_text = deepest->help();
      const std::string from = "Usage: " + deepest->get_name();
      if (const auto at = r.help_text.find(from); at != std::string::npos)
        r.help_text.replace(at, from.size(), "Usage: lfdemctl " + path);
    }
    return r;
  } catch (const CLI::ParseError& e) {
    r.error = e.what();
    // A word that is no command is left over when the missing sub-command is reported.
    const GroupDef* in = nullptr;
    for (const GroupDef& g : groups())
      if (app->get_subcommand(g.name)->parsed()) in = &g;
    const CLI::App* level = in ? app->get_subcommand(in->name) : app.get();
    if (level->get_subcommands().empty()) {
      std::vector<std::string> rest = level->remaining();
      if (rest.empty() && in) rest = app->remaining();  // it fell through to the top
      if (!rest.empty())
        r.error = "unknown command " + (in ? std::string(in->name) + " " : std::string()) +
                  rest.front();
      else if (in)
        r.error = std::string(in->name) + " needs a sub-command (" + in->subs + ")";
      else if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr &&
               app->get_subcommands().empty())
        r.error = "no command given";
    }
    return r;
  }
  for (const CommandDef& d : commands()) {
    std::string name = d.name;
    const CLI::App* sub = nullptr;
    if (const std::string g = group_of(name); !g.empty()) {
      const CLI::App* group = app->get_subcommand(g);
      if (group->parsed()) sub = group->get_subcommand(name.substr(g.size() + 1));
    } else {
      sub = app->get_subcommand(name);
    }
    if (sub == nullptr || !sub->parsed()) continue;
    inv.command = d.name;
    inv.positional = slots.positional[d.name];
    for (const OptionDef& o : d.options) {
      if (sub->count(o.name) == 0) continue;
      if (o.values == 1) {
        inv.options[o.name] = slots.options[d.name][o.name];
        continue;
      }
      std::string joined;
      for (const std::string& v : slots.multi[d.name][o.name]) joined += (joined.empty() ? "" : " ") + v;
      inv.options[o.name] = joined;
    }
    for (const FlagDef& f : d.flags)
      if (sub->count(f.name) > 0) inv.flags.insert(f.name);
  }
  // A server from the environment gets the same check as --server.
  if (const std::string why = check_server(inv.server); !why.empty()) r.error = "--server: " + why;
  return r;
}

}  // namespace lfdemctl
