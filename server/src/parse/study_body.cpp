// POST /v1/studies/jamming's body and a study's points (study_body.hpp).
#include "parse/study_body.hpp"

#include <algorithm>
#include <cmath>

namespace lfdem::server {

using nlohmann::json;

namespace {

const char* const kStudyKeys[] = {"name",    "base",          "phi_range",        "windows",
                                  "target_error", "budget_core_hours", "initial_phi"};

bool finite_number(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

// [lo, hi] with lo < hi, both finite and inside (min, max); a 400 naming `field` otherwise.
Outcome<std::array<double, 2>> range_of(const json& v, const std::string& field, double min,
                                        double max, const std::string& what) {
  const std::string want = field + " must be [lo, hi] with " + what;
  if (!v.is_array() || v.size() != 2 || !finite_number(v[0]) || !finite_number(v[1]))
    return Problem::bad_request(want + ", got " + v.dump().substr(0, 80), field);
  const double lo = v[0].get<double>(), hi = v[1].get<double>();
  if (!(lo > min && hi < max && lo < hi))
    return Problem::bad_request(want + ", got " + v.dump().substr(0, 80), field);
  return std::array<double, 2>{lo, hi};
}

Outcome<double> positive(const json& body, const std::string& key, double max,
                         const std::string& what) {
  if (!body.contains(key)) return Problem::bad_request(key + " is required (" + what + ")", key);
  const json& v = body[key];
  if (!finite_number(v) || v.get<double>() <= 0 || v.get<double>() > max)
    return Problem::bad_request(key + " must be a number in (0, " + json(max).dump() + "] (" +
                                    what + "), got " + v.dump().substr(0, 80),
                                key);
  return v.get<double>();
}

}  // namespace

double study_phi(double phi) { return std::round(phi * 1e4) / 1e4; }

int study_regime_of(const JammingStudyRequest& r, double stress) {
  for (int g = 0; g < analysis::kStudyRegimes; ++g)
    if (std::fabs(stress - r.stress[g]) <= 1e-9 * std::max(1.0, r.stress[g])) return g;
  return -1;
}

json JammingStudyRequest::stored() const {
  json w = json::object();
  for (int g = 0; g < analysis::kStudyRegimes; ++g)
    w[analysis::study_regime_name(g)] = {windows[g][0], windows[g][1]};
  return json{{"name", name},
              {"base", base},
              {"phi_range", {plan.phi_lo, plan.phi_hi}},
              {"windows", std::move(w)},
              {"target_error", plan.target_error},
              {"budget_core_hours", plan.budget_core_hours},
              {"initial_phi", plan.initial_phi}};
}

Outcome<store::NewSweepPoint> study_point(const JammingStudyRequest& r, int regime, double phi,
                                          int replica, const std::string& job_name,
                                          const SubmissionCheck& check) {
  const SweepAxes axes = {{kStudyPhiPath, {}}, {kStudyStressPath, {}}};
  const std::vector<json> combo = {json(study_phi(phi)), json(r.stress[regime])};
  auto built = build_points(r.base, axes, {combo}, replica + 1, 0, check);
  if (!built.ok()) return built.problem();
  const BuiltPoint& b = built->back();
  store::NewSweepPoint p;
  p.values = b.values.dump();
  p.replica = b.replica;
  p.job_spec = b.submission.spec_text;
  p.target_strain = b.submission.target_strain;
  p.job_name = job_name;
  p.priority = b.submission.priority;
  return p;
}

Outcome<JammingStudyRequest> jamming_study_from_body(const json& body,
                                                     const SubmissionCheck& check) {
  if (!body.is_object()) return Problem::bad_request("the body must be a JSON object", "study");
  for (auto it = body.begin(); it != body.end(); ++it)
    if (std::find(std::begin(kStudyKeys), std::end(kStudyKeys), it.key()) == std::end(kStudyKeys))
      return Problem::bad_request("unknown key " + it.key() +
                                      " (a jamming study has name, base, phi_range, windows, "
                                      "target_error, budget_core_hours, initial_phi)",
                                  it.key());
  JammingStudyRequest r;
  if (body.contains("name")) {
    if (!body["name"].is_string() || body["name"].get<std::string>().size() > 200)
      return Problem::bad_request("name must be a string of at most 200 characters", "name");
    r.name = body["name"].get<std::string>();
  }
  if (!body.contains("base") || !body["base"].is_object())
    return Problem::bad_request("base must be a run spec object (the study sets its "
                                "configuration.generate.phi and control.stress)", "base");
  r.base = body["base"];
  const json& base = r.base;
  if (!base.contains("configuration") || !base["configuration"].is_object() ||
      !base["configuration"].contains("generate") ||
      !base["configuration"]["generate"].is_object())
    return Problem::bad_request("base.configuration.generate is required: the study places its "
                                "points by the generator's phi", "base.configuration.generate");
  if (base.contains("until"))
    return Problem::bad_request("base.until: a study's runs have a fixed strain (it extends "
                                "noisy ones), remove until", "base.until");
  if (base.contains("control") && base["control"].is_object() && base["control"].contains("rate"))
    return Problem::bad_request("base.control.rate: a jamming study runs under stress control "
                                "(it sets control.stress in each window)", "base.control.rate");
  if (!body.contains("phi_range"))
    return Problem::bad_request("phi_range is required ([lo, hi], the volume fractions the study "
                                "may place points in)", "phi_range");
  auto phi = range_of(body["phi_range"], "phi_range", 0, 0.74, "0 < lo < hi < 0.74");
  if (!phi.ok()) return phi.problem();
  r.plan.phi_lo = phi.value()[0];
  r.plan.phi_hi = phi.value()[1];
  if (!body.contains("windows") || !body["windows"].is_object())
    return Problem::bad_request("windows must be {\"frictionless\": [lo, hi], \"frictional\": "
                                "[lo, hi]} (sigma/sigma0)", "windows");
  for (auto it = body["windows"].begin(); it != body["windows"].end(); ++it)
    if (it.key() != "frictionless" && it.key() != "frictional")
      return Problem::bad_request("unknown window windows." + it.key() +
                                      " (windows has frictionless and frictional)",
                                  "windows." + it.key());
  for (int g = 0; g < analysis::kStudyRegimes; ++g) {
    const std::string key = analysis::study_regime_name(g);
    const std::string field = "windows." + key;
    if (!body["windows"].contains(key))
      return Problem::bad_request(field + " is required ([lo, hi] in sigma/sigma0)", field);
    auto w = range_of(body["windows"][key], field, 0, 1e12, "0 < lo < hi (sigma/sigma0)");
    if (!w.ok()) return w.problem();
    r.windows[g] = w.value();
    r.stress[g] = std::sqrt(w.value()[0] * w.value()[1]);
  }
  if (r.windows[0][1] > r.windows[1][0])
    return Problem::bad_request("windows.frictional must lie above windows.frictionless (its lo "
                                "at least the frictionless hi)", "windows.frictional");
  auto target = positive(body, "target_error", 0.1, "the standard error wanted on each phi_J");
  if (!target.ok()) return target.problem();
  r.plan.target_error = target.value();
  auto budget = positive(body, "budget_core_hours", 1e6,
                         "core-hours: the jobs' wall seconds / 3600, summed");
  if (!budget.ok()) return budget.problem();
  r.plan.budget_core_hours = budget.value();
  if (body.contains("initial_phi")) {
    const json& n = body["initial_phi"];
    if (!n.is_number_integer() || n.get<long long>() < 1 || n.get<long long>() > kMaxInitialPhi)
      return Problem::bad_request("initial_phi must be an integer in [1, " +
                                      std::to_string(kMaxInitialPhi) +
                                      "] (the first design's phi per regime)",
                                  "initial_phi");
    r.plan.initial_phi = n.get<int>();
  }
  // The base as each run gets it: checked once here at the lowest phi and the first stress,
  // so that a refused base names its own field.
  json probe = base;
  probe["configuration"]["generate"]["phi"] = study_phi(r.plan.phi_lo);
  if (!probe.contains("control") || !probe["control"].is_object()) probe["control"] = json::object();
  probe["control"]["stress"] = r.stress[0];
  auto sub = check(probe);
  if (!sub.ok()) {
    Problem p = sub.problem();
    return Problem::bad_request("the base spec is refused: " + p.detail,
                                p.field.empty() ? "base" : "base." + p.field);
  }
  const json canon = json::parse(sub->spec_text, nullptr, false);
  r.plan.initial_strain = sub->target_strain;
  if (canon.is_object() && canon.contains("analysis") && canon["analysis"].is_object() &&
      canon["analysis"].contains("discard_strain") &&
      canon["analysis"]["discard_strain"].is_number())
    r.plan.discard_strain = canon["analysis"]["discard_strain"].get<double>();
  if (!(r.plan.initial_strain > r.plan.discard_strain))
    return Problem::bad_request("base.strain must exceed analysis.discard_strain (" +
                                    json(r.plan.discard_strain).dump() +
                                    "): a run needs a steady window",
                                "base.strain");
  return r;
}

}  // namespace lfdem::server
