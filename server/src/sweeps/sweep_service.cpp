// The sweep API's operations: submit, read, add points, act on all jobs of a sweep.
#include "lfdem/server/sweep_service.hpp"

#include <map>
#include <optional>
#include <set>

#include "parse/sweep_body.hpp"

namespace lfdem::server {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

ordered_json ordered(const json& j) { return ordered_json::parse(j.dump()); }

// Whether the action (a user's, by name) has a transition from state s: job_states.def.
bool action_applies(const std::string& action, store::JobState s) {
  auto a = store::parse_job_action(action);
  return a && store::job_action_actor(*a) == store::JobActor::kUser &&
         store::transition_target(*a, s).has_value();
}

// The sweep's state from its points' job states: running if any runs, else queued if any
// waits, else paused if any is paused; once all are closed: failed if any failed, else
// cancelled if any was cancelled, else completed. "unknown" only when no job could be read.
// Every state of the table is ranked (a new one fails to compile until it is placed here).
int sweep_rank(store::JobState s) {
  switch (s) {
    case store::JobState::kRunning: return 0;
    case store::JobState::kQueued: return 1;
    case store::JobState::kPaused: return 2;
    case store::JobState::kFailed: return 3;
    case store::JobState::kCancelled: return 4;
    case store::JobState::kCompleted: return 5;
  }
  return 6;
}

std::string derived_state(const std::map<std::string, int>& counts) {
  std::optional<store::JobState> best;
  for (store::JobState s : store::all_job_states()) {
    auto n = counts.find(store::job_state_name(s));
    if (n == counts.end() || n->second == 0) continue;
    if (!best || sweep_rank(s) < sweep_rank(*best)) best = s;
  }
  return best ? store::job_state_name(*best) : "unknown";
}

}  // namespace

SweepService::SweepService(JobService& jobs, store::JobStore& store, ControlBoard& board)
    : jobs_(jobs), store_(store), board_(board) {}

Outcome<SweepSubmitted> SweepService::submit(const ordered_json& body,
                                             const std::optional<std::string>& key) {
  if (auto full = jobs_.refuse_when_disk_full()) return *full;
  auto parsed = sweep_from_body(body, submission_check());
  if (!parsed.ok()) return parsed.problem();
  store::NewSweep ns = std::move(parsed.value());
  ns.idempotency_key = key;
  auto made = store_.create_sweep(ns);
  if (!made.ok()) return problem_from(made.status(), "Idempotency-Key");
  if (made->created && made->jobs_created > 0) board_.notify_work();
  return SweepSubmitted{document(made->sweep, true), made->created};
}

Outcome<ordered_json> SweepService::get(const std::string& id) const {
  auto sweep = store_.get_sweep(id);
  if (!sweep.ok()) return problem_from(sweep.status());
  return document(sweep.value(), true);
}

Outcome<ordered_json> SweepService::list() const {
  auto sweeps = store_.list_sweeps();
  if (!sweeps.ok()) return problem_from(sweeps.status());
  ordered_json out = ordered_json::array();
  for (const auto& w : sweeps.value()) out.push_back(document(w, false));
  return ordered_json{{"sweeps", std::move(out)}};
}

Outcome<ordered_json> SweepService::add_points(const std::string& id, const ordered_json& body) {
  if (auto full = jobs_.refuse_when_disk_full()) return *full;
  auto sweep = store_.get_sweep(id);
  if (!sweep.ok()) return problem_from(sweep.status());
  auto addition = addition_from_body(sweep.value(), body, submission_check());
  if (!addition.ok()) return addition.problem();
  std::vector<int> added;
  auto after = store_.add_sweep_points(id, axes_to_store(addition->axes).dump(),
                                       addition->points, &added);
  if (!after.ok()) return problem_from(after.status(), "points");
  if (!added.empty()) board_.notify_work();
  ordered_json doc = document(after.value(), true);
  doc["added"] = added;
  return doc;
}

Outcome<ordered_json> SweepService::act(const std::string& id, const std::string& action) {
  auto sweep = store_.get_sweep(id);
  if (!sweep.ok()) return problem_from(sweep.status());
  ordered_json changed = ordered_json::array();
  ordered_json left = ordered_json::array();
  std::set<std::string> seen;
  for (const auto& p : sweep->points) {
    if (!seen.insert(p.job_id).second) continue;  // a job shared by two points acts once
    auto job = store_.get(p.job_id);
    if (!job.ok()) {
      left.push_back({{"job_id", p.job_id}, {"state", nullptr}, {"reason", job.status().message()}});
      continue;
    }
    const std::string from = store::job_state_name(job->state);
    if (!action_applies(action, job->state)) {
      left.push_back({{"job_id", p.job_id}, {"state", from}});
      continue;
    }
    Outcome<json> out = Problem::internal("unknown action " + action);
    using A = store::JobAction;
    const A a = *store::parse_job_action(action);  // action_applies held
    if (a == A::kCancel) out = jobs_.cancel(p.job_id);
    if (a == A::kPause) out = jobs_.pause(p.job_id);
    if (a == A::kResume) out = jobs_.resume(p.job_id);
    if (a == A::kRetry) {
      auto r = store_.retry(p.job_id);
      if (r.ok()) {
        board_.notify_work();
        out = jobs_.job_document(r.value());
      } else {
        out = problem_from(r.status());
      }
    }
    if (out.ok()) {
      changed.push_back({{"job_id", p.job_id}, {"from", from}, {"to", out.value()["state"]}});
    } else {
      // The job moved on between the read and the change (e.g. completed): left as it is.
      left.push_back({{"job_id", p.job_id}, {"state", from}, {"reason", out.problem().detail}});
    }
  }
  // A retried point's chain goes on from it once it completes.
  if (sweep->chain && store::parse_job_action(action) == store::JobAction::kRetry &&
      !changed.empty())
    if (store::Status s = store_.reopen_links(id); !s.ok()) return problem_from(s);
  auto after = store_.get_sweep(id);
  if (!after.ok()) return problem_from(after.status());
  return ordered_json{{"action", action}, {"changed", std::move(changed)},
                      {"unchanged", std::move(left)}, {"sweep", document(after.value(), true)}};
}

ordered_json SweepService::document(const store::Sweep& w, bool with_points) const {
  const SweepAxes axes = axes_from_store(w.axes);
  std::map<std::string, int> counts;
  for (store::JobState s : store::all_job_states()) counts[store::job_state_name(s)] = 0;
  double done = 0, planned = 0;
  int open_points = 0;  // points whose job is not closed (or cannot be read)
  std::map<int, const store::ChainLink*> link_at;
  for (const auto& l : w.links) link_at[l.index] = &l;
  ordered_json points = ordered_json::array();
  for (const auto& p : w.points) {
    ordered_json pt;
    pt["index"] = p.index;
    if (w.chain) {
      auto l = link_at.find(p.index);
      pt["chain"] = l == link_at.end()
                        ? ordered_json()
                        : ordered_json{{"step", l->second->step},
                                       {"after", l->second->after ? ordered_json(*l->second->after)
                                                                  : ordered_json()}};
    }
    const json values = json::parse(p.values, nullptr, false);
    ordered_json vals = ordered_json::object();
    for (const SweepAxis& a : axes)
      vals[a.path] = values.is_object() && values.contains(a.path) ? ordered(values[a.path])
                                                                   : ordered_json();
    pt["values"] = std::move(vals);
    pt["replica"] = p.replica;
    pt["job_id"] = p.job_id;
    auto job = store_.get(p.job_id);
    std::optional<std::string> error = p.error;
    if (job.ok()) {
      const std::string state = store::job_state_name(job->state);
      counts[state]++;
      pt["state"] = state;
      pt["strain"] = job->progress.strain;
      pt["target_strain"] = job->progress.target_strain;
      // A closed point (completed, converged early under until.rel_error, failed, cancelled)
      // has run all it will: its plan is what it ran, so a sweep of stopped points is done.
      const double ran = std::min(job->progress.strain, job->progress.target_strain);
      done += ran;
      planned += store::is_closed(job->state) ? ran : job->progress.target_strain;
      if (!store::is_closed(job->state)) ++open_points;
      if (!error && job->state == store::JobState::kFailed)
        error = job->error.value_or("failed (no reason recorded)");
    } else {
      pt["state"] = nullptr;
      pt["strain"] = nullptr;
      pt["target_strain"] = nullptr;
      ++open_points;
      if (!error) error = "cannot read job " + p.job_id + ": " + job.status().message();
    }
    pt["reused"] = p.reused;
    pt["error"] = error ? ordered_json(*error) : ordered_json();
    if (with_points) points.push_back(std::move(pt));
  }
  // A chained sweep's links: those still waiting count toward the plan and keep it open.
  ordered_json chain;
  int waiting = 0;
  if (w.chain) {
    std::map<int, std::string> job_of;
    for (const auto& p : w.points) job_of[p.index] = p.job_id;
    ordered_json links = ordered_json::array();
    int stopped = 0;
    for (const auto& l : w.links) {
      if (l.state == "waiting") {
        ++waiting;
        planned += l.target_strain;
      }
      if (l.state == "stopped") ++stopped;
      auto j = job_of.find(l.index);
      links.push_back({{"index", l.index},
                       {"step", l.step},
                       {"after", l.after ? ordered_json(*l.after) : ordered_json()},
                       {"values", ordered(json::parse(l.values, nullptr, false))},
                       {"state", l.state},
                       {"job_id", j == job_of.end() ? ordered_json() : ordered_json(j->second)},
                       {"reason", l.reason ? ordered_json(*l.reason) : ordered_json()}});
    }
    chain = {{"axis", w.chain->axis}, {"order", w.chain->order}, {"waiting", waiting},
             {"stopped", stopped}, {"links", std::move(links)}};
  }
  std::string state = derived_state(counts);
  if (waiting > 0 && state != "running" && state != "queued" && state != "paused")
    state = "queued";  // the next links are submitted as their predecessors complete
  ordered_json doc;
  doc["id"] = w.id;
  doc["name"] = w.name;
  doc["mode"] = w.mode;
  doc["replicas"] = w.replicas;
  doc["axes"] = axes_document(axes);
  doc["created_at"] = w.created_at;
  doc["updated_at"] = w.updated_at;
  doc["state"] = state;
  ordered_json c = ordered_json::object();
  for (const auto& [k, v] : counts) c[k] = v;
  doc["counts"] = std::move(c);
  doc["point_count"] = w.chain ? w.links.size() : w.points.size();
  doc["chain"] = std::move(chain);
  if (with_points) doc["points"] = std::move(points);
  // Every point stopped (even all at strain 0, cancelled while queued): the sweep is done.
  const bool all_stopped = open_points == 0 && waiting == 0 && !w.points.empty();
  const double fraction = planned > 0 ? done / planned : all_stopped ? 1.0 : 0.0;
  doc["progress"] = {{"strain_done", done}, {"strain_planned", planned}, {"fraction", fraction}};
  if (with_points) doc["base"] = ordered_json::parse(w.base, nullptr, false);
  doc["links"] = {{"self", "/v1/sweeps/" + w.id}, {"table", "/v1/sweeps/" + w.id + "/table"}};
  return doc;
}

}  // namespace lfdem::server
