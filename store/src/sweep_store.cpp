// JobStore: sweeps, their points, reuse of jobs by spec hash, and the retry of failed jobs.
// Every write is a BEGIN IMMEDIATE transaction; a sweep's points go in batches of
// kSweepPointsPerTransaction, so no transaction holds the write lock for long (one transaction
// of 5000 points held it for 24-58 s, and the workers' checkpoint records failed meanwhile).
#include <algorithm>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include "job_store_internal.hpp"
#include "lfdem/store/checksum.hpp"

namespace lfdem::store {
namespace {

const char* const kSweepColumns =
    "id, name, mode, replicas, base, axes, body_hash, idempotency_key, created_at, updated_at";

Sweep row_to_sweep(const sql::Stmt& s) {
  Sweep w;
  w.id = s.text(0);
  w.name = s.text(1);
  w.mode = s.text(2);
  w.replicas = static_cast<int>(s.int64(3));
  w.base = s.text(4);
  w.axes = s.text(5);
  w.body_hash = s.text(6);
  w.idempotency_key = s.opt_text(7);
  w.created_at = s.text(8);
  w.updated_at = s.text(9);
  return w;
}

Status load_points(sqlite3* db, Sweep& w) {
  sql::Stmt s(db,
              "SELECT idx, axis_values, replica, job_id, reused, error FROM sweep_points "
              "WHERE sweep_id = ?1 ORDER BY idx");
  s.bind(1, w.id);
  w.points.clear();
  for (;;) {
    Result<bool> row = s.step();
    if (!row.ok()) return row.status();
    if (!*row) return {};
    SweepPoint p;
    p.index = static_cast<int>(s.int64(0));
    p.values = s.text(1);
    p.replica = static_cast<int>(s.int64(2));
    p.job_id = s.text(3);
    p.reused = s.int64(4) != 0;
    p.error = s.opt_text(5);
    w.points.push_back(std::move(p));
  }
}

Result<Sweep> load_sweep(sqlite3* db, const std::string& id) {
  const std::string q = std::string("SELECT ") + kSweepColumns + " FROM sweeps WHERE id = ?1";
  sql::Stmt s(db, q.c_str());
  s.bind(1, id);
  Result<bool> row = s.step();
  if (!row.ok()) return row.status();
  if (!*row) return Status::not_found("sweep " + id + " does not exist");
  Sweep w = row_to_sweep(s);
  if (Status st = load_points(db, w); !st.ok()) return st;
  if (Status st = load_chain(db, w); !st.ok()) return st;
  return w;
}

// The reusable job of that hash on `db`: newest completed, else the newest that is not closed
// (queued/running/paused). A job closed without its result (failed, cancelled) is never reused.
Result<std::optional<std::string>> reusable_job(sqlite3* db, const std::string& hash) {
  const std::string done = job_state_sql(JobState::kCompleted);
  const std::string q =
      "SELECT id FROM jobs WHERE spec_hash = ?1 AND state IN " +
      job_state_sql_list([](JobState st) { return !is_closed(st) || st == JobState::kCompleted; }) +
      " ORDER BY (state = " + done + ") DESC, seq DESC LIMIT 1";
  sql::Stmt s(db, q.c_str());
  s.bind(1, hash);
  Result<bool> row = s.step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<std::string>();
  return std::optional<std::string>(s.text(0));
}

// True when sweep `id` holds a point of these values and replica (the index
// sweep_points_by_values answers it).
Result<bool> holds_point(sqlite3* db, const std::string& id, const NewSweepPoint& p) {
  sql::Stmt have(db,
                 "SELECT 1 FROM sweep_points WHERE sweep_id = ?1 AND axis_values = ?2 "
                 "AND replica = ?3");
  have.bind(1, id).bind(2, p.values).bind(3, p.replica);
  return have.step();
}

// The sweep's point count and the next free index, inside the caller's transaction.
Status point_count(sqlite3* db, const std::string& id, std::int64_t& count, int& next) {
  sql::Stmt q(db, "SELECT COUNT(*), COALESCE(MAX(idx) + 1, 0) FROM sweep_points WHERE sweep_id = ?1");
  q.bind(1, id);
  Result<bool> row = q.step();
  if (!row.ok()) return row.status();
  count = q.int64(0);
  next = static_cast<int>(q.int64(1));
  return {};
}

}  // namespace

// kConflict unless the sweep, holding `held` points, may take the distinct points of `points`
// it does not hold yet.
Status check_cap(sqlite3* db, const std::string& id, std::int64_t held,
                 const std::vector<NewSweepPoint>& points) {
  std::set<std::pair<std::string, int>> fresh;
  for (const NewSweepPoint& p : points) {
    if (fresh.count({p.values, p.replica})) continue;
    Result<bool> dup = holds_point(db, id, p);
    if (!dup.ok()) return dup.status();
    if (!*dup) fresh.insert({p.values, p.replica});
  }
  const std::int64_t total = held + static_cast<std::int64_t>(fresh.size());
  if (total > kMaxPointsPerSweep)
    return Status::conflict("points: sweep " + id + " would hold " + std::to_string(total) +
                            " points, more than the " + std::to_string(kMaxPointsPerSweep) +
                            " a sweep may hold (it holds " + std::to_string(held) + ")");
  return {};
}

// Inserts points[from, to) (and the jobs they need) of sweep `id` from index `next` on,
// skipping those whose (values, replica) the sweep already holds. Inside the caller's
// transaction.
Status insert_points(sqlite3* db, Env& env, const std::string& data_dir, const std::string& id,
                     int next, const std::vector<NewSweepPoint>& points, std::size_t from,
                     std::size_t to, const std::string& now, std::vector<int>* added,
                     int* jobs_created) {
  for (std::size_t i = from; i < to; ++i) {
    const NewSweepPoint& p = points[i];
    Result<bool> dup = holds_point(db, id, p);
    if (!dup.ok()) return dup.status();
    if (*dup) continue;
    auto canonical = canonical_spec(p.job_spec);
    if (!canonical.ok()) return canonical.status();
    auto reuse = reusable_job(db, fnv1a64_hex(*canonical));
    if (!reuse.ok()) return reuse.status();
    std::string job_id;
    if (*reuse) {
      job_id = **reuse;
    } else {
      NewJob nj;
      nj.name = p.job_name;
      nj.priority = p.priority;
      nj.spec = p.job_spec;
      nj.target_strain = p.target_strain;
      auto made = insert_job(db, env, data_dir, nj, *canonical, now);
      if (!made.ok()) return made.status();
      job_id = *made;
      if (jobs_created) ++*jobs_created;
    }
    const int idx = p.index >= 0 ? p.index : next++;  // a chain's first points come numbered
    sql::Stmt ins(db,
                  "INSERT INTO sweep_points (sweep_id, idx, axis_values, replica, job_id, reused) "
                  "VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
    ins.bind(1, id).bind(2, idx).bind(3, p.values).bind(4, p.replica).bind(5, job_id);
    ins.bind(6, reuse->has_value() ? 1 : 0);
    if (Status s = ins.run(); !s.ok()) return s;
    if (added) added->push_back(idx);
  }
  return {};
}

namespace {

std::size_t first_batch_end(const std::vector<NewSweepPoint>& points) {
  return std::min(points.size(), static_cast<std::size_t>(kSweepPointsPerTransaction));
}

// Inserts points[from, end) of sweep `id`, kSweepPointsPerTransaction per transaction, each
// taking the next indices and checking the cap again (another call may have added points since
// the first transaction's check).
Status insert_remaining_points(sqlite3* db, sql::WriteGate* gate, Env& env,
                               const std::string& data_dir,
                               const std::string& id, const std::vector<NewSweepPoint>& points,
                               std::size_t from, const std::string& now,
                               std::vector<int>* added, int* jobs_created) {
  while (from < points.size()) {
    const std::size_t to =
        std::min(points.size(), from + static_cast<std::size_t>(kSweepPointsPerTransaction));
    sql::Tx tx(db, gate);
    if (!tx.status().ok()) return tx.status();
    std::int64_t held = 0;
    int next = 0;
    if (Status s = point_count(db, id, held, next); !s.ok()) return s;
    const std::vector<NewSweepPoint> batch(points.begin() + from, points.begin() + to);
    if (Status s = check_cap(db, id, held, batch); !s.ok()) return s;
    if (Status s = insert_points(db, env, data_dir, id, next, points, from, to, now, added,
                                 jobs_created);
        !s.ok())
      return s;
    if (Status s = tx.commit(); !s.ok()) return s;
    from = to;
  }
  return {};
}

}  // namespace

Result<std::string> insert_sweep(sqlite3* db, Env& env, const std::string& data_dir,
                                 const NewSweep& ns, const std::string& now, int* jobs_created) {
  sql::Stmt ins(db,
                "INSERT INTO sweeps (id, name, mode, replicas, base, axes, body_hash, "
                "idempotency_key, created_at, updated_at) "
                "VALUES ('', ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?8)");
  ins.bind(1, ns.name).bind(2, ns.mode).bind(3, ns.replicas).bind(4, ns.base).bind(5, ns.axes);
  ins.bind(6, ns.body_hash).bind(7, ns.idempotency_key).bind(8, now);
  if (Status s = ins.run(); !s.ok()) return s;
  const std::int64_t seq = sqlite3_last_insert_rowid(db);
  sql::Stmt name(db, "UPDATE sweeps SET id = printf('s-%06d', seq) WHERE seq = ?1");
  if (Status s = name.bind(1, seq).run(); !s.ok()) return s;
  std::string id;
  {
    // Finalized before the first batch commits: a statement left on its row pins its read
    // snapshot, and once another writer has had its turn (sql::WriteGate) the next batch's
    // BEGIN IMMEDIATE fails at once (SQLITE_BUSY_SNAPSHOT).
    sql::Stmt idq(db, "SELECT id FROM sweeps WHERE seq = ?1");
    idq.bind(1, seq);
    Result<bool> r = idq.step();
    if (!r.ok()) return r.status();
    if (!*r) return Status::internal("lost the sweep just inserted");
    id = idq.text(0);
  }
  if (Status s = check_cap(db, id, 0, ns.points); !s.ok()) return s;
  if (ns.chain)
    if (Status s = insert_chain(db, id, *ns.chain, ns.links); !s.ok()) return s;
  if (Status s = insert_points(db, env, data_dir, id, 0, ns.points, 0, first_batch_end(ns.points),
                               now, nullptr, jobs_created);
      !s.ok())
    return s;
  return id;
}

Result<std::optional<Job>> JobStore::find_job_by_spec_hash(const std::string& spec_hash) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  auto id = reusable_job(lease->get(), spec_hash);
  if (!id.ok()) return id.status();
  if (!*id) return std::optional<Job>();
  auto job = load_job(lease->get(), **id);
  if (!job.ok()) return job.status();
  return std::optional<Job>(std::move(*job));
}

Result<Job> JobStore::retry(const std::string& id) {
  return update_job(id, [&](sqlite3* db, const Job& job) -> Status {
    const auto to = transition_target(JobAction::kRetry, job.state);
    if (!to)
      return Status::conflict("job " + id + " is " + job_state_name(job.state) +
                              ", only a failed job can be retried");
    sql::Stmt up(db,
                 "UPDATE jobs SET state = ?3, error = NULL, owner = NULL, "
                 "finished_at = NULL, updated_at = ?1 WHERE id = ?2 AND state = ?4");
    up.bind(1, format_utc(env_->now())).bind(2, id).bind(3, std::string(job_state_name(*to)));
    return up.bind(4, std::string(job_state_name(job.state))).run();
  });
}

Result<SweepCreateResult> JobStore::create_sweep(const NewSweep& ns) {
  if (ns.mode != "product" && ns.mode != "zip")
    return Status::invalid("mode: must be product or zip");
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  if (ns.idempotency_key) {
    sql::Stmt q(db, "SELECT id, body_hash FROM sweeps WHERE idempotency_key = ?1");
    q.bind(1, *ns.idempotency_key);
    Result<bool> row = q.step();
    if (!row.ok()) return row.status();
    if (*row) {
      if (q.text(1) != ns.body_hash)
        return Status::conflict("idempotency_key: already used for sweep " + q.text(0) +
                                " with a different body");
      auto first = load_sweep(db, q.text(0));
      if (!first.ok()) return first.status();
      return SweepCreateResult{std::move(*first), false, 0};
    }
  }
  const std::string now = format_utc(env_->now());
  int jobs_created = 0;
  auto inserted = insert_sweep(db, *env_, data_dir_, ns, now, &jobs_created);
  if (!inserted.ok()) return inserted.status();
  const std::string id = *inserted;
  const std::size_t first = first_batch_end(ns.points);
  if (Status s = tx.commit(); !s.ok()) return s;
  if (Status s = insert_remaining_points(db, lease->gate(), *env_, data_dir_, id, ns.points,
                                         first, now, nullptr, &jobs_created);
      !s.ok())
    return s;
  auto sweep = load_sweep(db, id);
  if (!sweep.ok()) return sweep.status();
  return SweepCreateResult{std::move(*sweep), true, jobs_created};
}

Result<Sweep> JobStore::get_sweep(const std::string& id) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  return load_sweep(lease->get(), id);
}

Result<std::vector<Sweep>> JobStore::list_sweeps() {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  const std::string q = std::string("SELECT ") + kSweepColumns + " FROM sweeps ORDER BY seq";
  sql::Stmt s(db, q.c_str());
  std::vector<Sweep> out;
  for (;;) {
    Result<bool> row = s.step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    out.push_back(row_to_sweep(s));
  }
  for (Sweep& w : out) {
    if (Status st = load_points(db, w); !st.ok()) return st;
    if (Status st = load_chain(db, w); !st.ok()) return st;
  }
  return out;
}

Result<Sweep> JobStore::add_sweep_points(const std::string& id, const std::string& axes,
                                         const std::vector<NewSweepPoint>& points,
                                         std::vector<int>* added) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  sql::Stmt up(db, "UPDATE sweeps SET axes = ?1, updated_at = ?2 WHERE id = ?3");
  const std::string now = format_utc(env_->now());
  if (Status s = up.bind(1, axes).bind(2, now).bind(3, id).run(); !s.ok()) return s;
  if (sqlite3_changes(db) != 1) return Status::not_found("sweep " + id + " does not exist");
  std::int64_t held = 0;
  int next = 0;
  if (Status s = point_count(db, id, held, next); !s.ok()) return s;
  if (Status s = check_cap(db, id, held, points); !s.ok()) return s;
  const std::size_t first = first_batch_end(points);
  if (Status s = insert_points(db, *env_, data_dir_, id, next, points, 0, first, now, added,
                               nullptr);
      !s.ok())
    return s;
  if (Status s = tx.commit(); !s.ok()) return s;
  if (Status s = insert_remaining_points(db, lease->gate(), *env_, data_dir_, id, points,
                                         first, now, added, nullptr);
      !s.ok())
    return s;
  return load_sweep(db, id);
}

Status JobStore::set_point_error(const std::string& sweep_id, int index,
                                 const std::optional<std::string>& error) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  sql::Stmt up(db, "UPDATE sweep_points SET error = ?1 WHERE sweep_id = ?2 AND idx = ?3");
  if (Status s = up.bind(1, error).bind(2, sweep_id).bind(3, index).run(); !s.ok()) return s;
  if (sqlite3_changes(db) != 1)
    return Status::not_found("sweep " + sweep_id + " has no point " + std::to_string(index));
  return tx.commit();
}

}  // namespace lfdem::store
