// The lfdemctl study commands (study_commands.hpp).
#include "study_commands.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "command_context.hpp"
#include "commands.hpp"
#include "contract.hpp"

namespace lfdemctl {
namespace {

using nlohmann::json;
namespace route = contract::route;

// The body key each flag gives, in the order they are reported.
struct FlagKey {
  const char* flag;
  const char* field;  // the server's field: the key, or its prefix for base.*
};
const FlagKey kFlagKeys[] = {{"--base", "base"},
                             {"--phi-range", "phi_range"},
                             {"--frictionless", "windows.frictionless"},
                             {"--frictional", "windows.frictional"},
                             {"--target-error", "target_error"},
                             {"--budget-core-hours", "budget_core_hours"},
                             {"--initial-phi", "initial_phi"},
                             {"--name", "name"}};

// "LO HI" -> [lo, hi] (the parser checked both are numbers).
json pair_of(const std::string& text) {
  std::istringstream s(text);
  double lo = 0, hi = 0;
  s >> lo >> hi;
  return json::array({lo, hi});
}

std::string num(const json& v, const char* fmt = "%.4g") {
  if (!v.is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v.get<double>());
  return buf;
}

std::string text(const json& v) { return v.is_string() ? v.get<std::string>() : "-"; }

bool parse_reply(Ctx& c, const ApiResponse& r, json& doc, int& rc) {
  if (!r.ok()) {
    rc = fail(c, r);
    return false;
  }
  doc = json::parse(r.body, nullptr, false);
  if (!doc.is_object()) {
    c.err << "error: the server sent invalid JSON\n";
    rc = kExitServer;
    return false;
  }
  return true;
}

void print_study(Ctx& c, const json& d) {
  c.out << d.value("id", "") << "  " << text(d.value("state", json()));
  if (d.value("stopped", json()).is_string()) c.out << " (" << d["stopped"].get<std::string>() << ")";
  c.out << "  core-hours " << num(d.value("core_hours", json())) << " of "
        << num(d.value("budget_core_hours", json())) << "  target error "
        << num(d.value("target_error", json())) << "  sweep " << text(d.value("sweep", json()))
        << "\n";
  if (d.value("reason", json()).is_string()) c.out << "  " << d["reason"].get<std::string>() << "\n";
  const json fits = d.value("fits", json::object());
  const json problems = d.value("fit_problems", json::object());
  for (const char* regime : {"frictionless", "frictional"}) {
    const json f = fits.value(regime, json());
    c.out << "fit " << regime << ": ";
    if (f.is_object())
      c.out << "phi_J " << num(f.value("phi_j", json()), "%.5f") << " +- "
            << num(f.value("std_error", json()), "%.2g") << "  chi2/dof "
            << num(f.value("chi2_per_dof", json()), "%.3g") << "  steering error "
            << num(d.value("errors", json::object()).value(regime, json()), "%.2g") << "\n";
    else
      c.out << "none (" << text(problems.value(regime, json())) << ")\n";
  }
  for (const json& x : d.value("decisions", json::array())) {
    c.out << "#" << x.value("index", 0) << " " << text(x.value("action", json())) << " "
          << text(x.value("regime", json())) << " phi " << num(x.value("phi", json()))
          << " strain " << num(x.value("strain", json())) << " " << text(x.value("job_id", json()))
          << ": " << text(x.value("reason", json())) << "\n";
  }
}

int cmd_jamming(Ctx& c) {
  json body;
  std::string error;
  json base;
  if (!load_spec_for_submit(c.inv.get("--base"), base, error)) {
    c.err << "error: --base: " << error << "\n";
    return kExitUsage;
  }
  body["base"] = base;
  body["phi_range"] = pair_of(c.inv.get("--phi-range"));
  body["windows"] = {{"frictionless", pair_of(c.inv.get("--frictionless"))},
                     {"frictional", pair_of(c.inv.get("--frictional"))}};
  body["target_error"] = std::stod(c.inv.get("--target-error"));
  body["budget_core_hours"] = std::stod(c.inv.get("--budget-core-hours"));
  if (c.inv.has("--initial-phi")) body["initial_phi"] = std::stoi(c.inv.get("--initial-phi"));
  if (c.inv.has("--name")) body["name"] = c.inv.get("--name");
  const ApiResponse r = c.api.post(route::createJammingStudy, body.dump());
  if (!r.ok() && r.transport_error.empty()) {
    // The field the server names, said as the flag that gave it.
    const json p = json::parse(r.body, nullptr, false);
    const std::string field = p.is_object() ? p.value("field", "") : "";
    for (const FlagKey& k : kFlagKeys) {
      const std::string f = k.field;
      if (field == f || field.rfind(f + ".", 0) == 0) {
        c.err << "error: " << k.flag << ": " << p.value("detail", "") << " [field " << field
              << "]\n";
        return kExitServer;
      }
    }
  }
  json doc;
  int rc = 0;
  if (!parse_reply(c, r, doc, rc)) return rc;
  if (c.inv.json) {
    c.out << doc.dump(2) << "\n";
    return kExitOk;
  }
  c.out << "study " << doc.value("id", "") << " started: " << doc.value("decisions", json::array()).size()
        << " first runs in sweep " << doc.value("sweep", "") << "\n";
  return kExitOk;
}

}  // namespace

int run_study_command(const Invocation& inv, ApiClient& api, std::ostream& out,
                      std::ostream& err) {
  Ctx c{inv, api, out, err};
  json doc;
  int rc = 0;
  if (inv.command == "study jamming") return cmd_jamming(c);
  if (inv.command == "study show") {
    if (!parse_reply(c, api.get(route_path(route::getStudy, inv.positional[0])), doc, rc)) return rc;
    if (inv.json) out << doc.dump(2) << "\n";
    else print_study(c, doc);
    return kExitOk;
  }
  if (inv.command == "study cancel") {
    if (!parse_reply(c, api.post(route_path(route::cancelStudy, inv.positional[0]), "{}"), doc, rc))
      return rc;
    if (inv.json) out << doc.dump(2) << "\n";
    else print_study(c, doc.value("study", json::object()));
    return kExitOk;
  }
  if (inv.command == "study list") {
    if (!parse_reply(c, api.get(route::listStudies), doc, rc)) return rc;
    if (inv.json) {
      out << doc.dump(2) << "\n";
      return kExitOk;
    }
    for (const json& s : doc.value("studies", json::array()))
      out << s.value("id", "") << "  " << text(s.value("state", json()))
          << (s.value("stopped", json()).is_string() ? " (" + s["stopped"].get<std::string>() + ")"
                                                      : std::string())
          << "  decisions " << s.value("decision_count", 0) << "  core-hours "
          << num(s.value("core_hours", json())) << "  sweep " << text(s.value("sweep", json()))
          << "  " << s.value("name", "") << "\n";
    return kExitOk;
  }
  err << "error: unknown command " << inv.command << "\n";
  return kExitUsage;
}

}  // namespace lfdemctl
