// The lfdemctl microstructure commands (structure_commands.hpp).
#include "structure_commands.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "commands.hpp"
#include "command_context.hpp"
#include "contract.hpp"

namespace lfdemctl {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
namespace route = contract::route;

// A number of a reply as text; "-" for null or a missing member.
std::string number(const json& j, int digits = 4) {
  if (!j.is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, j.get<double>());
  return buf;
}

// j[a][b], or null when either is missing.
const json& at(const json& j, const char* a, const char* b) {
  static const json null;
  if (!j.is_object() || !j.contains(a) || !j[a].is_object() || !j[a].contains(b)) return null;
  return j[a][b];
}

int print_reply(Ctx& c, const ApiResponse& r, std::string (*human)(const json&)) {
  if (!r.ok()) return fail(c, r);
  const json doc = json::parse(r.body, nullptr, false);
  if (!doc.is_object()) {
    c.err << "error: the server sent invalid JSON\n";
    return kExitServer;
  }
  c.out << (c.inv.json ? doc.dump(2) + "\n" : human(doc));
  return kExitOk;
}

// The frame as the daemon sends it, to -o FILE (through FILE.part, renamed when whole) or to
// stdout.
int cmd_snapshot(Ctx& c) {
  const std::string& id = c.inv.positional[0];
  const std::string path = route_path(route::getJobSnapshot, id, c.inv.positional[1]) +
                           "?format=" + url_encode(c.inv.get("--format", "json"));
  if (!c.inv.has("-o")) {
    ApiResponse r = c.api.download(path, c.out);
    return r.ok() ? kExitOk : fail(c, r);
  }
  return download_to_file(c, path, c.inv.get("-o"));
}

int cmd_fit(Ctx& c) {
  json body{{"job", c.inv.positional[0]}};
  if (c.inv.has("--column")) body["column"] = c.inv.get("--column");
  for (const auto& [opt, key] : {std::pair<const char*, const char*>{"--strain-min", "strain_min"},
                                 {"--strain-max", "strain_max"}}) {
    if (!c.inv.has(opt)) continue;
    try {
      body[key] = std::stod(c.inv.get(opt));
    } catch (...) {
      c.err << "error: " << opt << " needs a number\n";
      return kExitUsage;
    }
  }
  return print_reply(c, c.api.post(route::fitRelaxation, body.dump()), format_relaxation_fit);
}

}  // namespace

std::string format_snapshot_list(const json& list) {
  const json frames = list.value("snapshots", json::array());
  std::ostringstream s;
  if (frames.empty()) return "no snapshots yet (output.snapshot_every_strain)\n";
  s << "index  strain\n";
  for (const json& f : frames) {
    char line[64];
    std::snprintf(line, sizeof line, "%5s  %s\n", number(f.value("index", json()), 10).c_str(),
                  number(f.value("strain", json()), 6).c_str());
    s << line;
  }
  return s.str();
}

std::string format_structure(const json& doc) {
  std::ostringstream s;
  const json frames = doc.value("frames", json::array());
  if (frames.empty()) return "no snapshots yet (output.snapshot_every_strain)\n";
  const json& first = frames.front();
  s << "N_small " << number(at(first, "count", "small"), 10) << " (psi of random "
    << number(at(first, "psi_baseline", "small"), 3) << "), N_large "
    << number(at(first, "count", "large"), 10) << " (psi of random "
    << number(at(first, "psi_baseline", "large"), 3) << ")\n";
  // One format for the header and the rows, wide enough for each column's longest number
  // (3 or 4 significant digits with a sign and a decimal exponent: "-1.23e-05" is 9 characters).
  const char* kRow = "%5s  %-9s  %-9s  %-9s  %-10s  %-10s  %s\n";
  char line[200];
  std::snprintf(line, sizeof line, kRow, "index", "strain", "psi_s", "psi_l", "spacing_s", "spacing_l",
                "contacts ss/sl/ll");
  s << line;
  for (const json& f : frames) {
    const std::string contacts = number(at(f, "contacts_per_particle", "ss"), 3) + "/" +
                                 number(at(f, "contacts_per_particle", "sl"), 3) + "/" +
                                 number(at(f, "contacts_per_particle", "ll"), 3);
    std::snprintf(line, sizeof line, kRow, number(f.value("index", json()), 10).c_str(),
                  number(f.value("strain", json()), 5).c_str(),
                  number(at(f, "psi", "small"), 3).c_str(), number(at(f, "psi", "large"), 3).c_str(),
                  number(at(f, "layer_spacing", "small"), 4).c_str(),
                  number(at(f, "layer_spacing", "large"), 4).c_str(), contacts.c_str());
    s << line;
  }
  const json g = doc.value("g_r", json::object());
  if (g.value("frames", 0) > 0)
    s << "g(r): " << number(g.value("frames", json()), 10) << " frames from strain "
      << number(g.value("strain_min", json()), 5) << " (lfdemctl --json structure for the curves)\n";
  else
    s << "g(r): no frame at strain >= discard_strain " << number(doc.value("discard_strain", json()))
      << " yet\n";
  return s.str();
}

std::string format_relaxation_fit(const json& fit) {
  std::ostringstream s;
  s << "y = A exp(-B strain) + C over " << number(fit.value("points", json()), 10) << " points\n";
  for (const char* p : {"A", "B", "C"})
    s << "  " << p << " = " << number(fit.value(p, json()), 6) << " +- "
      << number(at(fit, "std_errors", p), 3) << "\n";
  s << "  rss = " << number(fit.value("rss", json()), 6) << "\n";
  if (fit.value("bounded", true) == false)
    s << "  B sits at the end of the scanned range: no relaxation resolved in this window\n";
  return s.str();
}

bool is_structure_command(const std::string& cmd) {
  return cmd == "snapshots" || cmd == "snapshot" || cmd == "structure" || cmd == "fit-relaxation";
}

int run_structure_command(const Invocation& inv, ApiClient& api, std::ostream& out,
                          std::ostream& err) {
  Ctx c{inv, api, out, err};
  const std::string& cmd = inv.command;
  if (cmd == "snapshots")
    return print_reply(c, api.get(route_path(route::listJobSnapshots, inv.positional[0])),
                       format_snapshot_list);
  if (cmd == "snapshot") return cmd_snapshot(c);
  if (cmd == "structure")
    return print_reply(c, api.get(route_path(route::getJobStructure, inv.positional[0])),
                       format_structure);
  if (cmd == "fit-relaxation") return cmd_fit(c);
  err << "error: unknown command " << cmd << "\n";
  return kExitUsage;
}

}  // namespace lfdemctl
