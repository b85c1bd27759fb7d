// The analysis API's logic (analysis_service.hpp).
#include "lfdem/server/analysis_service.hpp"

#include <cmath>

#include "lfdem/analysis/msd.hpp"
#include "lfdem/server/spec_bridge.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(); }

std::string element(const std::string& field, std::size_t i) {
  return field + "[" + std::to_string(i) + "]";
}

}  // namespace

Outcome<std::vector<analysis::JammingPoint>> parse_jamming_points(const json& points,
                                                                  const std::string& field) {
  if (!points.is_array())
    return Problem::bad_request(field + " must be an array of [phi, eta_r] pairs", field);
  std::vector<analysis::JammingPoint> out;
  out.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& p = points[i];
    const std::string f = element(field, i);
    if (!p.is_array() || p.size() != 2)
      return Problem::bad_request(f + " must be a pair [phi, eta_r]", f);
    for (std::size_t k = 0; k < 2; ++k)
      if (!p[k].is_number())
        return Problem::bad_request(element(f, k) + " must be a number (" +
                                        (k == 0 ? "phi" : "eta_r") + ")",
                                    element(f, k));
    out.push_back({p[0].get<double>(), p[1].get<double>()});
  }
  return out;
}

Outcome<json> jamming_fit_reply(const std::vector<analysis::JammingPoint>& points,
                                const std::string& field) {
  const analysis::JammingFitOutcome o = analysis::fit_jamming(points);
  if (!o.ok) {
    std::string f = field;
    if (o.problem.point != analysis::FitProblem::npos) {
      f = element(field, o.problem.point);
      if (o.problem.component >= 0) f = element(f, static_cast<std::size_t>(o.problem.component));
    }
    return Problem::bad_request(f + ": " + o.problem.reason, f);
  }
  json pts = json::array(), residuals = json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    pts.push_back(json::array({points[i].phi, points[i].eta_r}));
    residuals.push_back(number_or_null(o.fit.residuals[i]));
  }
  json doc;
  doc["phi_j"] = o.fit.phi_j;
  doc["std_error"] = number_or_null(o.fit.std_error);
  doc["rss"] = number_or_null(o.fit.rss);
  doc["residuals"] = std::move(residuals);
  doc["points"] = std::move(pts);
  doc["law"] = "eta_r = (1 - phi/phi_j)^-2; least squares on eta_r; residual = eta_r - law";
  doc["warning"] = o.fit.warning.empty() ? json() : json(o.fit.warning);
  return doc;
}

Outcome<json> jamming_fit_request(const json& body) {
  if (!body.is_object())
    return Problem::bad_request("the body must be {\"points\": [[phi, eta_r], ...]}", "points");
  for (auto it = body.begin(); it != body.end(); ++it) {
    const std::string& k = it.key();
    if (k == "sweep" || k == "stress_min" || k == "stress_max")
      return Problem::bad_request(
          "the {\"sweep\": ID, \"stress_min\", \"stress_max\"} form is not available in this "
          "build; send {\"points\": [[phi, eta_r], ...]}",
          "sweep");
    if (k != "points") return Problem::bad_request("unknown key " + k, k);
  }
  if (!body.contains("points"))
    return Problem::bad_request("points is required: [[phi, eta_r], ...]", "points");
  auto points = parse_jamming_points(body["points"]);
  if (!points.ok()) return points.problem();
  return jamming_fit_reply(points.value());
}

const std::vector<MsdSeries>& msd_series() {
  static const std::vector<MsdSeries> kSeries = {{"small", "y", "msd_y_small"},
                                                 {"small", "z", "msd_z_small"},
                                                 {"large", "y", "msd_y_large"},
                                                 {"large", "z", "msd_z_large"}};
  return kSeries;
}

Outcome<json> msd_document(const JobService& service, const std::string& id) {
  auto window = service.discard_strain(id);
  if (!window.ok()) return window.problem();
  const double discard = window.value();

  std::string columns;
  for (const MsdSeries& s : msd_series()) columns += (columns.empty() ? "" : ",") + std::string(s.column);
  auto table = service.timeseries(id, columns, "");
  if (!table.ok()) return table.problem();
  const Table& t = table.value();

  std::vector<double> strain;
  strain.reserve(t.rows.size());
  for (const auto& r : t.rows) strain.push_back(r[0]);
  json species = json::object(), slopes = json::object();
  for (std::size_t k = 0; k < msd_series().size(); ++k) {
    const MsdSeries& s = msd_series()[k];
    std::vector<double> msd;
    msd.reserve(t.rows.size());
    for (const auto& r : t.rows) msd.push_back(r[k + 1]);  // column 0 is strain
    const analysis::MsdSlope m = analysis::msd_slope(strain, msd, discard);
    json values = json::array();
    for (double v : msd) values.push_back(number_or_null(v));
    species[s.species][s.axis] = std::move(values);
    slopes[s.species][s.axis] = json{{"slope", number_or_null(m.slope)},
                                     {"std_error", number_or_null(m.std_error)},
                                     {"from_strain", number_or_null(m.from_strain)},
                                     {"to_strain", number_or_null(m.to_strain)}};
  }
  json strain_json = json::array();
  for (double v : strain) strain_json.push_back(number_or_null(v));
  json doc;
  doc["id"] = id;
  doc["discard_strain"] = discard;
  doc["strain"] = std::move(strain_json);
  doc["species"] = std::move(species);
  doc["slopes"] = std::move(slopes);
  return doc;
}

}  // namespace lfdem::server
