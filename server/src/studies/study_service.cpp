// The study API's operations and the daemon's study pass (study_service.hpp).
#include "lfdem/server/study_service.hpp"

#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "lfdem/server/json_number.hpp"
#include "lfdem/server/sweep_service.hpp"
#include "lfdem/store/checksum.hpp"
#include "parse/sweep_grid.hpp"
#include "studies/study_runs.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

// A member of a stored decision's detail, or `fallback` when it is missing or of another type
// (json::value would throw on a null).
double number_at(const json& j, const char* key, double fallback) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}
std::string text_at(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

json parsed(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  return j.is_discarded() ? json() : j;
}

// The planner's fits of the runs, as a decision records them:
// {regime: {phi_j, std_error, chi2_per_dof, error} | null}, error being what it steers by.
json planner_fits(const std::vector<analysis::StudyRun>& runs) {
  const analysis::StudyFits f = analysis::study_fits(runs);
  json out = json::object();
  for (int g = 0; g < analysis::kStudyRegimes; ++g) {
    const analysis::JammingFit& fit = f.fits[g].fit;
    out[analysis::study_regime_name(g)] =
        std::isfinite(f.error[g])
            ? json{{"phi_j", fit.phi_j}, {"std_error", fit.std_error},
                   {"chi2_per_dof", finite_or_null(fit.chi2_per_dof)},
                   {"error", f.error[g]}}
            : json();
  }
  return out;
}

// A jamming-fit reply's study_error (null without a fit).
json reply_error(const json& fit) {
  if (!fit.is_object() || !fit.value("std_error", json()).is_number()) return json();
  const json chi2 = fit.value("chi2_per_dof", json());
  return finite_or_null(analysis::study_error(fit["std_error"].get<double>(),
                                          chi2.is_number() ? chi2.get<double>() : analysis::StudyRun::kNaN));
}

// The zip axes of a study's sweep: its distinct (phi, stress) points in index order, plus
// `extra` when it is new.
std::string study_axes(const store::Sweep& sweep, const std::string& extra_values) {
  std::vector<std::string> seen;
  SweepAxes axes = {{kStudyPhiPath, {}}, {kStudyStressPath, {}}};
  auto add = [&](const std::string& text) {
    for (const auto& s : seen)
      if (s == text) return;
    seen.push_back(text);
    const json v = parsed(text);
    for (SweepAxis& a : axes)
      a.values.push_back(v.is_object() && v.contains(a.path) ? v[a.path] : json());
  };
  for (const auto& p : sweep.points) add(p.values);
  if (!extra_values.empty()) add(extra_values);
  return axes_to_store(axes).dump();
}

std::string job_name(const JammingStudyRequest& r, const std::string& action, int index) {
  return (r.name.empty() ? std::string("jamming study") : r.name) + " " + action + " #" +
         std::to_string(index);
}

}  // namespace

StudyService::StudyService(JobService& jobs, store::JobStore& store, ControlBoard& board)
    : jobs_(jobs), store_(store), board_(board) {}

Outcome<json> StudyService::submit_jamming(const json& body) {
  if (auto full = jobs_.refuse_when_disk_full()) return *full;
  const SubmissionCheck check = [this](const json& b) { return jobs_.prepare_submission(b); };
  auto req = jamming_study_from_body(body, check);
  if (!req.ok()) return req.problem();
  const JammingStudyRequest& r = req.value();
  store::NewStudy ns;
  ns.kind = "jamming";
  ns.request = r.stored().dump();
  ns.sweep.name = r.name.empty() ? "jamming study" : r.name;
  ns.sweep.mode = "zip";
  ns.sweep.replicas = 1;
  ns.sweep.base = r.base.dump();
  ns.sweep.body_hash = store::fnv1a64_hex(ns.request);
  const auto design = analysis::initial_study_design(r.plan);
  SweepAxes axes = {{kStudyPhiPath, {}}, {kStudyStressPath, {}}};
  for (std::size_t i = 0; i < design.size(); ++i) {
    const analysis::StudyDecision& d = design[i];
    const double phi = study_phi(d.phi);
    auto pt = study_point(r, d.regime, phi, 0, job_name(r, "add_phi", static_cast<int>(i)), check);
    if (!pt.ok()) {
      Problem p = pt.problem();
      p.detail = "the first design's point phi " + json(phi).dump() + ": " + p.detail;
      return p;
    }
    for (std::size_t k = 0; k < ns.sweep.points.size(); ++k)
      if (ns.sweep.points[k].values == pt->values)
        return Problem::bad_request("phi_range is too narrow: the first design's phi repeat at "
                                    "1e-4 (widen it or lower initial_phi)", "phi_range");
    ns.sweep.points.push_back(std::move(pt.value()));
    axes[0].values.push_back(phi);
    axes[1].values.push_back(r.stress[d.regime]);
    store::StudyDecisionRecord rec;
    rec.action = analysis::study_action_name(d.action);
    rec.detail = json{{"reason", d.reason},
                      {"regime", analysis::study_regime_name(d.regime)},
                      {"phi", phi},
                      {"stress", r.stress[d.regime]},
                      {"strain", d.strain},
                      {"replica", 0},
                      {"predicted_core_hours", nullptr},
                      {"predicted_error", nullptr},
                      {"fits_before", nullptr}}
                     .dump();
    ns.decisions.push_back(std::move(rec));
  }
  ns.sweep.axes = axes_to_store(axes).dump();
  auto made = store_.create_study(ns);
  if (!made.ok()) return problem_from(made.status(), "study");
  board_.notify_work();
  return document(made.value(), true);
}

Outcome<json> StudyService::get(const std::string& id) const {
  auto study = store_.get_study(id);
  if (!study.ok()) return problem_from(study.status());
  return document(study.value(), true);
}

Outcome<json> StudyService::cancel(const std::string& id) {
  auto study = store_.get_study(id);
  if (!study.ok()) return problem_from(study.status());
  store::Status s = store_.close_study(id, "cancelled", std::nullopt, "cancelled by a user");
  if (!s.ok()) return problem_from(s);
  SweepService sweeps(jobs_, store_, board_);
  auto acted = sweeps.act(study->sweep_id, "cancel");
  auto after = store_.get_study(id);
  if (!after.ok()) return problem_from(after.status());
  json doc{{"study", document(after.value(), true)}};
  doc["sweep_action"] = acted.ok() ? json::parse(acted.value().dump()) : json();
  return doc;
}

Outcome<json> StudyService::list() const {
  auto studies = store_.list_studies();
  if (!studies.ok()) return problem_from(studies.status());
  json out = json::array();
  for (const auto& t : studies.value()) out.push_back(document(t, false));
  return json{{"studies", std::move(out)}};
}

json StudyService::document(const store::Study& t, bool full) const {
  json request = parsed(t.request);
  if (!request.is_object()) request = json::object();
  json doc;
  doc["id"] = t.id;
  doc["kind"] = t.kind;
  doc["name"] = text_at(request, "name");
  doc["state"] = t.state;
  doc["stopped"] = t.stopped ? json(*t.stopped) : json();
  doc["reason"] = t.reason ? json(*t.reason) : json();
  doc["target_error"] = request.value("target_error", json());
  doc["budget_core_hours"] = request.value("budget_core_hours", json());
  doc["sweep"] = t.sweep_id;
  doc["decision_count"] = t.decisions.size();
  auto sweep = store_.get_sweep(t.sweep_id);
  // Core-hours over the sweep's distinct jobs (the job rows alone: no results are read).
  double hours = 0;
  std::map<std::string, int> point_of_job;
  if (sweep.ok()) {
    std::set<std::string> seen;
    for (const auto& p : sweep->points) {
      point_of_job.emplace(p.job_id, p.index);
      if (!seen.insert(p.job_id).second) continue;
      auto job = store_.get(p.job_id);
      if (job.ok()) hours += job->progress.wall_seconds / 3600.0;
    }
  }
  doc["core_hours"] = hours;
  if (full) {
    json decisions = json::array();
    for (const auto& d : t.decisions) {
      json one = {{"index", d.index}, {"action", d.action},
                  {"job_id", d.job_id ? json(*d.job_id) : json()}};
      const json detail = parsed(d.detail);
      if (detail.is_object())
        for (auto it = detail.begin(); it != detail.end(); ++it) one[it.key()] = it.value();
      auto pt = d.job_id ? point_of_job.find(*d.job_id) : point_of_job.end();
      one["point"] = pt == point_of_job.end() ? json() : json(pt->second);
      one["decided_at"] = d.decided_at;
      one["applied_at"] = d.applied_at ? json(*d.applied_at) : json();
      decisions.push_back(std::move(one));
    }
    doc["decisions"] = std::move(decisions);
    json fits = json::object(), problems = json::object(), errors = json::object();
    const json windows = request.contains("windows") && request["windows"].is_object()
                             ? request["windows"] : json::object();
    for (int g = 0; g < analysis::kStudyRegimes; ++g) {
      const std::string name = analysis::study_regime_name(g);
      const json w = windows.value(name, json::array());
      Outcome<json> fit = Problem::internal("the stored request has no window " + name);
      if (w.is_array() && w.size() == 2)
        fit = sweep_jamming_fit(jobs_, json{{"sweep", t.sweep_id}, {"stress_min", w[0]},
                                            {"stress_max", w[1]}});
      fits[name] = fit.ok() ? fit.value() : json();
      errors[name] = reply_error(fits[name]);
      if (!fit.ok()) problems[name] = fit.problem().detail;
    }
    doc["fits"] = std::move(fits);
    doc["errors"] = std::move(errors);
    doc["fit_problems"] = std::move(problems);
    doc["request"] = request;
  }
  doc["created_at"] = t.created_at;
  doc["updated_at"] = t.updated_at;
  doc["links"] = {{"self", "/v1/studies/" + t.id}, {"sweep", "/v1/sweeps/" + t.sweep_id},
                  {"table", "/v1/sweeps/" + t.sweep_id + "/table"}};
  return doc;
}

void StudyService::advance_study(const store::Study& t, const SubmissionCheck& check,
                                 const std::function<void(const std::string&)>& log,
                                 int& changed) {
  auto fail = [&](const std::string& why) {
    store::Status s = store_.close_study(t.id, "failed", std::nullopt, why);
    if (!s.ok()) log("studies: cannot close study " + t.id + ": " + s.to_string());
    log("studies: study " + t.id + " failed: " + why);
    ++changed;
  };
  auto req = stored_study_request(t, check);
  if (!req.ok()) {
    fail(req.problem().detail);
    return;
  }
  const JammingStudyRequest& r = req.value();
  auto sweep = store_.get_sweep(t.sweep_id);
  if (!sweep.ok()) {
    log("studies: cannot read sweep " + t.sweep_id + ": " + sweep.status().to_string());
    return;
  }
  // The last decision first, if it was stored but not carried out.
  std::optional<store::StudyDecisionRecord> todo;
  if (!t.decisions.empty() && !t.decisions.back().job_id) todo = t.decisions.back();
  if (!todo) {
    // While a run is pending the rule waits (and a stop waits for it too): the job rows say
    // so without reading any results.
    bool pending = false, unread = false;
    for (const auto& p : sweep->points) {
      auto job = store_.get(p.job_id);
      if (!job.ok()) unread = true;
      else if (!store::is_closed(job->state)) pending = true;
    }
    if (pending || unread) return;
    auto runs = study_runs(jobs_, sweep.value(), r);
    if (!runs.ok()) {
      log("studies: study " + t.id + ": " + runs.problem().detail);
      return;
    }
    const analysis::StudyDecision d = analysis::next_study_decision(runs->runs, r.plan);
    if (d.action == analysis::StudyAction::kWait) return;
    if (d.action == analysis::StudyAction::kStop) {
      // No run is pending here (above): the final fits hold every run.
      store::Status s = store_.close_study(t.id, "stopped", d.stopped, d.reason);
      if (!s.ok()) log("studies: cannot stop study " + t.id + ": " + s.to_string());
      else ++changed;
      return;
    }
    store::StudyDecisionRecord rec;
    rec.index = static_cast<int>(t.decisions.size());
    rec.action = analysis::study_action_name(d.action);
    json detail = {{"reason", d.reason},
                   {"regime", analysis::study_regime_name(d.regime)},
                   {"phi", study_phi(d.phi)},
                   {"stress", r.stress[d.regime]},
                   {"strain", d.strain},
                   {"predicted_core_hours", finite_or_null(d.predicted_core_hours)},
                   {"predicted_error", finite_or_null(d.predicted_error)},
                   {"fits_before", planner_fits(runs->runs)}};
    if (d.action == analysis::StudyAction::kExtend) {
      detail["replica"] = runs->replica[d.run];
      detail["extend_job"] = runs->job_id[d.run];
    } else if (d.action == analysis::StudyAction::kReplica) {
      int top = 0;
      for (std::size_t i = 0; i < runs->runs.size(); ++i)
        if (runs->runs[i].regime == d.regime && runs->runs[i].phi == runs->runs[d.run].phi)
          top = std::max(top, runs->replica[i]);
      detail["replica"] = top + 1;
    } else {
      detail["replica"] = 0;
    }
    rec.detail = detail.dump();
    store::Status s = store_.add_study_decision(t.id, rec);
    if (!s.ok()) {
      log("studies: cannot record decision " + std::to_string(rec.index) + " of study " +
          t.id + ": " + s.to_string());
      return;
    }
    todo = rec;
  }
  // Carry it out (again, after a crash: a point the sweep holds is not added twice, a job
  // already at the strain is not extended twice).
  const json detail = parsed(todo->detail);
  std::string job_id;
  if (todo->action == "extend") {
    job_id = text_at(detail, "extend_job");
    const double strain = number_at(detail, "strain", 0.0);
    auto job = store_.get(job_id);
    if (!job.ok()) {
      fail("decision " + std::to_string(todo->index) + ": cannot read job " + job_id + ": " +
           job.status().message());
      return;
    }
    if (job->progress.target_strain < strain - 1e-9) {
      auto ext = jobs_.extend(job_id, json{{"strain", strain}});
      if (!ext.ok()) {
        if (ext.problem().status >= 500) {
          log("studies: study " + t.id + ": extend " + job_id + ": " + ext.problem().detail);
          return;
        }
        fail("decision " + std::to_string(todo->index) + " (extend " + job_id +
             " to strain " + json(strain).dump() + "): " + ext.problem().detail);
        return;
      }
    }
  } else {
    int regime = -1;
    for (int g = 0; g < analysis::kStudyRegimes; ++g)
      if (text_at(detail, "regime") == analysis::study_regime_name(g)) regime = g;
    if (regime < 0) {
      fail("decision " + std::to_string(todo->index) + " names no regime");
      return;
    }
    auto pt = study_point(r, regime, number_at(detail, "phi", 0.0),
                          static_cast<int>(number_at(detail, "replica", 0)),
                          job_name(r, todo->action, todo->index), check);
    if (!pt.ok()) {
      fail("decision " + std::to_string(todo->index) + ": " + pt.problem().detail);
      return;
    }
    auto after = store_.add_sweep_points(t.sweep_id, study_axes(sweep.value(), pt->values),
                                         {pt.value()});
    if (!after.ok()) {
      log("studies: study " + t.id + ": cannot add its point: " + after.status().to_string());
      return;
    }
    for (const auto& p : after->points)
      if (p.values == pt->values && p.replica == pt->replica) job_id = p.job_id;
    if (job_id.empty()) {
      fail("decision " + std::to_string(todo->index) + ": its point is not in the sweep");
      return;
    }
  }
  store::Status s = store_.set_study_decision_job(t.id, todo->index, job_id);
  if (!s.ok()) {
    log("studies: study " + t.id + ": cannot record the job of decision " +
        std::to_string(todo->index) + ": " + s.to_string());
    return;
  }
  board_.notify_work();
  ++changed;
}

int StudyService::advance(const std::function<void(const std::string&)>& log) {
  auto studies = store_.list_studies();
  if (!studies.ok()) {
    log("studies: cannot read the studies: " + studies.status().to_string());
    return 0;
  }
  const SubmissionCheck check = [this](const json& b) { return jobs_.prepare_submission(b); };
  int changed = 0;
  for (const store::Study& t : studies.value()) {
    if (t.state != "running") continue;
    // A study's pass never takes the daemon's thread down: whatever it throws is logged.
    try {
      advance_study(t, check, log, changed);
    } catch (const std::exception& e) {
      log("studies: study " + t.id + ": " + e.what());
    }
  }
  return changed;
}

}  // namespace lfdem::server
