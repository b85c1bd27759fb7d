// The sweep form of POST /v1/analysis/jamming-fit: {"sweep": ID, "stress_min": s1,
// "stress_max": s2}. For each volume fraction phi (configuration.generate.phi of the points'
// jobs) it averages eta_r over the completed points whose control.stress lies in [s1, s2],
// then fits phi_J on those (phi, mean eta_r) pairs with the analysis fit (jamming_fit_reply).
// The eta_r of a point is its job's /result eta_r mean, the same number as the sweep table.
#include <cmath>
#include <map>
#include <set>

#include "lfdem/server/analysis_service.hpp"
#include "lfdem/server/sweep_service.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

const json* at_path(const json& j, std::initializer_list<const char*> path) {
  const json* node = &j;
  for (const char* k : path) {
    if (!node->is_object() || !node->contains(k)) return nullptr;
    node = &(*node)[k];
  }
  return node;
}

}  // namespace

Outcome<json> sweep_jamming_fit(const JobService& jobs, const json& body) {
  for (auto it = body.begin(); it != body.end(); ++it)
    if (it.key() != "sweep" && it.key() != "stress_min" && it.key() != "stress_max")
      return Problem::bad_request("unknown key " + it.key() + " (the sweep form has sweep, "
                                  "stress_min, stress_max)", it.key());
  if (!body["sweep"].is_string())
    return Problem::bad_request("sweep must be a sweep id, e.g. \"s-000001\"", "sweep");
  double bounds[2] = {0, 0};
  const char* names[2] = {"stress_min", "stress_max"};
  for (int i = 0; i < 2; ++i) {
    if (!body.contains(names[i]) || !body[names[i]].is_number() ||
        !std::isfinite(body[names[i]].get<double>()))
      return Problem::bad_request(std::string(names[i]) + " must be a number (sigma/sigma0)",
                                  names[i]);
    bounds[i] = body[names[i]].get<double>();
  }
  if (bounds[0] > bounds[1])
    return Problem::bad_request("stress_min must not exceed stress_max", "stress_min");
  const std::string id = body["sweep"].get<std::string>();
  auto sweep = jobs.store().get_sweep(id);
  if (!sweep.ok()) return problem_from(sweep.status(), "sweep");

  struct Group {
    double sum = 0;
    int n = 0;
    json jobs = json::array();
  };
  std::map<double, Group> by_phi;  // ordered by phi
  std::set<std::string> seen;
  for (const auto& p : sweep->points) {
    if (!seen.insert(p.job_id).second) continue;  // one job serving two points counts once
    auto job = jobs.store().get(p.job_id);
    if (!job.ok() || job->state != store::JobState::kCompleted) continue;
    const json spec = json::parse(job->spec, nullptr, false);
    const json* stress = at_path(spec, {"control", "stress"});
    const json* phi = at_path(spec, {"configuration", "generate", "phi"});
    if (!stress || !phi || !stress->is_number() || !phi->is_number()) continue;
    const double s = stress->get<double>();
    if (s < bounds[0] || s > bounds[1]) continue;
    auto result = jobs.result(p.job_id);
    if (!result.ok()) continue;  // an unreadable job is left out, as the table marks it
    const json* eta = at_path(result.value(), {"quantities", "eta_r", "mean"});
    if (!eta || !eta->is_number()) continue;
    Group& g = by_phi[phi->get<double>()];
    g.sum += eta->get<double>();
    g.n += 1;
    g.jobs.push_back(p.job_id);
  }
  if (by_phi.empty())
    return Problem::bad_request(
        "sweep " + id + " has no completed stress-controlled point with a generated phi and an "
        "eta_r mean in stress [" + body["stress_min"].dump() + ", " + body["stress_max"].dump() +
        "]", "sweep");
  std::vector<analysis::JammingPoint> points;
  json groups = json::array();
  for (const auto& [phi, g] : by_phi) {
    points.push_back({phi, g.sum / g.n});
    groups.push_back({{"phi", phi}, {"eta_r", g.sum / g.n}, {"points", g.n}, {"job_ids", g.jobs}});
  }
  auto reply = jamming_fit_reply(points, "sweep");
  if (!reply.ok()) return reply.problem();
  json doc = reply.value();
  doc["sweep"] = {{"id", id}, {"stress_min", bounds[0]}, {"stress_max", bounds[1]},
                  {"groups", std::move(groups)}};
  return doc;
}

}  // namespace lfdem::server
