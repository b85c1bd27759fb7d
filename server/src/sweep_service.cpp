// The sweep API's operations: submit, read, add points, act on all jobs of a sweep.
#include "lfdem/server/sweep_service.hpp"

#include <map>
#include <set>

#include "lfdem/store/checksum.hpp"
#include "sweep_grid.hpp"

namespace lfdem::server {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

const char* const kSweepKeys[] = {"name", "base", "axes", "replicas", "mode"};

ordered_json ordered(const json& j) { return ordered_json::parse(j.dump()); }

std::vector<store::NewSweepPoint> to_store_points(const std::vector<BuiltPoint>& built,
                                                  const std::string& sweep_name, int priority) {
  std::vector<store::NewSweepPoint> out;
  for (const BuiltPoint& b : built) {
    store::NewSweepPoint p;
    p.values = b.values.dump();
    p.replica = b.replica;
    p.job_spec = b.submission.spec_text;
    p.target_strain = b.submission.target_strain;
    p.job_name = (sweep_name.empty() ? std::string("sweep") : sweep_name) + " #" +
                 std::to_string(b.index);
    p.priority = priority;
    out.push_back(std::move(p));
  }
  return out;
}

int base_priority(const json& base) {
  auto p = base.find("priority");
  return p != base.end() && p->is_number_integer() ? p->get<int>() : 0;
}

// Which transitions an action makes, from which job states.
bool action_applies(const std::string& action, store::JobState s) {
  using S = store::JobState;
  if (action == "cancel") return s == S::kQueued || s == S::kRunning || s == S::kPaused;
  if (action == "pause") return s == S::kQueued || s == S::kRunning;
  if (action == "resume") return s == S::kPaused;
  if (action == "retry") return s == S::kFailed;
  return false;
}

// The sweep's state from its points' job states: running if any runs, else queued if any
// waits, else paused if any is paused; once all are closed: failed if any failed, else
// cancelled if any was cancelled, else completed. "unknown" only when no job could be read.
std::string derived_state(const std::map<std::string, int>& counts) {
  auto has = [&](const char* s) { return counts.count(s) && counts.at(s) > 0; };
  for (const char* s : {"running", "queued", "paused", "failed", "cancelled", "completed"})
    if (has(s)) return s;
  return "unknown";
}

}  // namespace

SweepService::SweepService(JobService& jobs, store::JobStore& store, ControlBoard& board)
    : jobs_(jobs), store_(store), board_(board) {}

Outcome<SweepSubmitted> SweepService::submit(const ordered_json& body,
                                             const std::optional<std::string>& key) {
  if (!body.is_object()) return Problem::bad_request("the body must be a JSON object", "sweep");
  for (auto it = body.begin(); it != body.end(); ++it)
    if (std::find(std::begin(kSweepKeys), std::end(kSweepKeys), it.key()) == std::end(kSweepKeys))
      return Problem::bad_request("unknown key " + it.key() +
                                      " (a sweep has name, base, axes, replicas, mode)",
                                  it.key());
  std::string name;
  if (body.contains("name")) {
    if (!body["name"].is_string() || body["name"].get<std::string>().size() > 200)
      return Problem::bad_request("name must be a string of at most 200 characters", "name");
    name = body["name"].get<std::string>();
  }
  if (!body.contains("base") || !body["base"].is_object())
    return Problem::bad_request("base must be a run spec object", "base");
  int replicas = 1;
  if (body.contains("replicas")) {
    const auto& r = body["replicas"];
    if (!r.is_number_integer() || r.get<long long>() < 1 || r.get<long long>() > kMaxReplicas)
      return Problem::bad_request(
          "replicas must be an integer in [1, " + std::to_string(kMaxReplicas) + "]", "replicas");
    replicas = r.get<int>();
  }
  std::string mode = "product";
  if (body.contains("mode")) {
    if (!body["mode"].is_string()) return Problem::bad_request("mode must be product or zip", "mode");
    mode = body["mode"].get<std::string>();
  }
  if (!body.contains("axes")) return Problem::bad_request("axes is required", "axes");
  auto axes = parse_axes(body["axes"], "axes");
  if (!axes.ok()) return axes.problem();
  auto combos = grid_of(axes.value(), mode);
  if (!combos.ok()) return combos.problem();
  const json base = json::parse(body["base"].dump());
  auto built = build_points(base, axes.value(), combos.value(), replicas, 0);
  if (!built.ok()) return built.problem();

  store::NewSweep ns;
  ns.name = name;
  ns.mode = mode;
  ns.replicas = replicas;
  ns.base = base.dump();
  ns.axes = axes_to_store(axes.value()).dump();
  ns.body_hash = store::fnv1a64_hex(json::parse(body.dump()).dump());  // key-sorted
  ns.idempotency_key = key;
  ns.points = to_store_points(built.value(), name, base_priority(base));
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
  auto sweep = store_.get_sweep(id);
  if (!sweep.ok()) return problem_from(sweep.status());
  SweepAxes axes = axes_from_store(sweep->axes);
  const bool by_axes = body.is_object() && body.contains("axes");
  const bool by_points = body.is_object() && body.contains("points");
  if (by_axes == by_points || body.size() != 1)
    return Problem::bad_request(
        "the body must be {\"axes\": {\"path\": [values]}} or {\"points\": [{\"path\": v}, ...]}",
        "points");
  auto find_axis = [&](const std::string& path) -> SweepAxis* {
    for (auto& a : axes)
      if (a.path == path) return &a;
    return nullptr;
  };
  auto add_value = [](SweepAxis& a, const json& v) {
    if (std::find(a.values.begin(), a.values.end(), v) == a.values.end()) a.values.push_back(v);
  };
  std::vector<std::vector<json>> combos;
  if (by_axes) {
    auto extra = parse_axes(body["axes"], "axes");
    if (!extra.ok()) return extra.problem();
    for (const SweepAxis& e : extra.value())
      if (!find_axis(e.path))
        return Problem::bad_request(
            "axis " + e.path + " is not an axis of sweep " + id + " (a new axis would change "
            "every existing point; make a new sweep)", e.path);
    if (sweep->mode == "zip") {
      // Element-wise: every axis gets the same number of new values.
      SweepAxes fresh;
      for (const SweepAxis& a : axes) {
        const SweepAxis* e = nullptr;
        for (const auto& x : extra.value())
          if (x.path == a.path) e = &x;
        if (!e)
          return Problem::bad_request("a zip sweep needs new values for every axis; " + a.path +
                                          " has none", "axes");
        fresh.push_back(*e);
      }
      auto more = grid_of(fresh, "zip");
      if (!more.ok()) return more.problem();
      combos = std::move(more.value());
      for (std::size_t i = 0; i < axes.size(); ++i)
        for (const json& v : fresh[i].values) axes[i].values.push_back(v);
    } else {
      for (const SweepAxis& e : extra.value())
        for (const json& v : e.values) add_value(*find_axis(e.path), v);
      auto all = grid_of(axes, "product");
      if (!all.ok()) return all.problem();
      combos = std::move(all.value());  // the store skips the points the sweep already has
    }
  } else {
    const auto& pts = body["points"];
    if (!pts.is_array() || pts.empty())
      return Problem::bad_request("points must be a non-empty array of {\"path\": value}",
                                  "points");
    for (const auto& p : pts) {
      if (!p.is_object() || p.size() != axes.size())
        return Problem::bad_request("each point must give a value for every axis of the sweep",
                                    "points");
      std::vector<json> combo;
      for (SweepAxis& a : axes) {
        if (!p.contains(a.path))
          return Problem::bad_request("a point lacks axis " + a.path, "points");
        const json v = json::parse(p[a.path].dump());
        combo.push_back(v);
        add_value(a, v);
      }
      combos.push_back(std::move(combo));
    }
  }
  const int next = sweep->points.empty() ? 0 : sweep->points.back().index + 1;
  // Only the combinations the sweep lacks are built (and so validated and numbered).
  std::set<std::string> have;
  for (const auto& p : sweep->points) have.insert(p.values);
  std::vector<std::vector<json>> fresh;
  for (auto& c : combos)
    if (!have.count(point_values(axes, c).dump())) fresh.push_back(std::move(c));
  const json base = json::parse(sweep->base);
  auto built = build_points(base, axes, fresh, sweep->replicas, next);
  if (!built.ok()) return built.problem();
  std::vector<int> added;
  auto after = store_.add_sweep_points(id, axes_to_store(axes).dump(),
                                       to_store_points(built.value(), sweep->name,
                                                       base_priority(base)),
                                       &added);
  if (!after.ok()) return problem_from(after.status());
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
    if (action == "cancel") out = jobs_.cancel(p.job_id);
    if (action == "pause") out = jobs_.pause(p.job_id);
    if (action == "resume") out = jobs_.resume(p.job_id);
    if (action == "retry") {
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
  ordered_json points = ordered_json::array();
  for (const auto& p : w.points) {
    ordered_json pt;
    pt["index"] = p.index;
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
      done += std::min(job->progress.strain, job->progress.target_strain);
      planned += job->progress.target_strain;
      if (!error && job->state == store::JobState::kFailed)
        error = job->error.value_or("failed (no reason recorded)");
    } else {
      pt["state"] = nullptr;
      pt["strain"] = nullptr;
      pt["target_strain"] = nullptr;
      if (!error) error = "cannot read job " + p.job_id + ": " + job.status().message();
    }
    pt["reused"] = p.reused;
    pt["error"] = error ? ordered_json(*error) : ordered_json();
    if (with_points) points.push_back(std::move(pt));
  }
  ordered_json doc;
  doc["id"] = w.id;
  doc["name"] = w.name;
  doc["mode"] = w.mode;
  doc["replicas"] = w.replicas;
  doc["axes"] = axes_document(axes);
  doc["created_at"] = w.created_at;
  doc["updated_at"] = w.updated_at;
  doc["state"] = derived_state(counts);
  ordered_json c = ordered_json::object();
  for (const auto& [k, v] : counts) c[k] = v;
  doc["counts"] = std::move(c);
  doc["point_count"] = w.points.size();
  if (with_points) doc["points"] = std::move(points);
  doc["progress"] = {{"strain_done", done},
                     {"strain_planned", planned},
                     {"fraction", planned > 0 ? done / planned : 0.0}};
  if (with_points) doc["base"] = ordered_json::parse(w.base, nullptr, false);
  doc["links"] = {{"self", "/v1/sweeps/" + w.id}, {"table", "/v1/sweeps/" + w.id + "/table"}};
  return doc;
}

}  // namespace lfdem::server
