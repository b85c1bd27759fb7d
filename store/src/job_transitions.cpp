// JobStore: the state machine, checkpoints and orphan recovery.
//
//   queued    -> running (claim_next only), paused, cancelled
//   running   -> paused, cancelled, completed, failed, queued (release / requeue_orphans)
//   paused    -> queued (resume), cancelled
//   completed -> queued (extend only, with a new target strain)
//   failed, cancelled: final
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "job_store_internal.hpp"
#include "lfdem/store/checksum.hpp"

namespace lfdem::store {
namespace {

bool allowed(JobState from, JobState to) {
  using S = JobState;
  switch (from) {
    case S::kQueued: return to == S::kPaused || to == S::kCancelled;
    case S::kRunning:
      return to == S::kPaused || to == S::kCancelled || to == S::kCompleted ||
             to == S::kFailed || to == S::kQueued;
    case S::kPaused: return to == S::kQueued || to == S::kCancelled;
    case S::kCompleted:
    case S::kFailed:
    case S::kCancelled: return false;
  }
  return false;
}

Status not_allowed(const Job& job, JobState to) {
  return Status::conflict("job " + job.id + " is " + job_state_name(job.state) + ", cannot become " +
                          job_state_name(to));
}

}  // namespace

const char* job_state_name(JobState s) {
  switch (s) {
#define LFDEM_JOB_STATE(e, name, closed) \
  case JobState::e: return name;
#include "lfdem/store/job_states.def"
  }
  return "unknown";
}

std::optional<JobState> parse_job_state(std::string_view name) {
  for (JobState s : all_job_states())
    if (name == job_state_name(s)) return s;
  return std::nullopt;
}

const std::vector<JobState>& all_job_states() {
  static const std::vector<JobState> kAll = {
#define LFDEM_JOB_STATE(e, name, closed) JobState::e,
#include "lfdem/store/job_states.def"
  };
  return kAll;
}

std::vector<std::string> job_state_names() {
  std::vector<std::string> out;
  for (JobState s : all_job_states()) out.emplace_back(job_state_name(s));
  return out;
}

std::string job_state_list() {
  std::string out;
  for (JobState s : all_job_states()) out += (out.empty() ? "" : ", ") + std::string(job_state_name(s));
  return out;
}

bool is_closed(JobState s) {
  switch (s) {
#define LFDEM_JOB_STATE(e, name, closed) \
  case JobState::e: return closed;
#include "lfdem/store/job_states.def"
  }
  return false;
}

Result<Job> JobStore::set_state(const std::string& id, JobState to,
                                const std::optional<std::string>& worker,
                                const std::optional<std::string>& error) {
  return change_state(id, to, worker, error, std::nullopt);
}

Result<Job> JobStore::update_job(const std::string& id,
                                const std::function<Status(sqlite3*, const Job&)>& change) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db);
  if (!tx.status().ok()) return tx.status();
  auto job = load_job(db, id);
  if (!job.ok()) return job.status();
  if (Status s = change(db, *job); !s.ok()) return s;
  auto after = load_job(db, id);
  if (!after.ok()) return after.status();
  if (Status s = tx.commit(); !s.ok()) return s;
  return after;
}

Result<Job> JobStore::change_state(const std::string& id, JobState to,
                                   const std::optional<std::string>& worker,
                                   const std::optional<std::string>& error,
                                   std::optional<JobState> only_from) {
  return update_job(id, [&](sqlite3* db, const Job& job) -> Status {
    if (!allowed(job.state, to) || (only_from && job.state != *only_from))
      return not_allowed(job, to);
    if (worker && (job.state != JobState::kRunning || job.owner != worker))
      return Status::conflict("job " + id + " is not running under " + *worker);
    const std::string now = format_utc(env_->now());
    // The WHERE repeats the state read above: the update applies to that state or not at all.
    sql::Stmt up(db,
                 "UPDATE jobs SET state = ?1, updated_at = ?2, owner = NULL, "
                 "finished_at = CASE WHEN ?1 IN ('completed','failed','cancelled') THEN ?2 "
                 "ELSE finished_at END, error = COALESCE(?3, error) "
                 "WHERE id = ?4 AND state = ?5");
    up.bind(1, std::string(job_state_name(to))).bind(2, now).bind(3, error).bind(4, id);
    up.bind(5, std::string(job_state_name(job.state)));
    if (Status s = up.run(); !s.ok()) return s;
    if (sqlite3_changes(db) != 1)
      return Status::internal("job " + id + " changed under a write lock");
    return Status();
  });
}

Result<Job> JobStore::cancel(const std::string& id) { return set_state(id, JobState::kCancelled); }
Result<Job> JobStore::pause(const std::string& id) { return set_state(id, JobState::kPaused); }
// paused -> queued only: running -> queued is a worker's release, not a user's resume.
Result<Job> JobStore::resume(const std::string& id) {
  return change_state(id, JobState::kQueued, std::nullopt, std::nullopt, JobState::kPaused);
}
// The final progress, the check that a checkpoint holds the final strain, and the state
// change are one transaction: completion used to be a bare state change after a separate
// record_checkpoint and update_progress, so when those two met a locked database (a sweep's
// bulk insert held the write lock for tens of seconds) and the completion did not, jobs
// ended completed at strain 0 with no checkpoint, which from_job and extend then refuse.
Result<Job> JobStore::complete(const std::string& id, const std::string& worker,
                               const Progress& final_progress) {
  return update_job(id, [&](sqlite3* db, const Job& job) -> Status {
    if (job.state != JobState::kRunning || job.owner != worker)
      return Status::conflict("job " + id + " is not running under " + worker);
    const double at = final_progress.strain;
    bool recorded = false;
    for (const CheckpointRecord& c : job.checkpoints)
      recorded = recorded || std::fabs(c.strain - at) <= 1e-9 * std::max(1.0, std::fabs(at));
    if (!recorded)
      return Status::invalid("job " + id + " has no checkpoint recorded at its final strain " +
                             std::to_string(at) +
                             ": a job completes only with its final state recorded");
    const std::string now = format_utc(env_->now());
    sql::Stmt up(db,
                 "UPDATE jobs SET state = 'completed', owner = NULL, finished_at = ?1, "
                 "updated_at = ?1, strain = ?2, eta_r = ?3, wall_seconds = ?4, "
                 "steps_per_second = ?5 WHERE id = ?6 AND state = 'running' AND owner = ?7");
    up.bind(1, now).bind(2, at).bind(3, final_progress.eta_r);
    up.bind(4, final_progress.wall_seconds).bind(5, final_progress.steps_per_second);
    up.bind(6, id).bind(7, worker);
    if (Status s = up.run(); !s.ok()) return s;
    if (sqlite3_changes(db) != 1)
      return Status::internal("job " + id + " changed under a write lock");
    return Status();
  });
}
Result<Job> JobStore::fail(const std::string& id, const std::string& worker,
                           const std::string& error) {
  return set_state(id, JobState::kFailed, worker, error);
}
Result<Job> JobStore::release(const std::string& id, const std::string& worker) {
  return set_state(id, JobState::kQueued, worker);
}
Result<Job> JobStore::release_with_error(const std::string& id, const std::string& worker,
                                         const std::string& error) {
  return set_state(id, JobState::kQueued, worker, error);
}

Result<Job> JobStore::extend(const std::string& id, double new_target_strain,
                             const std::function<Status(const std::string&)>& check) {
  return update_job(id, [&](sqlite3* db, const Job& job) -> Status {
    if (job.state != JobState::kCompleted)
      return Status::conflict("job " + id + " is " + job_state_name(job.state) +
                              ", only a completed job can be extended");
    if (!(new_target_strain > job.progress.strain))
      return Status::invalid("strain: must exceed the strain reached, " +
                             std::to_string(job.progress.strain));
    nlohmann::json spec = nlohmann::json::parse(job.spec, nullptr, false);
    if (spec.is_discarded() || !spec.is_object())
      return Status::corruption("job " + id + ": stored spec is not a JSON object");
    spec["strain"] = new_target_strain;
    const std::string text = spec.dump();
    if (check)
      if (Status s = check(text); !s.ok()) return s;
    sql::Stmt up(db,
                 "UPDATE jobs SET state = 'queued', spec = ?1, spec_hash = ?2, "
                 "target_strain = ?3, finished_at = NULL, updated_at = ?4 "
                 "WHERE id = ?5 AND state = 'completed'");
    up.bind(1, text).bind(2, fnv1a64_hex(text)).bind(3, new_target_strain);
    up.bind(4, format_utc(env_->now())).bind(5, id);
    return up.run();
  });
}

Status JobStore::record_checkpoint(const CheckpointRecord& r) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db);
  if (!tx.status().ok()) return tx.status();
  sql::Stmt q(db, "SELECT state FROM jobs WHERE id = ?1");
  q.bind(1, r.job_id);
  Result<bool> row = q.step();
  if (!row.ok()) return row.status();
  if (!*row) return Status::not_found("job " + r.job_id + " does not exist");
  auto state = parse_job_state(q.text(0));
  if (!state || is_closed(*state))
    return Status::conflict("job " + r.job_id + " is " + q.text(0) +
                            ", a checkpoint can no longer be recorded");
  sql::Stmt ins(db,
                "INSERT OR REPLACE INTO checkpoints (job_id, strain, file, committed_at, bytes, "
                "checksum) VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  ins.bind(1, r.job_id).bind(2, r.strain).bind(3, r.file);
  ins.bind(4, r.committed_at.empty() ? format_utc(env_->now()) : r.committed_at);
  ins.bind(5, static_cast<std::int64_t>(r.bytes)).bind(6, r.checksum);
  if (Status s = ins.run(); !s.ok()) return s;
  return tx.commit();
}

Result<std::vector<CheckpointRecord>> JobStore::list_checkpoints(const std::string& id) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  auto job = load_job(lease->get(), id);
  if (!job.ok()) return job.status();
  return std::move(job->checkpoints);
}

Result<std::vector<std::string>> JobStore::requeue_orphans(const std::string& keep_owner) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db);
  if (!tx.status().ok()) return tx.status();
  std::vector<std::string> ids;
  sql::Stmt q(db,
              "SELECT id FROM jobs WHERE state = 'running' AND COALESCE(owner, '') != ?1 "
              "ORDER BY seq");
  q.bind(1, keep_owner);
  for (;;) {
    Result<bool> row = q.step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    ids.push_back(q.text(0));
  }
  sql::Stmt up(db,
               "UPDATE jobs SET state = 'queued', owner = NULL, updated_at = ?1 "
               "WHERE state = 'running' AND COALESCE(owner, '') != ?2");
  if (Status s = up.bind(1, format_utc(env_->now())).bind(2, keep_owner).run(); !s.ok())
    return s;
  if (Status s = tx.commit(); !s.ok()) return s;
  return ids;
}

}  // namespace lfdem::store
