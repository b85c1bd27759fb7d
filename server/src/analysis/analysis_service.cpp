// The analysis API's logic (analysis_service.hpp).
#include "lfdem/server/analysis_service.hpp"

#include <algorithm>
#include <cmath>

#include "lfdem/analysis/msd.hpp"
#include "lfdem/server/json_number.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

std::string element(const std::string& field, std::size_t i) {
  return field + "[" + std::to_string(i) + "]";
}

}  // namespace

Outcome<std::vector<analysis::JammingPoint>> parse_jamming_points(const json& points,
                                                                  const std::string& field) {
  if (!points.is_array())
    return Problem::bad_request(
        field + " must be an array of [phi, eta_r] pairs or [phi, eta_r, eta_r_se] triples", field);
  std::vector<analysis::JammingPoint> out;
  out.reserve(points.size());
  const char* names[3] = {"phi", "eta_r", "eta_r_se"};
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& p = points[i];
    const std::string f = element(field, i);
    if (!p.is_array() || p.size() < 2 || p.size() > 3)
      return Problem::bad_request(f + " must be a pair [phi, eta_r] or a triple [phi, eta_r, "
                                      "eta_r_se]", f);
    for (std::size_t k = 0; k < p.size(); ++k)
      if (!p[k].is_number())
        return Problem::bad_request(element(f, k) + " must be a number (" + names[k] + ")",
                                    element(f, k));
    analysis::JammingPoint jp{p[0].get<double>(), p[1].get<double>()};
    if (p.size() == 3) jp.eta_r_se = p[2].get<double>();
    out.push_back(jp);
  }
  return out;
}

const std::vector<std::string>& jamming_fit_option_keys() {
  static const std::vector<std::string> kKeys = {"weights", "exponent", "prefactor", "seed"};
  return kKeys;
}

Outcome<analysis::FitWeights> fit_weights_of(const json& body) {
  if (!body.contains("weights")) return analysis::FitWeights::kAuto;
  const json& w = body["weights"];
  if (w == "se") return analysis::FitWeights::kStdError;
  if (w == "none") return analysis::FitWeights::kNone;
  return Problem::bad_request("weights must be \"se\" (each point by 1/eta_r_se^2) or \"none\" "
                              "(the paper's unweighted least squares), got " + w.dump(),
                              "weights");
}

Outcome<analysis::JammingFitOptions> jamming_fit_options(const json& body) {
  analysis::JammingFitOptions o;
  auto w = fit_weights_of(body);
  if (!w.ok()) return w.problem();
  o.weights = w.value();
  struct Free {
    const char* key;
    bool* fit;
    double* value;
    const char* what;
  };
  for (const Free& f : {Free{"exponent", &o.fit_exponent, &o.exponent, "alpha"},
                        Free{"prefactor", &o.fit_prefactor, &o.prefactor, "A"}}) {
    if (!body.contains(f.key)) continue;
    const json& v = body[f.key];
    if (v == "fit") {
      *f.fit = true;
    } else if (v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() > 0) {
      *f.value = v.get<double>();
    } else {
      return Problem::bad_request(std::string(f.key) + " must be \"fit\" (" + f.what +
                                      " free) or a number > 0 (" + f.what + " fixed), got " +
                                      v.dump(),
                                  f.key);
    }
  }
  if (body.contains("seed")) {
    const json& v = body["seed"];
    if (!v.is_number_integer() || v.get<long long>() < 0)
      return Problem::bad_request("seed must be an integer >= 0 (the bootstrap's generator)",
                                  "seed");
    o.seed = v.get<std::uint64_t>();
  }
  return o;
}

Outcome<json> jamming_fit_reply(const std::vector<analysis::JammingPoint>& points,
                                const analysis::JammingFitOptions& options,
                                const std::string& field) {
  const analysis::JammingFitOutcome o = analysis::fit_jamming(points, options);
  if (!o.ok) {
    std::string f = field;
    if (o.problem.point != analysis::FitProblem::npos) {
      f = element(field, o.problem.point);
      if (o.problem.component >= 0) f = element(f, static_cast<std::size_t>(o.problem.component));
    }
    return Problem::bad_request(f + ": " + o.problem.reason, f);
  }
  json pts = json::array(), residuals = json::array(), normalized = json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    json pt = json::array({points[i].phi, points[i].eta_r});
    if (!std::isnan(points[i].eta_r_se)) pt.push_back(points[i].eta_r_se);
    pts.push_back(std::move(pt));
    residuals.push_back(finite_or_null(o.fit.residuals[i]));
    normalized.push_back(finite_or_null(o.fit.normalized_residuals[i]));
  }
  const bool weighted = o.fit.weights == analysis::FitWeights::kStdError;
  json doc;
  doc["phi_j"] = o.fit.phi_j;
  doc["std_error"] = finite_or_null(o.fit.std_error);
  doc["bootstrap_std_error"] = finite_or_null(o.fit.bootstrap_std_error);
  doc["chi2_per_dof"] = finite_or_null(o.fit.chi2_per_dof);
  doc["dof"] = o.fit.dof;
  doc["weights"] = analysis::fit_weights_name(o.fit.weights);
  doc["exponent"] = {{"value", o.fit.exponent},
                     {"std_error", finite_or_null(o.fit.exponent_std_error)}};
  doc["prefactor"] = {{"value", o.fit.prefactor},
                      {"std_error", finite_or_null(o.fit.prefactor_std_error)}};
  doc["rss"] = finite_or_null(o.fit.rss);
  doc["residuals"] = std::move(residuals);
  doc["normalized_residuals"] = std::move(normalized);
  doc["points"] = std::move(pts);
  doc["law"] = std::string("eta_r = A (1 - phi/phi_j)^-alpha; ") +
               (weighted ? "least squares weighted by 1/eta_r_se^2"
                         : "unweighted least squares on eta_r") +
               "; residual = eta_r - law; normalized residual = residual / " +
               (weighted ? "eta_r_se" : "sqrt(rss/dof)");
  doc["warning"] = o.fit.warning.empty() ? json() : json(o.fit.warning);
  return doc;
}

Outcome<json> jamming_fit_request(const json& body) {
  if (!body.is_object())
    return Problem::bad_request("the body must be {\"points\": [[phi, eta_r], ...]}", "points");
  const auto& opts = jamming_fit_option_keys();
  for (auto it = body.begin(); it != body.end(); ++it) {
    const std::string& k = it.key();
    if (k == "sweep" || k == "stress_min" || k == "stress_max")
      return Problem::bad_request(
          "the {\"sweep\": ID, \"stress_min\", \"stress_max\"} form is not available in this "
          "build; send {\"points\": [[phi, eta_r], ...]}",
          "sweep");
    if (k != "points" && std::find(opts.begin(), opts.end(), k) == opts.end())
      return Problem::bad_request("unknown key " + k + " (the points form has points, weights, "
                                  "exponent, prefactor, seed)", k);
  }
  if (!body.contains("points"))
    return Problem::bad_request("points is required: [[phi, eta_r], ...]", "points");
  auto points = parse_jamming_points(body["points"]);
  if (!points.ok()) return points.problem();
  auto options = jamming_fit_options(body);
  if (!options.ok()) return options.problem();
  return jamming_fit_reply(points.value(), options.value());
}

Outcome<json> wyart_cates_reply(const std::vector<analysis::FlowPoint>& points,
                                analysis::FitWeights weights, const std::string& field) {
  const analysis::WyartCatesOutcome o = analysis::fit_wyart_cates(points, weights);
  if (!o.ok) {
    std::string f = field;
    if (o.problem.point != analysis::FitProblem::npos) {
      f = element(field, o.problem.point);
      if (o.problem.component >= 0) f = element(f, static_cast<std::size_t>(o.problem.component));
    }
    return Problem::bad_request(f + ": " + o.problem.reason, f);
  }
  const auto& names = analysis::wyart_cates_parameter_names();
  const analysis::WyartCatesParams& p = o.fit.params;
  const double values[4] = {p.phi_j0, p.phi_jmu, p.sigma_star, p.beta};
  json doc, errors = json::object(), corr = json::object();
  for (int a = 0; a < 4; ++a) {
    doc[names[a]] = values[a];
    errors[names[a]] = finite_or_null(o.fit.std_errors[a]);
    for (int b = 0; b < 4; ++b) corr[names[a]][names[b]] = finite_or_null(o.fit.correlation[a][b]);
  }
  json residuals = json::array(), normalized = json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    residuals.push_back(finite_or_null(o.fit.residuals[i]));
    normalized.push_back(finite_or_null(o.fit.normalized_residuals[i]));
  }
  doc["std_errors"] = std::move(errors);
  doc["correlation"] = std::move(corr);
  doc["chi2_per_dof"] = finite_or_null(o.fit.chi2_per_dof);
  doc["dof"] = o.fit.dof;
  doc["weights"] = analysis::fit_weights_name(o.fit.weights);
  doc["residuals"] = std::move(residuals);
  doc["normalized_residuals"] = std::move(normalized);
  doc["law"] = "eta_r = (1 - phi/phi_J(sigma))^-2, phi_J(sigma) = f phi_jmu + (1 - f) phi_j0, "
               "f = exp(-(sigma_star/sigma)^beta); residual = eta_r - law";
  doc["warning"] = o.fit.warning.empty() ? json() : json(o.fit.warning);
  return doc;
}

Outcome<json> wyart_cates_request(const json& body) {
  if (!body.is_object())
    return Problem::bad_request(
        "the body must be {\"points\": [[phi, sigma, eta_r, eta_r_se], ...]} or {\"sweep\": ID}",
        "points");
  for (auto it = body.begin(); it != body.end(); ++it)
    if (it.key() != "points" && it.key() != "weights")
      return Problem::bad_request("unknown key " + it.key() + " (the points form has points, "
                                  "weights; the sweep form sweep, weights)", it.key());
  if (!body.contains("points"))
    return Problem::bad_request("points is required: [[phi, sigma, eta_r, eta_r_se], ...]",
                                "points");
  const json& pts = body["points"];
  if (!pts.is_array())
    return Problem::bad_request("points must be an array of [phi, sigma, eta_r, eta_r_se]", "points");
  std::vector<analysis::FlowPoint> points;
  const char* names[4] = {"phi", "sigma", "eta_r", "eta_r_se"};
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const json& p = pts[i];
    const std::string f = element("points", i);
    if (!p.is_array() || p.size() < 3 || p.size() > 4)
      return Problem::bad_request(
          f + " must be [phi, sigma, eta_r, eta_r_se] (or [phi, sigma, eta_r] unweighted)", f);
    for (std::size_t k = 0; k < p.size(); ++k)
      if (!p[k].is_number())
        return Problem::bad_request(element(f, k) + " must be a number (" + names[k] + ")",
                                    element(f, k));
    analysis::FlowPoint fp{p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
    if (p.size() == 4) fp.eta_r_se = p[3].get<double>();
    points.push_back(fp);
  }
  auto w = fit_weights_of(body);
  if (!w.ok()) return w.problem();
  auto doc = wyart_cates_reply(points, w.value());
  if (!doc.ok()) return doc;
  json out = doc.value();
  out["points"] = pts;
  return out;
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
    for (double v : msd) values.push_back(finite_or_null(v));
    species[s.species][s.axis] = std::move(values);
    slopes[s.species][s.axis] = json{{"slope", finite_or_null(m.slope)},
                                     {"std_error", finite_or_null(m.std_error)},
                                     {"from_strain", finite_or_null(m.from_strain)},
                                     {"to_strain", finite_or_null(m.to_strain)}};
  }
  json strain_json = json::array();
  for (double v : strain) strain_json.push_back(finite_or_null(v));
  json doc;
  doc["id"] = id;
  doc["discard_strain"] = discard;
  doc["strain"] = std::move(strain_json);
  doc["species"] = std::move(species);
  doc["slopes"] = std::move(slopes);
  return doc;
}

}  // namespace lfdem::server
