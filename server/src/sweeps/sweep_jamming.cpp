// The sweep forms of the fits: POST /v1/analysis/jamming-fit with {"sweep": ID, "stress_min",
// "stress_max"} (or "rate_min", "rate_max") and POST /v1/analysis/wyart-cates with {"sweep":
// ID}. Both read the sweep table (build_sweep_table, the same numbers as GET .../table and
// /result) through analysis::read_flow_table, so that they fit the aggregated rows of a sweep
// with replicas and select points by their measured stress or rate, under either control.
#include <algorithm>
#include <cmath>
#include <map>

#include "lfdem/analysis/flow_table.hpp"
#include "lfdem/number_text.hpp"
#include "lfdem/server/analysis_service.hpp"
#include "lfdem/server/json_number.hpp"
#include "lfdem/server/sweep_service.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

// A fit's refusal of the points built from a sweep names the sweep: the points are the
// table's, not the request's.
Problem about_the_sweep(Problem p) {
  if (p.field.rfind("sweep", 0) == 0 && p.field != "sweep") {
    p.detail = "the sweep's fitted points: " + p.detail;
    p.field = "sweep";
  }
  return p;
}

struct SweepRows {
  SweepTable table;
  analysis::FlowTableRead read;
  // Per fitted row, the job ids behind it (its own, or its replicas' for an aggregated row).
  std::vector<json> job_ids;
};

Outcome<SweepRows> sweep_rows(const JobService& jobs, const json& body) {
  if (!body.contains("sweep") || !body.at("sweep").is_string())
    return Problem::bad_request("sweep must be a sweep id, e.g. \"s-000001\"", "sweep");
  const std::string id = body.at("sweep").get<std::string>();
  auto table = build_sweep_table(jobs, id);
  if (!table.ok()) {
    Problem p = table.problem();
    p.field = "sweep";
    return p;
  }
  SweepRows r;
  r.table = std::move(table.value());
  const auto text = r.table.text_rows();
  r.read = analysis::read_flow_table(r.table.columns, text);
  if (!r.read.ok) return Problem::bad_request("sweep " + id + ": " + r.read.error, "sweep");
  // The replicas of an aggregated row are the rows before it with the same axis values.
  std::size_t job_col = 0, first_fixed = 0;
  for (std::size_t i = 0; i < r.table.columns.size(); ++i) {
    if (r.table.columns[i] == "job_id") job_col = i;
    if (r.table.columns[i] == "replica" && !first_fixed) first_fixed = i;
  }
  auto axes_key = [&](std::size_t row) {
    std::string k;
    for (std::size_t c = 1; c < first_fixed; ++c) k += text[row][c] + "\x1f";
    return k;
  };
  for (const analysis::TablePoint& p : r.read.points) {
    json ids = json::array();
    if (r.table.rows[p.row][job_col].is_string()) {
      ids.push_back(r.table.rows[p.row][job_col]);
    } else {
      const std::string key = axes_key(p.row);
      for (std::size_t k = 0; k < p.row; ++k)
        if (r.table.rows[k][job_col].is_string() && axes_key(k) == key)
          ids.push_back(r.table.rows[k][job_col]);
    }
    r.job_ids.push_back(std::move(ids));
  }
  return r;
}

}  // namespace

Outcome<json> sweep_jamming_fit(const JobService& jobs, const json& body) {
  const auto& opts = jamming_fit_option_keys();
  for (auto it = body.begin(); it != body.end(); ++it) {
    const std::string& k = it.key();
    if (k != "sweep" && k != "stress_min" && k != "stress_max" && k != "rate_min" &&
        k != "rate_max" && std::find(opts.begin(), opts.end(), k) == opts.end())
      return Problem::bad_request("unknown key " + k + " (the sweep form has sweep, stress_min, "
                                  "stress_max or rate_min, rate_max, and weights, exponent, "
                                  "prefactor, seed)", k);
  }
  if (!body.contains("sweep") || !body.at("sweep").is_string())
    return Problem::bad_request("sweep must be a sweep id, e.g. \"s-000001\"", "sweep");
  const bool by_rate = body.contains("rate_min") || body.contains("rate_max");
  if (by_rate && (body.contains("stress_min") || body.contains("stress_max")))
    return Problem::bad_request("give a stress window (stress_min, stress_max) or a rate window "
                                "(rate_min, rate_max), not both", "rate_min");
  analysis::FlowWindow window;
  window.by = by_rate ? analysis::FlowWindow::By::kRate : analysis::FlowWindow::By::kStress;
  const std::string w = analysis::flow_window_name(window.by);
  const std::string names[2] = {w + "_min", w + "_max"};
  double bounds[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    if (!body.contains(names[i]) || !body[names[i]].is_number() ||
        !std::isfinite(body[names[i]].get<double>()))
      return Problem::bad_request(names[i] + " must be a number (" +
                                      (by_rate ? "gamma_dot/gamma0_dot" : "sigma/sigma0") +
                                      ", compared with the measured " +
                                      (by_rate ? "shear_rate_mean" : "shear_stress_mean") + ")",
                                  names[i]);
    bounds[i] = body[names[i]].get<double>();
  }
  if (bounds[0] > bounds[1])
    return Problem::bad_request(names[0] + " must not exceed " + names[1], names[0]);
  window.lo = bounds[0];
  window.hi = bounds[1];
  auto options = jamming_fit_options(body);
  if (!options.ok()) return options.problem();
  auto rows = sweep_rows(jobs, body);
  if (!rows.ok()) return rows.problem();
  const std::string id = body.at("sweep").get<std::string>();
  const analysis::PhiGroups all = analysis::group_by_phi(rows->read.points, window);
  // A phi whose pooled eta_r is not above the law's floor (1 by default) is left out of the fit
  // and listed (sweep.left_out). (The study planner also leaves such runs out, but run by run,
  // before pooling.)
  const double floor = analysis::jamming_eta_floor(options.value());
  const analysis::FittableGroups fittable = analysis::fittable_groups(all, floor);
  const analysis::PhiGroups& groups = fittable.kept;
  const std::vector<std::size_t>& left_out = fittable.left_out;
  if (all.points.empty())
    return Problem::bad_request(
        "sweep " + id + " has no completed point with a generated phi and an eta_r mean whose "
        "measured " + w + " lies in [" + body[names[0]].dump() + ", " + body[names[1]].dump() + "]",
        "sweep");
  // The fit is over phi values (the points of one phi pooled), not the sweep's points: say so,
  // with the phis found, rather than "at least 3 points, got 2" of a sweep of eight points.
  if (groups.points.size() < 3) {
    std::string found;
    for (const auto& p : groups.points) found += (found.empty() ? "" : ", ") + shortest_text(p.phi);
    return Problem::bad_request(
        "sweep " + id + ": the jamming fit needs at least 3 phi values with a completed point "
        "whose measured " + w + " lies in [" + shortest_text(bounds[0]) + ", " +
        shortest_text(bounds[1]) + "] and an eta_r above " + shortest_text(floor) + ", and has " +
        std::to_string(groups.points.size()) + " (phi " + found + ")" +
        (left_out.empty() ? std::string()
                          : "; " + std::to_string(left_out.size()) + " more with eta_r not above " +
                                shortest_text(floor) + " are left out") +
        ": add phi values to the sweep (lfdemctl sweep add " + id + " FILE, FILE holding {\"axes\": "
        "{\"configuration.generate.phi\": [...]}}) or widen the window",
        "sweep");
  }
  // Row index -> fitted point, for the job ids of each group.
  std::map<std::size_t, std::size_t> point_of_row;
  for (std::size_t i = 0; i < rows->read.points.size(); ++i)
    point_of_row[rows->read.points[i].row] = i;
  auto group_doc = [&](const analysis::PhiGroups& from, std::size_t g) {
    json ids = json::array();
    for (std::size_t row : from.members[g])
      for (const json& j : rows->job_ids[point_of_row[row]]) ids.push_back(j);
    return json{{"phi", from.points[g].phi},
                {"eta_r", finite_or_null(from.points[g].eta_r)},
                {"eta_r_se", finite_or_null(from.points[g].eta_r_se)},
                {"points", from.members[g].size()},
                {"job_ids", std::move(ids)}};
  };
  json group_docs = json::array(), left_out_docs = json::array();
  for (std::size_t g = 0; g < groups.points.size(); ++g) group_docs.push_back(group_doc(groups, g));
  for (std::size_t g : left_out) {
    json doc = group_doc(all, g);
    doc["reason"] = "eta_r is not above " + shortest_text(floor) + ", where the law has no phi";
    left_out_docs.push_back(std::move(doc));
  }
  auto reply = jamming_fit_reply(groups.points, options.value(), "sweep");
  if (!reply.ok()) return about_the_sweep(reply.problem());
  json doc = reply.value();
  doc["sweep"] = {{"id", id}, {"window", w}, {names[0], bounds[0]}, {names[1], bounds[1]},
                  {"groups", std::move(group_docs)}, {"left_out", std::move(left_out_docs)}};
  return doc;
}

Outcome<json> sweep_wyart_cates(const JobService& jobs, const json& body) {
  for (auto it = body.begin(); it != body.end(); ++it)
    if (it.key() != "sweep" && it.key() != "weights")
      return Problem::bad_request("unknown key " + it.key() + " (the sweep form has sweep, "
                                  "weights)", it.key());
  auto weights = fit_weights_of(body);
  if (!weights.ok()) return weights.problem();
  auto rows = sweep_rows(jobs, body);
  if (!rows.ok()) return rows.problem();
  const auto& pts = rows->read.points;
  auto reply = wyart_cates_reply(analysis::flow_points(pts), weights.value(), "sweep");
  if (!reply.ok()) return about_the_sweep(reply.problem());
  json doc = reply.value();
  const analysis::WyartCatesParams p{doc.value("phi_j0", 0.0), doc.value("phi_jmu", 0.0),
                                     doc.value("sigma_star", 0.0), doc.value("beta", 0.0)};
  json points = json::array();
  for (std::size_t i = 0; i < pts.size(); ++i)
    points.push_back({{"phi", pts[i].phi},
                      {"sigma", finite_or_null(pts[i].sigma)},
                      {"sigma_se", finite_or_null(pts[i].sigma_se)},
                      {"rate", finite_or_null(pts[i].rate)},
                      {"eta_r", pts[i].eta_r},
                      {"eta_r_se", finite_or_null(pts[i].eta_r_se)},
                      {"replicas", pts[i].replicas},
                      {"f_measured", finite_or_null(pts[i].frictional_fraction)},
                      {"f_fit", finite_or_null(analysis::wyart_cates_fraction(
                                    pts[i].sigma, p.sigma_star, p.beta))},
                      {"phi_j_fit", finite_or_null(analysis::wyart_cates_phi_j(pts[i].sigma, p))},
                      {"job_ids", rows->job_ids[i]}});
  doc["points"] = std::move(points);
  doc["sweep"] = body.at("sweep");
  return doc;
}

}  // namespace lfdem::server
