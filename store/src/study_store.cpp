// JobStore: studies (study_records.hpp). A study and its sweep are created in one transaction;
// each later decision is appended before the server carries it out and gets its job after, so
// that a crash between the two leaves a decision without a job, which the restarted server
// carries out (idempotently) instead of deciding again.
#include "job_store_internal.hpp"

namespace lfdem::store {
namespace {

const char* const kStudyColumns =
    "id, kind, sweep_id, request, state, stopped, reason, created_at, updated_at";

Study row_to_study(const sql::Stmt& s) {
  Study t;
  t.id = s.text(0);
  t.kind = s.text(1);
  t.sweep_id = s.text(2);
  t.request = s.text(3);
  t.state = s.text(4);
  t.stopped = s.opt_text(5);
  t.reason = s.opt_text(6);
  t.created_at = s.text(7);
  t.updated_at = s.text(8);
  return t;
}

Status load_decisions(sqlite3* db, Study& t) {
  sql::Stmt s(db,
              "SELECT idx, action, detail, job_id, decided_at, applied_at FROM study_decisions "
              "WHERE study_id = ?1 ORDER BY idx");
  s.bind(1, t.id);
  t.decisions.clear();
  for (;;) {
    Result<bool> row = s.step();
    if (!row.ok()) return row.status();
    if (!*row) return {};
    StudyDecisionRecord d;
    d.index = static_cast<int>(s.int64(0));
    d.action = s.text(1);
    d.detail = s.text(2);
    d.job_id = s.opt_text(3);
    d.decided_at = s.text(4);
    d.applied_at = s.opt_text(5);
    t.decisions.push_back(std::move(d));
  }
}

Result<Study> load_study(sqlite3* db, const std::string& id) {
  const std::string q = std::string("SELECT ") + kStudyColumns + " FROM studies WHERE id = ?1";
  sql::Stmt s(db, q.c_str());
  s.bind(1, id);
  Result<bool> row = s.step();
  if (!row.ok()) return row.status();
  if (!*row) return Status::not_found("study " + id + " does not exist");
  Study t = row_to_study(s);
  if (Status st = load_decisions(db, t); !st.ok()) return st;
  return t;
}

Status insert_decision(sqlite3* db, const std::string& id, const StudyDecisionRecord& d,
                       const std::string& now) {
  sql::Stmt ins(db,
                "INSERT INTO study_decisions (study_id, idx, action, detail, job_id, decided_at, "
                "applied_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  ins.bind(1, id).bind(2, d.index).bind(3, d.action).bind(4, d.detail).bind(5, d.job_id);
  ins.bind(6, now).bind(7, d.job_id ? std::optional<std::string>(now) : std::nullopt);
  return ins.run();
}

Status touch(sqlite3* db, const std::string& id, const std::string& now) {
  sql::Stmt up(db, "UPDATE studies SET updated_at = ?1 WHERE id = ?2");
  return up.bind(1, now).bind(2, id).run();
}

// The study's state inside the caller's transaction (kNotFound when there is none).
Result<std::string> study_state(sqlite3* db, const std::string& id) {
  sql::Stmt q(db, "SELECT state FROM studies WHERE id = ?1");
  q.bind(1, id);
  Result<bool> row = q.step();
  if (!row.ok()) return row.status();
  if (!*row) return Status::not_found("study " + id + " does not exist");
  return q.text(0);
}

}  // namespace

Result<Study> JobStore::create_study(const NewStudy& ns) {
  if (ns.sweep.points.size() > static_cast<std::size_t>(kSweepPointsPerTransaction))
    return Status::invalid("a study starts with at most " +
                           std::to_string(kSweepPointsPerTransaction) + " points");
  if (ns.decisions.size() != ns.sweep.points.size())
    return Status::invalid("a study's first decisions are its sweep's first points, one each");
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  const std::string now = format_utc(env_->now());
  auto sweep_id = insert_sweep(db, *env_, data_dir_, ns.sweep, now, nullptr);
  if (!sweep_id.ok()) return sweep_id.status();
  sql::Stmt ins(db,
                "INSERT INTO studies (id, kind, sweep_id, request, state, created_at, updated_at) "
                "VALUES ('', ?1, ?2, ?3, 'running', ?4, ?4)");
  ins.bind(1, ns.kind).bind(2, *sweep_id).bind(3, ns.request).bind(4, now);
  if (Status s = ins.run(); !s.ok()) return s;
  const std::int64_t seq = sqlite3_last_insert_rowid(db);
  sql::Stmt name(db, "UPDATE studies SET id = printf('st-%06d', seq) WHERE seq = ?1");
  if (Status s = name.bind(1, seq).run(); !s.ok()) return s;
  std::string id;
  {
    sql::Stmt idq(db, "SELECT id FROM studies WHERE seq = ?1");
    idq.bind(1, seq);
    Result<bool> r = idq.step();
    if (!r.ok()) return r.status();
    if (!*r) return Status::internal("lost the study just inserted");
    id = idq.text(0);
  }
  {
    // The first decisions' jobs are the sweep's points, in order.
    sql::Stmt pts(db, "SELECT job_id FROM sweep_points WHERE sweep_id = ?1 ORDER BY idx");
    pts.bind(1, *sweep_id);
    std::vector<std::string> jobs;
    for (;;) {
      Result<bool> r = pts.step();
      if (!r.ok()) return r.status();
      if (!*r) break;
      jobs.push_back(pts.text(0));
    }
    if (jobs.size() != ns.decisions.size())
      return Status::invalid("the study's first points are not distinct (" +
                             std::to_string(jobs.size()) + " points for " +
                             std::to_string(ns.decisions.size()) + " decisions)");
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      StudyDecisionRecord d = ns.decisions[i];
      d.index = static_cast<int>(i);
      d.job_id = jobs[i];
      if (Status s = insert_decision(db, id, d, now); !s.ok()) return s;
    }
  }
  if (Status s = tx.commit(); !s.ok()) return s;
  return load_study(db, id);
}

Result<Study> JobStore::get_study(const std::string& id) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  return load_study(lease->get(), id);
}

Result<std::vector<Study>> JobStore::list_studies() {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  const std::string q = std::string("SELECT ") + kStudyColumns + " FROM studies ORDER BY seq";
  sql::Stmt s(db, q.c_str());
  std::vector<Study> out;
  for (;;) {
    Result<bool> row = s.step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    out.push_back(row_to_study(s));
  }
  for (Study& t : out)
    if (Status st = load_decisions(db, t); !st.ok()) return st;
  return out;
}

Status JobStore::add_study_decision(const std::string& id, const StudyDecisionRecord& d) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  auto state = study_state(db, id);
  if (!state.ok()) return state.status();
  if (*state != "running")
    return Status::conflict("study " + id + " is " + *state + ", it decides nothing more");
  {
    sql::Stmt n(db, "SELECT COUNT(*) FROM study_decisions WHERE study_id = ?1");
    n.bind(1, id);
    Result<bool> row = n.step();
    if (!row.ok()) return row.status();
    if (n.int64(0) != d.index)
      return Status::conflict("study " + id + " holds " + std::to_string(n.int64(0)) +
                              " decisions; decision " + std::to_string(d.index) +
                              " is not the next one");
  }
  const std::string now = format_utc(env_->now());
  if (Status s = insert_decision(db, id, d, now); !s.ok()) return s;
  if (Status s = touch(db, id, now); !s.ok()) return s;
  return tx.commit();
}

Status JobStore::set_study_decision_job(const std::string& id, int index,
                                        const std::string& job_id) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  const std::string now = format_utc(env_->now());
  sql::Stmt up(db,
               "UPDATE study_decisions SET job_id = ?1, applied_at = ?2 "
               "WHERE study_id = ?3 AND idx = ?4 AND job_id IS NULL");
  if (Status s = up.bind(1, job_id).bind(2, now).bind(3, id).bind(4, index).run(); !s.ok())
    return s;
  if (sqlite3_changes(db) != 1)
    return Status::conflict("decision " + std::to_string(index) + " of study " + id +
                            " does not exist or has its job already");
  if (Status s = touch(db, id, now); !s.ok()) return s;
  return tx.commit();
}

Status JobStore::close_study(const std::string& id, const std::string& state,
                             const std::optional<std::string>& stopped,
                             const std::string& reason) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  auto current = study_state(db, id);
  if (!current.ok()) return current.status();
  if (*current != "running")
    return Status::conflict("study " + id + " is " + *current + ", not running");
  const std::string now = format_utc(env_->now());
  sql::Stmt up(db,
               "UPDATE studies SET state = ?1, stopped = ?2, reason = ?3, updated_at = ?4 "
               "WHERE id = ?5");
  if (Status s = up.bind(1, state).bind(2, stopped).bind(3, reason).bind(4, now).bind(5, id).run();
      !s.ok())
    return s;
  return tx.commit();
}

}  // namespace lfdem::store
