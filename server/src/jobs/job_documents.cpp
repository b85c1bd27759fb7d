// JSON shapes of the job API: the job document, time-series tables, store errors as problems.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "lfdem/number_text.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/json_number.hpp"

namespace lfdem::server {

using nlohmann::json;

Problem problem_from(const store::Status& s, const std::string& field) {
  switch (s.code()) {
    case store::ErrorCode::kNotFound: return Problem::not_found(s.message());
    case store::ErrorCode::kConflict: return Problem::conflict(s.message(), field);
    case store::ErrorCode::kInvalidArgument: return Problem::bad_request(s.message(), field);
    case store::ErrorCode::kBusy: return Problem::unavailable(s.message());
    case store::ErrorCode::kNoSpace:
      return Problem::of(507, "Insufficient Storage",
                         "the data directory's disk is full: " + s.message());
    default: return Problem::internal(s.to_string());
  }
}

std::string Table::to_csv() const {
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) out += (i ? "," : "") + columns[i];
  out += "\n";
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out += ',';
      out += shortest_text(row[i]);
    }
    out += "\n";
  }
  return out;
}

json Table::to_json() const {
  json rows_json = json::array();
  for (const auto& row : rows) {
    json r = json::array();
    // JSON has no NaN or infinity: those travel as null.
    for (double v : row) r.push_back(finite_or_null(v));
    rows_json.push_back(std::move(r));
  }
  return json{{"columns", columns}, {"rows", std::move(rows_json)}};
}

namespace {

json optional_string(const std::optional<std::string>& s) { return s ? json(*s) : json(); }

}  // namespace

json JobService::job_document(const store::Job& job) const {
  store::Progress p = job.progress;
  // A paused job stopped at its newest checkpoint, which the worker wrote after the state had
  // changed (progress is only written while running): report the strain it will resume from.
  if (job.state == store::JobState::kPaused && !job.checkpoints.empty())
    p.strain = std::max(p.strain, job.checkpoints.back().strain);
  json progress;
  progress["strain"] = p.strain;
  progress["target_strain"] = p.target_strain;
  double fraction = p.target_strain > 0 ? p.strain / p.target_strain : 0;
  if (job.state == store::JobState::kCompleted) fraction = 1;
  progress["fraction"] = std::min(1.0, std::max(0.0, fraction));
  progress["eta_r"] = p.eta_r ? json(*p.eta_r) : json();
  progress["wall_seconds"] = p.wall_seconds;
  progress["steps_per_second"] = p.steps_per_second;
  json left;  // unknown unless a rate is known
  const double remaining = std::max(0.0, p.target_strain - p.strain);
  LiveJob live;
  if (job.state == store::JobState::kCompleted) {
    left = 0.0;
  } else if (job.state == store::JobState::kRunning && board_.live(job.id, live) &&
             live.strain_per_second > 0) {
    left = remaining / live.strain_per_second;
  } else if (p.wall_seconds > 0 && p.strain > 0) {
    left = remaining * p.wall_seconds / p.strain;
  }
  progress["seconds_left"] = left;

  json checkpoints = json::array();
  for (const auto& c : job.checkpoints)
    checkpoints.push_back(
        json{{"strain", c.strain}, {"file", c.file}, {"committed_at", c.committed_at}});

  json spec = json::parse(job.spec, nullptr, false);
  const std::string self = "/v1/jobs/" + job.id;
  json doc;
  doc["id"] = job.id;
  doc["name"] = job.name;
  doc["priority"] = job.priority;
  doc["state"] = store::job_state_name(job.state);
  doc["spec"] = spec.is_discarded() ? json(job.spec) : spec;
  doc["spec_hash"] = job.spec_hash;
  doc["progress"] = std::move(progress);
  doc["created_at"] = job.created_at;
  doc["started_at"] = optional_string(job.started_at);
  doc["updated_at"] = job.updated_at;
  doc["finished_at"] = optional_string(job.finished_at);
  doc["attempts"] = job.attempts;
  doc["executor"] = optional_string(job.executor);
  doc["slurm_job_id"] = optional_string(job.slurm_job_id);
  doc["checkpoints"] = std::move(checkpoints);
  doc["error"] = optional_string(job.error);
  doc["links"] = json{{"self", self},
                      {"timeseries", self + "/timeseries"},
                      {"result", self + "/result"},
                      {"events", self + "/events"},
                      {"results_file", self + "/files/results.h5"},
                      {"snapshots_file", self + "/files/snapshots.h5"}};
  return doc;
}

std::string JobService::metrics_text(int workers) const {
  std::map<store::JobState, std::int64_t> by_state;
  if (auto counts = store_.count_by_state(); counts.ok()) by_state = counts.value();
  return render_metrics(counters_, by_state, board_.total_steps_per_second(),
                        board_.running_count(), workers);
}

}  // namespace lfdem::server
