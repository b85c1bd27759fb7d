// The lfdemctl sweep commands.
#include "sweep_commands.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "command_context.hpp"
#include "contract.hpp"
#include "format.hpp"
#include "inline_configuration.hpp"

namespace lfdemctl {
namespace {

// Ordered throughout, so that axes and point values print in the user's order.
using json = nlohmann::ordered_json;
using nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace route = contract::route;

// The response as a JSON object (parsed in order), or an error printed and false.
bool parse_reply(Ctx& c, const ApiResponse& r, ordered_json& doc, int& rc) {
  if (!r.ok()) {
    rc = fail(c, r);
    return false;
  }
  doc = ordered_json::parse(r.body, nullptr, false);
  if (!doc.is_object()) {
    c.err << "error: the server sent invalid JSON\n";
    rc = kExitServer;
    return false;
  }
  return true;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string values_text(const json& values) {
  std::string s;
  for (auto it = values.begin(); it != values.end(); ++it)
    s += (s.empty() ? "" : " ") + it.key() + "=" + it.value().dump();
  return s;
}

std::string point_state(const json& p) {
  return p.value("state", json()).is_string() ? p["state"].get<std::string>() : std::string();
}

// A chained sweep's links still waiting for their predecessor (0 without a chain).
int waiting_links(const json& sweep) {
  const json chain = sweep.value("chain", json());
  return chain.is_object() ? chain.value("waiting", 0) : 0;
}

// Every point's job is where a follower stops (the contract's job states), and no chain link
// waits for its turn.
bool all_stopped(const json& sweep) {
  if (waiting_links(sweep) > 0) return false;
  for (const auto& p : sweep.value("points", json::array()))
    if (!follower_stops(point_state(p))) return false;
  return true;
}

// 0 when every point stopped well (completed, or paused); 1 when one failed or was cancelled.
int exit_for_sweep(const json& sweep) {
  const json chain = sweep.value("chain", json());
  if (chain.is_object() && chain.value("stopped", 0) > 0) return kExitServer;
  for (const auto& p : sweep.value("points", json::array()))
    if (!stopped_ok(point_state(p))) return kExitServer;
  return kExitOk;
}

// A chained sweep's run order, one line per chain ("chain 0: point 0 control.stress=0.5 -> ..."),
// then the links not submitted yet with their state and reason.
std::string format_chain(const json& chain) {
  std::ostringstream o;
  const std::string axis = chain.value("axis", "");
  o << "chain along " << axis << ", order " << chain.value("order", "") << " ("
    << chain.value("waiting", 0) << " waiting, " << chain.value("stopped", 0) << " stopped)\n";
  int n = 0;
  for (const auto& l : chain.value("links", json::array())) {
    if (l.value("step", 0) == 0) {
      o << (n > 0 ? "\n" : "") << "  chain " << n << ":";
      ++n;
    }
    const json v = l.value("values", json::object());
    o << (l.value("step", 0) == 0 ? " " : " -> ") << "#" << l.value("index", -1) << " "
      << (v.contains(axis) ? v[axis].dump() : std::string("?"));
  }
  if (n) o << "\n";
  for (const auto& l : chain.value("links", json::array())) {
    if (l.value("state", "") == "submitted") continue;
    o << "  point " << l.value("index", -1) << "  " << values_text(l.value("values", json::object()))
      << "  " << l.value("state", "") << " (after point "
      << (l["after"].is_number() ? l["after"].dump() : std::string("-")) << ")";
    if (l.value("reason", json()).is_string()) o << ": " << l["reason"].get<std::string>();
    o << "\n";
  }
  return o.str();
}

std::string format_sweep(const json& s) {
  std::ostringstream o;
  const json& pr = s.value("progress", json::object());
  o << "sweep " << s.value("id", "") << "  \"" << s.value("name", "") << "\"  "
    << s.value("state", "") << "  " << s.value("mode", "") << ", replicas "
    << s.value("replicas", 1) << "\n";
  o << "progress " << fixed(100 * pr.value("fraction", 0.0), 1) << "%  (strain "
    << fixed(pr.value("strain_done", 0.0), 3) << " of " << fixed(pr.value("strain_planned", 0.0), 3)
    << ")\n";
  std::string counts;
  for (auto it = s["counts"].begin(); it != s["counts"].end(); ++it)
    if (it.value().get<int>() > 0) counts += " " + it.key() + " " + it.value().dump();
  o << "points:" << counts << "\n";
  for (const auto& p : s.value("points", json::array())) o << "  " << sweep_point_line(p) << "\n";
  if (s.value("chain", json()).is_object()) o << format_chain(s["chain"]);
  return o.str();
}

std::string format_sweep_list(const json& sweeps) {
  std::ostringstream o;
  o << "ID        STATE      POINTS  PROGRESS  NAME\n";
  for (const auto& s : sweeps) {
    char line[256];
    std::snprintf(line, sizeof line, "%-9s %-10s %6d  %7.1f%%  %s\n",
                  s.value("id", "").c_str(), s.value("state", "").c_str(),
                  s.value("point_count", 0), 100 * s["progress"].value("fraction", 0.0),
                  s.value("name", "").c_str());
    o << line;
  }
  return o.str();
}

// The human table: point, axes, state, strain, eta_r mean +- error, N1, N2, error.
std::string format_sweep_table(const json& t) {
  const auto& cols = t["columns"];
  auto at = [&](const std::string& n) -> int {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == n) return static_cast<int>(i);
    return -1;
  };
  const int replica = at("replica");
  std::vector<int> show;
  for (int i = 0; i < replica; ++i) show.push_back(i);
  for (const char* n : {"replica", "replicas", "state", "strain", "eta_r_mean",
                        "eta_r_std_error", "N1_mean", "N2_mean", "error"})
    if (at(n) >= 0) show.push_back(at(n));
  std::ostringstream o;
  for (std::size_t k = 0; k < show.size(); ++k) o << (k ? "\t" : "") << cols[show[k]].get<std::string>();
  o << "\n";
  for (const auto& row : t["rows"]) {
    for (std::size_t k = 0; k < show.size(); ++k) {
      const json& v = row[show[k]];
      o << (k ? "\t" : "");
      if (v.is_null()) o << "-";
      else if (v.is_string()) o << v.get<std::string>();
      else if (v.is_number_float()) o << v.get<double>();
      else o << v.dump();
    }
    o << "\n";
  }
  return o.str();
}

int cmd_submit(Ctx& c) {
  ordered_json body;
  std::string error;
  if (!load_sweep_file(c.inv.positional[0], body, error)) {
    c.err << "error: " << error << "\n";
    return kExitUsage;
  }
  if (c.inv.has("--name")) body["name"] = c.inv.get("--name");
  std::vector<std::pair<std::string, std::string>> headers;
  if (c.inv.has("--idempotency-key"))
    headers.emplace_back("Idempotency-Key", c.inv.get("--idempotency-key"));
  ordered_json doc;
  int rc = kExitOk;
  if (!parse_reply(c, c.api.post(route::createSweep, body.dump(), headers), doc, rc)) return rc;
  if (c.inv.json) {
    c.out << doc.dump(2) << "\n";
    return kExitOk;
  }
  int reused = 0;
  for (const auto& p : doc["points"]) reused += p.value("reused", false) ? 1 : 0;
  c.out << "submitted sweep " << doc.value("id", "") << ": " << doc["points"].size()
        << " point(s), " << reused << " reusing an existing job\n";
  return kExitOk;
}

int cmd_table(Ctx& c) {
  const std::string base = route_path(route::getSweepTable, c.inv.positional[0]) + "?format=";
  if (!c.inv.has("--csv")) {
    ordered_json doc;
    int rc = kExitOk;
    if (!parse_reply(c, c.api.get(base + "json"), doc, rc)) return rc;
    c.out << (c.inv.json ? doc.dump(2) + "\n" : format_sweep_table(doc));
    return kExitOk;
  }
  const std::string file = c.inv.get("--csv");
  if (file == "-") {
    ApiResponse r = c.api.download(base + "csv", c.out);
    return r.ok() ? kExitOk : fail(c, r);
  }
  std::ofstream f(file, std::ios::binary);
  if (!f) {
    c.err << "error: cannot write " << file << "\n";
    return kExitUsage;
  }
  ApiResponse r = c.api.download(base + "csv", f);
  if (!r.ok()) return fail(c, r);
  if (!c.inv.json) c.out << "wrote " << file << "\n";
  return kExitOk;
}

int cmd_watch(Ctx& c) {
  std::map<int, std::string> shown;  // point index -> its last line
  for (;;) {
    ordered_json doc;
    int rc = kExitOk;
    if (!parse_reply(c, c.api.get(route_path(route::getSweep, c.inv.positional[0])), doc, rc))
      return rc;
    const json sweep = doc;
    for (const auto& p : doc["points"]) {
      const std::string line = c.inv.json ? p.dump() : sweep_point_line(p);
      const int index = p.value("index", -1);
      if (shown[index] == line) continue;
      shown[index] = line;
      c.out << line << "\n" << std::flush;
    }
    if (all_stopped(sweep)) {
      if (!c.inv.json) c.out << "sweep " << doc.value("id", "") << " " << doc.value("state", "") << "\n";
      return exit_for_sweep(sweep);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

int cmd_action(Ctx& c, const std::string& action, const char* path) {
  ordered_json doc;
  int rc = kExitOk;
  if (!parse_reply(c, c.api.post(route_path(path, c.inv.positional[0]), "{}"), doc, rc)) return rc;
  if (c.inv.json) {
    c.out << doc.dump(2) << "\n";
    return kExitOk;
  }
  c.out << action << ": " << doc["changed"].size() << " job(s) changed, "
        << doc["unchanged"].size() << " left as they were\n";
  for (const auto& ch : doc["changed"])
    c.out << "  " << ch.value("job_id", "") << "  " << ch.value("from", "") << " -> "
          << ch.value("to", "") << "\n";
  return kExitOk;
}

int cmd_add(Ctx& c) {
  std::ifstream in(c.inv.positional[1]);
  if (!in) {
    c.err << "error: cannot read " << c.inv.positional[1] << "\n";
    return kExitUsage;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  ordered_json body = ordered_json::parse(ss.str(), nullptr, false);
  if (!body.is_object()) {
    c.err << "error: " << c.inv.positional[1] << " is not a JSON object\n";
    return kExitUsage;
  }
  ordered_json doc;
  int rc = kExitOk;
  if (!parse_reply(c, c.api.post(route_path(route::addSweepPoints, c.inv.positional[0]),
                                 body.dump()),
                   doc, rc))
    return rc;
  if (c.inv.json)
    c.out << doc.dump(2) << "\n";
  else
    c.out << "added " << doc["added"].size() << " point(s) to sweep " << doc.value("id", "") << "\n";
  return kExitOk;
}

// A number or "fit" for --exponent/--prefactor; false (and an error printed) otherwise.
bool free_or_number(Ctx& c, const char* flag, json& body, const char* key) {
  if (!c.inv.has(flag)) return true;
  const std::string v = c.inv.get(flag);
  if (v == "fit") {
    body[key] = "fit";
    return true;
  }
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x > 0)) {
    c.err << "error: " << flag << ": '" << v << "' is neither fit nor a number > 0\n";
    return false;
  }
  body[key] = x;
  return true;
}

std::string number_text(const json& v, int digits) {
  return v.is_number() ? fixed(v.get<double>(), digits) : std::string("-");
}

int cmd_fit_jamming(Ctx& c) {
  json body{{"sweep", c.inv.positional[0]}};
  const bool by_rate = c.inv.has("--rate-min") || c.inv.has("--rate-max");
  const std::string w = by_rate ? "rate" : "stress";
  body[w + "_min"] = c.inv.has("--" + w + "-min") ? std::stod(c.inv.get("--" + w + "-min")) : 0.0;
  body[w + "_max"] = c.inv.has("--" + w + "-max") ? std::stod(c.inv.get("--" + w + "-max")) : 1e300;
  if (by_rate && (c.inv.has("--stress-min") || c.inv.has("--stress-max"))) {
    c.err << "error: --rate-min: give a stress window or a rate window, not both\n";
    return kExitUsage;
  }
  if (c.inv.has("--weights")) body["weights"] = c.inv.get("--weights");
  if (!free_or_number(c, "--exponent", body, "exponent") ||
      !free_or_number(c, "--prefactor", body, "prefactor"))
    return kExitUsage;
  ordered_json doc;
  int rc = kExitOk;
  if (!parse_reply(c, c.api.post(route::fitJamming, body.dump()), doc, rc)) return rc;
  if (c.inv.json) {
    c.out << doc.dump(2) << "\n";
    return kExitOk;
  }
  c.out << "phi_J = " << number_text(doc["phi_j"], 5) << " +- " << number_text(doc["std_error"], 5)
        << "  (bootstrap +- " << number_text(doc["bootstrap_std_error"], 5) << "; weights "
        << doc.value("weights", "") << "; chi2/dof " << number_text(doc["chi2_per_dof"], 3)
        << "; measured " << w << " in [" << body[w + "_min"].dump() << ", "
        << body[w + "_max"].dump() << "])\n";
  for (const char* k : {"exponent", "prefactor"})
    if (doc[k]["std_error"].is_number())
      c.out << k << " = " << number_text(doc[k]["value"], 4) << " +- "
            << number_text(doc[k]["std_error"], 4) << "\n";
  c.out << "phi\teta_r\teta_r_se\tpoints\tresidual/se\n";
  const auto& groups = doc["sweep"]["groups"];
  for (std::size_t i = 0; i < groups.size(); ++i)
    c.out << number_text(groups[i]["phi"], 4) << "\t" << number_text(groups[i]["eta_r"], 4) << "\t"
          << number_text(groups[i]["eta_r_se"], 4) << "\t" << groups[i].value("points", 0) << "\t"
          << number_text(doc["normalized_residuals"][i], 3) << "\n";
  if (doc["warning"].is_string()) c.out << "warning: " << doc["warning"].get<std::string>() << "\n";
  return kExitOk;
}

int cmd_wyart_cates(Ctx& c) {
  json body{{"sweep", c.inv.positional[0]}};
  if (c.inv.has("--weights")) body["weights"] = c.inv.get("--weights");
  ordered_json doc;
  int rc = kExitOk;
  if (!parse_reply(c, c.api.post(route::fitWyartCates, body.dump()), doc, rc)) return rc;
  if (c.inv.json) {
    c.out << doc.dump(2) << "\n";
    return kExitOk;
  }
  c.out << "Wyart-Cates fit of " << doc["points"].size() << " points (weights "
        << doc.value("weights", "") << "): chi2/dof " << number_text(doc["chi2_per_dof"], 3) << "\n";
  for (const char* k : {"phi_j0", "phi_jmu", "sigma_star", "beta"})
    c.out << k << " = " << number_text(doc[k], 5) << " +- " << number_text(doc["std_errors"][k], 5)
          << "\n";
  c.out << "phi\tsigma\teta_r\tf_fit\tf_measured\n";
  for (const auto& p : doc["points"])
    c.out << number_text(p["phi"], 4) << "\t" << number_text(p["sigma"], 4) << "\t"
          << number_text(p["eta_r"], 4) << "\t" << number_text(p["f_fit"], 3) << "\t"
          << number_text(p["f_measured"], 3) << "\n";
  if (doc["warning"].is_string()) c.out << "warning: " << doc["warning"].get<std::string>() << "\n";
  return kExitOk;
}

}  // namespace

bool load_sweep_file(const std::string& path, ordered_json& body, std::string& error) {
  if (!read_json_object_file(path, "sweep", body, error)) return false;
  if (body.contains("base") && body["base"].is_object() && body["base"].contains("configuration")) {
    if (!inline_configuration_file(body["base"]["configuration"], path, error)) return false;
  }
  return true;
}

std::string sweep_point_line(const json& p) {
  const std::string state = p.value("state", json()).is_string() ? p["state"].get<std::string>()
                                                                 : std::string("unknown");
  char buf[96];
  const double strain = p.value("strain", json()).is_number() ? p["strain"].get<double>() : 0.0;
  const double target =
      p.value("target_strain", json()).is_number() ? p["target_strain"].get<double>() : 0.0;
  std::snprintf(buf, sizeof buf, "%-9s strain %.3f/%.3f  %5.1f%%", state.c_str(), strain, target,
                target > 0 ? 100 * std::min(strain, target) / target : 0.0);
  std::string line = "point " + std::to_string(p.value("index", -1)) + "  " +
                     values_text(p.value("values", json::object()));
  if (p.value("replica", 0) > 0) line += " replica=" + std::to_string(p.value("replica", 0));
  line += "  " + id_string(p.value("job_id", json())) + "  " + buf;
  if (p.value("reused", false)) line += "  (reused)";
  if (p.value("error", json()).is_string()) line += "  error: " + p["error"].get<std::string>();
  return line;
}

int run_sweep_command(const Invocation& inv, ApiClient& api, std::ostream& out,
                      std::ostream& err) {
  Ctx c{inv, api, out, err};
  const std::string sub = inv.command.substr(6);  // after "sweep "
  if (sub == "submit") return cmd_submit(c);
  if (sub == "list") {
    ordered_json doc;
    int rc = kExitOk;
    if (!parse_reply(c, api.get(route::listSweeps), doc, rc)) return rc;
    out << (inv.json ? doc.dump(2) + "\n" : format_sweep_list(doc["sweeps"]));
    return kExitOk;
  }
  if (sub == "status") {
    ordered_json doc;
    int rc = kExitOk;
    if (!parse_reply(c, api.get(route_path(route::getSweep, inv.positional[0])), doc, rc))
      return rc;
    out << (inv.json ? doc.dump(2) + "\n" : format_sweep(doc));
    return kExitOk;
  }
  if (sub == "table") return cmd_table(c);
  if (sub == "watch") return cmd_watch(c);
  if (sub == "add") return cmd_add(c);
  if (sub == "cancel") return cmd_action(c, sub, route::cancelSweep);
  if (sub == "pause") return cmd_action(c, sub, route::pauseSweep);
  if (sub == "resume") return cmd_action(c, sub, route::resumeSweep);
  if (sub == "retry") return cmd_action(c, sub, route::retrySweep);
  if (sub == "fit-jamming") return cmd_fit_jamming(c);
  if (sub == "wyart-cates") return cmd_wyart_cates(c);
  err << "error: unknown command " << inv.command << "\n";
  return kExitUsage;
}

}  // namespace lfdemctl
