// Text output of lfdemctl.
#include "format.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "lfdem/number_text.hpp"

namespace lfdemctl {
namespace {

using nlohmann::json;

double num(const json& j, const char* key, double fallback = NAN) {
  if (!j.is_object()) return fallback;
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return fallback;
  return it->get<double>();
}

std::string str(const json& j, const char* key) {
  if (!j.is_object()) return {};
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return {};
  return it->is_string() ? it->get<std::string>() : it->dump();
}

std::string fmt(double v, const char* f = "%.6g") {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string pad(const std::string& s, std::size_t w) {
  return s.size() >= w ? s + " " : s + std::string(w - s.size(), ' ');
}

}  // namespace

std::string id_string(const json& id) {
  if (id.is_string()) return id.get<std::string>();
  return id.dump();
}

std::string state_of(const json& job) { return str(job, "state"); }

std::string format_duration(double s) {
  if (std::isnan(s) || s < 0) return "-";
  long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

std::string format_job(const json& job) {
  std::ostringstream o;
  const json& p = job.value("progress", json::object());
  o << "job " << id_string(job.value("id", json())) << "  " << str(job, "name") << "\n";
  o << "  state        " << str(job, "state") << "\n";
  o << "  progress     strain " << fmt(num(p, "strain")) << " / " << fmt(num(p, "target_strain"))
    << "  (" << fmt(100 * num(p, "fraction", 0), "%.1f") << "%)\n";
  o << "  eta_r        " << fmt(num(p, "eta_r")) << "\n";
  o << "  wall time    " << format_duration(num(p, "wall_seconds"))
    << "   left " << format_duration(num(p, "seconds_left")) << "\n";
  o << "  attempts     " << str(job, "attempts") << "   priority " << str(job, "priority") << "\n";
  o << "  created      " << str(job, "created_at") << "\n";
  if (!str(job, "started_at").empty()) o << "  started      " << str(job, "started_at") << "\n";
  if (!str(job, "finished_at").empty()) o << "  finished     " << str(job, "finished_at") << "\n";
  if (!str(job, "error").empty()) o << "  error        " << str(job, "error") << "\n";
  const json& cps = job.value("checkpoints", json::array());
  o << "  checkpoints  " << cps.size() << "\n";
  for (const auto& c : cps)
    o << "    strain " << pad(fmt(num(c, "strain")), 10) << pad(str(c, "file"), 28)
      << str(c, "committed_at") << "\n";
  return o.str();
}

std::string format_job_table(const json& jobs) {
  std::ostringstream o;
  o << pad("ID", 8) << pad("STATE", 11) << pad("STRAIN", 20) << pad("ETA_R (STEADY)", 22)
    << "NAME\n";
  for (const auto& job : jobs) {
    const json& p = job.value("progress", json::object());
    // The steady mean +- its error when the caller fetched it (steady_eta_r, a /result
    // estimate), else "-": the last row's value is no estimate of eta_r.
    std::string eta = "-";
    const json& e = job.value("steady_eta_r", json::object());
    if (e.value("mean", json()).is_number()) {
      eta = lfdem::significant_text(num(e, "mean"), 4);
      if (e.value("std_error", json()).is_number())
        eta += " +- " + lfdem::significant_text(num(e, "std_error"), 2);
    }
    o << pad(id_string(job.value("id", json())), 8) << pad(str(job, "state"), 11)
      << pad(fmt(num(p, "strain"), "%.4g") + "/" + fmt(num(p, "target_strain"), "%.4g"), 20)
      << pad(eta, 22) << str(job, "name") << "\n";
  }
  return o.str();
}

std::string format_result(const json& r) {
  std::ostringstream o;
  o << "job " << id_string(r.value("id", json())) << "  state " << str(r, "state")
    << (r.value("final", false) ? "" : "  (run not finished: provisional)") << "\n";
  const json& w = r.value("window", json::object());
  o << "steady window: strain >= " << fmt(num(r, "discard_strain")) << ", "
    << str(w, "samples") << " rows; standard errors by " << str(r, "method") << "\n";
  o << pad("quantity", 36) << pad("mean", 16) << pad("std_error", 14) << pad("blocks", 8) << "drift\n";
  const json quantities = r.value("quantities", json::object());
  for (const auto& [name, q] : quantities.items()) {
    // Significant digits in one notation per magnitude (lfdem/number_text.hpp): no 1.1e+02
    // beside 496.7.
    const bool has_mean = q.value("mean", json()).is_number();
    const bool has_error = q.value("std_error", json()).is_number();
    o << pad(name, 36) << pad(has_mean ? lfdem::significant_text(num(q, "mean"), 8) : "-", 16)
      << pad(has_error ? lfdem::significant_text(num(q, "std_error"), 3) : "-", 14) << pad(str(q, "blocks"), 8)
      << (q.contains("drift") && q["drift"].is_boolean() ? (q["drift"].get<bool>() ? "yes" : "no") : "-") << "\n";
  }
  const json links = r.value("links", json::object());
  const json files = links.value("files", json::array());
  for (const auto& f : files)
    o << "file: " << str(f, "name") << "  " << str(f, "href") << "\n";
  return o.str();
}

std::string format_timeseries(const json& ts) {
  std::ostringstream o;
  for (const auto& c : ts.value("columns", json::array())) o << pad(c.get<std::string>(), 14);
  o << "\n";
  for (const auto& row : ts.value("rows", json::array())) {
    for (const auto& v : row) o << pad(v.is_number() ? fmt(v.get<double>(), "%.6g") : "-", 14);
    o << "\n";
  }
  return o.str();
}

std::string progress_line(const json& job, int width) {
  const json& p = job.value("progress", json::object());
  double f = num(p, "fraction", 0);
  if (f < 0) f = 0;
  if (f > 1) f = 1;
  int filled = static_cast<int>(std::floor(f * width));
  std::string bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
  std::ostringstream o;
  o << bar << " " << fmt(100 * f, "%5.1f") << "%  strain " << fmt(num(p, "strain"), "%.4f")
    << "/" << fmt(num(p, "target_strain"), "%.4g") << "  eta_r " << fmt(num(p, "eta_r"), "%.4g")
    << "  left " << format_duration(num(p, "seconds_left")) << "  " << str(job, "state");
  return o.str();
}

}  // namespace lfdemctl
