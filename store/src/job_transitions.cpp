// JobStore: the state machine, checkpoints and orphan recovery. Which action leads from which
// state to which is job_states.def's table; every check and state literal below derives from it.
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "job_store_internal.hpp"
#include "lfdem/store/layout.hpp"
#include "lfdem/store/checksum.hpp"

namespace lfdem::store {
namespace {

Status not_allowed(const Job& job, JobState to) {
  return Status::conflict("job " + job.id + " is " + job_state_name(job.state) + ", cannot become " +
                          job_state_name(to));
}

// "a paused job", "a queued, running or paused job": the source states of an action.
std::string sources_of(JobAction a) {
  std::vector<std::string> from;
  for (const JobTransition& t : job_transitions())
    if (t.action == a) from.emplace_back(job_state_name(t.from));
  std::string out;
  for (std::size_t i = 0; i < from.size(); ++i)
    out += (i == 0 ? "" : i + 1 == from.size() ? " or " : ", ") + from[i];
  return "a " + out + " job";
}

// Whether the job's worker still holds it after this change (job_states.def, "The owner"):
// only a user's action keeps it. A change a worker makes (`worker` given) is that worker's.
bool keeps_owner(std::optional<JobAction> action, JobState from, JobState to,
                 const std::optional<std::string>& worker) {
  if (worker) return false;
  if (action) return action_keeps_owner(*action);
  for (const JobTransition& t : job_transitions())
    if (t.from == from && t.to == to && is_plain_action(t.action) && action_keeps_owner(t.action))
      return true;
  return false;
}

Status not_applicable(const Job& job, JobAction a) {
  std::string hint;
  if (a == JobAction::kResume && job.state == JobState::kCompleted)
    hint = "; a completed job runs further with extend: `lfdemctl extend " + job.id +
           " --strain S` (POST /v1/jobs/" + job.id + "/extend {\"strain\": S}, S the new total strain)";
  return Status::conflict("job " + job.id + " is " + job_state_name(job.state) + ", only " +
                          sources_of(a) + " can " + job_action_name(a) + hint);
}

}  // namespace

Result<Job> JobStore::set_state(const std::string& id, JobState to,
                                const std::optional<std::string>& worker,
                                const std::optional<std::string>& error) {
  return change_state(id, std::nullopt, to, worker, error);
}

Result<Job> JobStore::apply(const std::string& id, JobAction action,
                            const std::optional<std::string>& worker,
                            const std::optional<std::string>& error) {
  return change_state(id, action, std::nullopt, worker, error);
}

Result<Job> JobStore::update_job(const std::string& id,
                                const std::function<Status(sqlite3*, const Job&)>& change) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  auto job = load_job(db, id);
  if (!job.ok()) return job.status();
  if (Status s = change(db, *job); !s.ok()) return s;
  auto after = load_job(db, id);
  if (!after.ok()) return after.status();
  if (Status s = tx.commit(); !s.ok()) return s;
  return after;
}

Result<Job> JobStore::change_state(const std::string& id, std::optional<JobAction> action,
                                   std::optional<JobState> wanted,
                                   const std::optional<std::string>& worker,
                                   const std::optional<std::string>& error) {
  return update_job(id, [&](sqlite3* db, const Job& job) -> Status {
    JobState to = job.state;
    if (action) {
      auto target = transition_target(*action, job.state);
      if (!target) return not_applicable(job, *action);
      to = *target;
    } else {
      to = *wanted;
      if (!plain_transition_allowed(job.state, to)) return not_allowed(job, to);
    }
    if (worker && (job.state != JobState::kRunning || job.owner != worker))
      return Status::conflict("job " + id + " is not running under " + *worker);
    const std::string now = format_utc(env_->now());
    // The WHERE repeats the state read above: the update applies to that state or not at all.
    const std::string q = "UPDATE jobs SET state = ?1, updated_at = ?2, owner = CASE WHEN ?6 "
                          "THEN owner ELSE NULL END, finished_at = CASE WHEN ?1 IN " + job_state_sql_list(is_closed) +
                          " THEN ?2 ELSE finished_at END, error = COALESCE(?3, error) "
                          "WHERE id = ?4 AND state = ?5";
    sql::Stmt up(db, q.c_str());
    // Every client reads the error: paths in it are shown below the data directory.
    std::optional<std::string> shown;
    if (error) shown = relative_to_data_dir(*error, data_dir_);
    up.bind(1, std::string(job_state_name(to))).bind(2, now).bind(3, shown).bind(4, id);
    up.bind(5, std::string(job_state_name(job.state)));
    up.bind(6, static_cast<std::int64_t>(keeps_owner(action, job.state, to, worker) ? 1 : 0));
    if (Status s = up.run(); !s.ok()) return s;
    if (sqlite3_changes(db) != 1)
      return Status::internal("job " + id + " changed under a write lock");
    return Status();
  });
}

Result<Job> JobStore::cancel(const std::string& id) { return apply(id, JobAction::kCancel); }
Result<Job> JobStore::pause(const std::string& id) { return apply(id, JobAction::kPause); }
// Only from paused: running -> queued is a worker's release, not a user's resume.
Result<Job> JobStore::resume(const std::string& id) { return apply(id, JobAction::kResume); }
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
    const std::string sql_text = std::string("UPDATE jobs SET state = '") + job_state_name(JobState::kCompleted) +
                     "', owner = NULL, finished_at = ?1, updated_at = ?1, strain = ?2, eta_r = ?3, "
                     "wall_seconds = ?4, steps_per_second = ?5 WHERE id = ?6 AND state = '" +
                     job_state_name(JobState::kRunning) + "' AND owner = ?7";
    sql::Stmt up(db, sql_text.c_str());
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
  return apply(id, JobAction::kFail, worker, error);
}
Result<Job> JobStore::release(const std::string& id, const std::string& worker) {
  return apply(id, JobAction::kRelease, worker);
}
Result<Job> JobStore::release_with_error(const std::string& id, const std::string& worker,
                                         const std::string& error) {
  return apply(id, JobAction::kRelease, worker, error);
}

Status JobStore::let_go(const std::string& id, const std::string& worker) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  // Not from the claim's state: a running job leaves its worker by that worker's action.
  const JobState held = *transition_target(JobAction::kClaim, JobState::kQueued);
  const std::string q = "UPDATE jobs SET owner = NULL WHERE id = ?1 AND owner = ?2 AND state != " +
                        job_state_sql(held);
  sql::Stmt up(db, q.c_str());
  return up.bind(1, id).bind(2, worker).run();
}

Result<Job> JobStore::extend(const std::string& id, double new_target_strain,
                             const std::function<Status(const std::string&)>& check) {
  return update_job(id, [&](sqlite3* db, const Job& job) -> Status {
    const auto to = transition_target(JobAction::kExtend, job.state);
    if (!to) return not_applicable(job, JobAction::kExtend);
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
                 "UPDATE jobs SET state = ?6, spec = ?1, spec_hash = ?2, "
                 "target_strain = ?3, finished_at = NULL, updated_at = ?4 "
                 "WHERE id = ?5 AND state = ?7");
    up.bind(1, text).bind(2, fnv1a64_hex(text)).bind(3, new_target_strain);
    up.bind(4, format_utc(env_->now())).bind(5, id);
    up.bind(6, std::string(job_state_name(*to))).bind(7, std::string(job_state_name(job.state)));
    return up.run();
  });
}

Status JobStore::record_checkpoint(const CheckpointRecord& r) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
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
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  std::vector<std::string> ids;
  // Every state the system's requeue leads from (running), to where it leads (queued).
  auto from = [](JobState s) { return transition_target(JobAction::kRequeue, s).has_value(); };
  const JobState to = *transition_target(JobAction::kRequeue, JobState::kRunning);
  const std::string pick = "SELECT id FROM jobs WHERE state IN " + job_state_sql_list(from) +
                           " AND COALESCE(owner, '') != ?1 ORDER BY seq";
  sql::Stmt q(db, pick.c_str());
  q.bind(1, keep_owner);
  for (;;) {
    Result<bool> row = q.step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    ids.push_back(q.text(0));
  }
  const std::string change = "UPDATE jobs SET state = " + job_state_sql(to) +
                             ", owner = NULL, updated_at = ?1 WHERE state IN " +
                             job_state_sql_list(from) + " AND COALESCE(owner, '') != ?2";
  sql::Stmt up(db, change.c_str());
  if (Status s = up.bind(1, format_utc(env_->now())).bind(2, keep_owner).run(); !s.ok())
    return s;
  // A paused, queued or closed job still held by a worker of the dead process (it was paused
  // or cancelled while running): that worker is gone, so its hold is.
  const std::string unhold = "UPDATE jobs SET owner = NULL WHERE owner IS NOT NULL AND "
                             "owner != ?1 AND state NOT IN " + job_state_sql_list(from);
  sql::Stmt free_held(db, unhold.c_str());
  if (Status s = free_held.bind(1, keep_owner).run(); !s.ok()) return s;
  if (Status s = tx.commit(); !s.ok()) return s;
  return ids;
}

}  // namespace lfdem::store
