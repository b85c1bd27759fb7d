// The job API's operations over the store.
#include "lfdem/server/job_service.hpp"

#include "lfdem/sample_docs.hpp"

#include <cmath>
#include <limits>

#include "lfdem/sample.hpp"
#include "lfdem/server/from_job.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/server/result_quantities.hpp"
#include "lfdem/server/stopping.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/results_file.hpp"

namespace lfdem::server {

using nlohmann::json;

namespace {

bool parse_number(const std::string& s, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size() && std::isfinite(out);
  } catch (...) {
    return false;
  }
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

const SampleColumn* find_column(const std::string& name) {
  for (const auto& c : sample_columns())
    if (name == c.name) return &c;
  return nullptr;
}

}  // namespace

JobService::JobService(store::JobStore& store, std::shared_ptr<store::Env> env,
                       std::string data_dir, ControlBoard& board, Counters& counters)
    : store_(store), env_(std::move(env)), data_dir_(std::move(data_dir)), board_(board),
      counters_(counters) {}

Outcome<Submission> JobService::prepare_submission(const json& body) const {
  auto sub = check_submission(body);
  if (!sub.ok()) return sub.problem();
  if (sub->from_job) {
    // The parent must be completed with a checkpoint that validates; the stored spec pins it.
    auto parent = load_parent_state(store_, *env_, data_dir_, *sub->from_job, sub->from_strain,
                                    /*require_completed=*/true);
    if (!parent.ok()) return parent.problem();
    auto pinned = pin_from_strain(sub->spec_text, parent->strain);
    if (!pinned.ok()) return pinned.problem();
    sub->spec_text = pinned.value();
  }
  return sub;
}

store::Status JobService::keep_inline_configuration(const std::string& id,
                                                    const std::string& text) const {
  const std::string dir = store::job_dir(data_dir_, id);
  const store::Status made = env_->create_dirs(dir);
  if (!made.ok()) return made;
  return env_->write_file_atomic(store::join_path(dir, kInlineConfigurationFile), text);
}

json JobService::disk_document() const {
  auto space = env_->disk_space(data_dir_);
  if (!space.ok())
    return json{{"state", "unknown"}, {"reason", space.status().message()}};
  return json{{"state", space->full() ? "full" : "ok"},
              {"free_bytes", space->free_bytes},
              {"total_bytes", space->total_bytes}};
}

std::optional<Problem> JobService::refuse_when_disk_full() const {
  auto space = env_->disk_space(data_dir_);
  if (!space.ok() || !space->full()) return std::nullopt;
  return Problem::of(507, "Insufficient Storage",
                     "the data directory's disk is full (" + std::to_string(space->free_bytes) +
                         " of " + std::to_string(space->total_bytes) +
                         " bytes free): free some space, then submit again");
}

Outcome<Submitted> JobService::submit(const json& body,
                                      const std::optional<std::string>& idempotency_key) {
  if (auto full = refuse_when_disk_full()) return *full;
  auto sub = prepare_submission(body);
  if (!sub.ok()) return sub.problem();
  store::NewJob nj;
  nj.name = sub->name;
  nj.priority = sub->priority;
  nj.spec = sub->spec_text;
  nj.target_strain = sub->target_strain;
  nj.idempotency_key = idempotency_key;
  auto created = store_.create(nj);
  if (!created.ok()) return problem_from(created.status(), "Idempotency-Key");
  // A replay must be the same request: the spec is compared by the store, name and priority
  // (kept outside the spec) here, so a different one is a 409 rather than a silent replay.
  if (!created->created && (created->job.name != nj.name || created->job.priority != nj.priority))
    return Problem::conflict("Idempotency-Key already used for job " + created->job.id +
                                 " with a different name or priority",
                             "Idempotency-Key");
  if (created->created && sub->inline_configuration) {
    // The stored spec holds the text (the run reads it from there); the job's directory keeps
    // it as a file too, next to the results it produced.
    if (auto kept = keep_inline_configuration(created->job.id, *sub->inline_configuration);
        !kept.ok())
      return problem_from(kept);
  }
  if (created->created) {
    counters_.jobs_submitted++;
    board_.notify_work();
  }
  Submitted out{job_document(created->job), created->created};
  if (!sub->warnings.empty()) out.job["warnings"] = sub->warnings;
  return out;
}

Outcome<json> JobService::get(const std::string& id) const {
  auto job = store_.get(id);
  if (!job.ok()) return problem_from(job.status());
  return job_document(job.value());
}

Outcome<json> JobService::list(const std::string& state, const std::string& limit,
                               const std::string& cursor) const {
  store::ListOptions o;
  if (!state.empty()) {
    auto s = store::parse_job_state(state);
    if (!s)
      return Problem::bad_request(
          "state must be one of " + store::job_state_list(), "state");
    o.state = *s;
  }
  if (!limit.empty()) {
    double l = 0;
    if (!parse_number(limit, l) || l < 1 || l > 1000 || l != std::floor(l))
      return Problem::bad_request("limit must be an integer in [1, 1000]", "limit");
    o.limit = static_cast<int>(l);
  }
  o.cursor = cursor;
  auto page = store_.list(o);
  if (!page.ok()) return problem_from(page.status(), "cursor");
  json jobs = json::array();
  for (const auto& j : page->jobs) jobs.push_back(job_document(j));
  json doc{{"jobs", std::move(jobs)}};
  doc["next_cursor"] = page->next_cursor.empty() ? json() : json(page->next_cursor);
  return doc;
}

Outcome<json> JobService::cancel(const std::string& id) {
  auto job = store_.cancel(id);
  if (!job.ok()) return problem_from(job.status());
  board_.request(id, JobAction::kCancel);
  return job_document(job.value());
}

Outcome<json> JobService::pause(const std::string& id) {
  auto job = store_.pause(id);
  if (!job.ok()) return problem_from(job.status());
  board_.request(id, JobAction::kPause);
  return job_document(job.value());
}

Outcome<json> JobService::resume(const std::string& id) {
  auto job = store_.resume(id);
  if (!job.ok()) return problem_from(job.status());
  board_.notify_work();
  return job_document(job.value());
}

Outcome<json> JobService::extend(const std::string& id, const json& body) {
  if (!body.is_object() || !body.contains("strain"))
    return Problem::bad_request("the body must be {\"strain\": S}", "strain");
  const json& s = body["strain"];
  if (!s.is_number() || !std::isfinite(s.get<double>()) || s.get<double>() <= 0)
    return Problem::bad_request("strain must be a positive number", "strain");
  for (auto it = body.begin(); it != body.end(); ++it)
    if (it.key() != "strain") return Problem::bad_request("unknown key " + it.key(), it.key());
  if (auto current = store_.get(id); current.ok()) {
    // An until run's length is its rule's to decide; moving its strain could break the rule
    // (max_strain >= strain) and would change why it stopped.
    auto stored = parse_stored_spec(current->spec);
    if (stored.ok() && stored->until)
      return Problem::conflict("job " + id + " stops by its until rule; extend applies to "
                               "fixed-strain runs (continue it with configuration.from_job)",
                               "strain");
  }
  // The spec the worker will run is checked as a submission's is (the spec's bounds on strain
  // included), inside the store's transaction: a refused extend changes nothing, where an
  // unchecked one turned a completed job into a failed one once the worker parsed it.
  std::optional<Problem> refused;
  auto job = store_.extend(id, s.get<double>(), [&](const std::string& spec) -> store::Status {
    auto extended = parse_stored_spec(spec);
    if (extended.ok()) return {};
    refused = extended.problem();
    return store::Status::invalid(refused->detail);
  });
  if (refused) return *refused;
  if (!job.ok()) return problem_from(job.status(), "strain");
  board_.notify_work();
  return job_document(job.value());
}

Outcome<Table> JobService::timeseries(const std::string& id, const std::string& columns,
                                      const std::string& from_strain) const {
  auto job = store_.get(id);
  if (!job.ok()) return problem_from(job.status());
  std::vector<const SampleColumn*> cols;
  if (columns.empty()) {
    for (const auto& c : sample_columns()) cols.push_back(&c);
  } else {
    cols.push_back(find_column("strain"));
    for (const auto& name : split_commas(columns)) {
      const SampleColumn* c = find_column(name);
      if (!c) return Problem::bad_request(unknown_column_reason(name), "columns");
      if (name != "strain") cols.push_back(c);
    }
  }
  double from = -std::numeric_limits<double>::infinity();
  if (!from_strain.empty() && !parse_number(from_strain, from))
    return Problem::bad_request("from_strain must be a number", "from_strain");
  auto rows = store::read_timeseries(*env_, store::job_dir(data_dir_, id), from);
  if (!rows.ok()) return problem_from(rows.status());
  Table t;
  for (const auto* c : cols) t.columns.push_back(c->name);
  t.rows.reserve(rows->size());
  for (const Sample& s : rows.value()) {
    std::vector<double> r;
    r.reserve(cols.size());
    for (const auto* c : cols) r.push_back(s.*(c->member));
    t.rows.push_back(std::move(r));
  }
  return t;
}

Outcome<double> JobService::discard_strain(const std::string& id) const {
  auto job = store_.get(id);
  if (!job.ok()) return problem_from(job.status());
  return stored_discard_strain(job->spec);
}

Outcome<json> JobService::result(const std::string& id) const {
  auto job = store_.get(id);
  if (!job.ok()) return problem_from(job.status());
  // One parse gives the steady window and the stopping rule (stored_discard_strain's default
  // when a stored spec no longer parses).
  auto stored = parse_stored_spec(job->spec);
  const double discard = stored.ok() ? stored->discard_strain : stored_discard_strain(job->spec);
  auto rows = store::read_timeseries(*env_, store::job_dir(data_dir_, id));
  if (!rows.ok()) return problem_from(rows.status());
  std::size_t samples = 0;
  json quantities = quantity_estimates(rows.value(), discard, &samples);
  json window{{"from_strain", discard}, {"samples", samples}};
  window["to_strain"] = rows->empty() ? json() : json(rows->back().strain);

  json files = json::array();
  auto names = env_->list_dir(store::job_dir(data_dir_, id));
  if (names.ok())
    for (const auto& n : names.value())
      if (store::is_recorded_job_file(job.value(), n))
        files.push_back(json{{"name", n}, {"href", "/v1/jobs/" + id + "/files/" + n}});

  json doc;
  doc["id"] = id;
  doc["state"] = store::job_state_name(job->state);
  doc["final"] = job->state == store::JobState::kCompleted;
  doc["discard_strain"] = discard;
  doc["method"] = steady_method_name();
  doc["method_detail"] = steady_method_detail();
  doc["window"] = std::move(window);
  doc["stopped"] = stored.ok() ? stopped_field(job->state, stored->stop_rule(), rows.value()) : json();
  doc["quantities"] = std::move(quantities);
  doc["links"] = json{{"timeseries", "/v1/jobs/" + id + "/timeseries"}, {"files", files}};
  if (samples == 0)
    doc["warning"] = "no rows at strain >= discard_strain yet: no steady-state estimate";
  return doc;
}

Outcome<store::JobFile> JobService::open_file(const std::string& id,
                                             const std::string& name) const {
  auto job = store_.get(id);
  if (!job.ok()) return problem_from(job.status());
  // results.h5 and snapshots.h5 are served as copies made from their checksummed logs, never
  // as the bytes on disk (a flipped byte there was downloaded as a 200).
  auto file = store::open_download(env_, data_dir_, job.value(), name);
  if (file.ok()) return file.value();
  if (file.status().code() == store::ErrorCode::kConflict)
    return Problem::of(403, "Forbidden", file.status().message());
  return problem_from(file.status());
}

}  // namespace lfdem::server
