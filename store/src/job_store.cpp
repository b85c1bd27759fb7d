// JobStore: connections, schema, creation, queries, claims and progress.
// State transitions and checkpoints are in job_transitions.cpp.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <system_error>

#include "job_store_internal.hpp"
#include "lfdem/store/checksum.hpp"
#include "lfdem/store/layout.hpp"
#include "schema.hpp"

namespace lfdem::store {
namespace {

std::string cursor_for(std::int64_t seq) { return "c" + std::to_string(seq); }

Result<std::int64_t> parse_cursor(const std::string& cursor) {
  // At most 18 digits: any seq fits, and std::stoll cannot overflow (it threw, a 500).
  if (cursor.size() < 2 || cursor.size() > 19 || cursor[0] != 'c' ||
      !std::all_of(cursor.begin() + 1, cursor.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return Status::invalid("cursor: not a cursor this server issued");
  // from_chars, not stoll: an out-of-range number is a bad cursor (400), not an exception (500).
  std::int64_t seq = 0;
  const auto r = std::from_chars(cursor.data() + 1, cursor.data() + cursor.size(), seq);
  if (r.ec != std::errc() || r.ptr != cursor.data() + cursor.size())
    return Status::invalid("cursor: not a cursor this server issued");
  return seq;
}

Status refuse(const std::string& path, const std::string& why) {
  return Status::corruption(path + " failed its start check (" + why +
                            "); refusing to serve. Restore it from a backup, or move it and the "
                            "jobs/ directory beside it away to start an empty store.");
}

// Runs on the opening connection inside the opening transaction, before any migration:
// PRAGMA quick_check must say "ok", and a database without tables (new, or truncated to
// 0 bytes) is refused when job directories exist beside it.
Status check_at_start(sqlite3* db, Env& env, const std::string& path) {
  sql::Stmt check(db, "PRAGMA quick_check(20)");
  std::string problems;
  for (;;) {
    Result<bool> row = check.step();
    if (!row.ok()) return refuse(path, "PRAGMA quick_check: " + row.status().message());
    if (!*row) break;
    const std::string line = check.text(0);
    if (line == "ok") continue;
    problems += (problems.empty() ? "" : "; ") + line;
  }
  if (!problems.empty()) return refuse(path, "PRAGMA quick_check: " + problems);
  sql::Stmt tables(db, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'");
  Result<bool> row = tables.step();
  if (!row.ok()) return refuse(path, row.status().message());
  if (tables.int64(0) > 0) return {};
  const std::string jobs_root = join_path(parent_dir(path), "jobs");
  if (!env.file_exists(jobs_root)) return {};
  auto entries = env.list_dir(jobs_root);
  if (!entries.ok()) return refuse(path, entries.status().message());
  if (entries->empty()) return {};
  return refuse(path, "the database is empty but " + jobs_root + " holds " +
                          std::to_string(entries->size()) + " job director" +
                          (entries->size() == 1 ? "y" : "ies"));
}

}  // namespace

const char* const kJobColumns =
    "seq, id, name, priority, state, spec, spec_hash, idempotency_key, strain, target_strain, "
    "eta_r, wall_seconds, steps_per_second, created_at, started_at, updated_at, finished_at, "
    "attempts, error, owner, executor, slurm_job_id";

Job row_to_job(const sql::Stmt& s) {
  Job j;
  j.id = s.text(1);
  j.name = s.text(2);
  j.priority = static_cast<int>(s.int64(3));
  j.state = parse_job_state(s.text(4)).value_or(JobState::kFailed);
  j.spec = s.text(5);
  j.spec_hash = s.text(6);
  j.idempotency_key = s.opt_text(7);
  j.progress.strain = s.real(8);
  j.progress.target_strain = s.real(9);
  j.progress.eta_r = s.opt_real(10);
  j.progress.wall_seconds = s.real(11);
  j.progress.steps_per_second = s.real(12);
  j.created_at = s.text(13);
  j.started_at = s.opt_text(14);
  j.updated_at = s.text(15);
  j.finished_at = s.opt_text(16);
  j.attempts = static_cast<int>(s.int64(17));
  j.error = s.opt_text(18);
  j.owner = s.opt_text(19);
  j.executor = s.opt_text(20);
  j.slurm_job_id = s.opt_text(21);
  return j;
}

Result<std::vector<CheckpointRecord>> load_checkpoints(sqlite3* db, const std::string& id) {
  sql::Stmt s(db,
              "SELECT job_id, strain, file, committed_at, bytes, checksum FROM checkpoints "
              "WHERE job_id = ?1 ORDER BY strain, committed_at");
  s.bind(1, id);
  std::vector<CheckpointRecord> out;
  for (;;) {
    Result<bool> row = s.step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    out.push_back({s.text(0), s.real(1), s.text(2), s.text(3),
                   static_cast<std::uint64_t>(s.int64(4)), s.text(5)});
  }
  return out;
}

Result<Job> load_job(sqlite3* db, const std::string& id) {
  const std::string q = std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?1";
  sql::Stmt s(db, q.c_str());
  s.bind(1, id);
  Result<bool> row = s.step();
  if (!row.ok()) return row.status();
  if (!*row) return Status::not_found("job " + id + " does not exist");
  Job job = row_to_job(s);
  auto cps = load_checkpoints(db, id);
  if (!cps.ok()) return cps.status();
  job.checkpoints = std::move(*cps);
  return job;
}

Result<std::string> canonical_spec(const std::string& spec) {
  nlohmann::json j = nlohmann::json::parse(spec, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return Status::invalid("spec: not a JSON object");
  return j.dump();
}

Result<std::string> insert_job(sqlite3* db, Env& env, const std::string& data_dir,
                               const NewJob& nj, const std::string& canonical,
                               const std::string& now) {
  // A new job starts queued: the state claim takes jobs from.
  const std::string q = "INSERT INTO jobs (id, name, priority, state, spec, spec_hash, "
                        "idempotency_key, target_strain, created_at, updated_at) "
                        "VALUES ('', ?1, ?2, " + job_state_sql(JobState::kQueued) +
                        ", ?3, ?4, ?5, ?6, ?7, ?7)";
  sql::Stmt ins(db, q.c_str());
  ins.bind(1, nj.name).bind(2, nj.priority).bind(3, nj.spec).bind(4, fnv1a64_hex(canonical));
  ins.bind(5, nj.idempotency_key).bind(6, nj.target_strain).bind(7, now);
  if (Status s = ins.run(); !s.ok()) return s;
  const std::int64_t seq = sqlite3_last_insert_rowid(db);
  sql::Stmt name(db, "UPDATE jobs SET id = printf('j-%06d', seq) WHERE seq = ?1");
  if (Status s = name.bind(1, seq).run(); !s.ok()) return s;
  sql::Stmt idq(db, "SELECT id FROM jobs WHERE seq = ?1");
  idq.bind(1, seq);
  Result<bool> r = idq.step();
  if (!r.ok()) return r.status();
  if (!*r) return Status::internal("lost the row just inserted");
  std::string id = idq.text(0);
  // A directory left by an earlier store (a lost or replaced jobs.db) holds another job's
  // checkpoints and rows; serving them as this job's would be silent corruption.
  const std::string dir = job_dir(data_dir, id);
  if (env.file_exists(dir))
    return Status::conflict("job directory jobs/" + id + " already exists but jobs.db has no job " +
                            id + "; refusing to reuse it (was jobs.db replaced?)");
  return id;
}

// ---- Pool ----

JobStore::Pool::~Pool() {
  for (sqlite3* db : idle_) sqlite3_close_v2(db);
}

Result<sqlite3*> JobStore::Pool::open_connection() {
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(path_.c_str(), &db,
                           SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                           nullptr);
  if (rc != SQLITE_OK) {
    Status s = sql::error(db, rc, "open " + path_);
    sqlite3_close_v2(db);
    return s;
  }
  // busy_timeout first: switching to WAL needs a lock another connection may hold.
  sqlite3_busy_timeout(db, options_.busy_timeout_ms);
  for (const char* pragma : {"PRAGMA journal_mode=WAL", "PRAGMA synchronous=FULL",
                             "PRAGMA foreign_keys=ON"}) {
    if (Status s = sql::exec(db, pragma); !s.ok()) {
      sqlite3_close_v2(db);
      return s;
    }
  }
  return db;
}

Result<JobStore::Pool::Lease> JobStore::Pool::acquire() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!idle_.empty()) {
      sqlite3* db = idle_.back();
      idle_.pop_back();
      return Lease(this, db);
    }
  }
  auto db = open_connection();
  if (!db.ok()) return db.status();
  return Lease(this, *db);
}

void JobStore::Pool::release(sqlite3* db) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (idle_.size() < kMaxIdle) {
      idle_.push_back(db);
      return;
    }
  }
  sqlite3_close_v2(db);
}

// ---- JobStore ----

JobStore::JobStore(std::shared_ptr<Env> env, std::unique_ptr<Pool> pool, std::string data_dir)
    : env_(std::move(env)), pool_(std::move(pool)), data_dir_(std::move(data_dir)) {}
JobStore::~JobStore() = default;

namespace {

// jobs.db holds every spec and result path: readable by its owner only, whatever the umask.
// The file is made (or tightened) before SQLite opens it, because SQLite gives the -wal and
// -shm files it creates the database file's permission bits. SQLite does its own I/O, so this
// is plain POSIX rather than Env.
Status make_private(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0)
    return Status::io_error("open " + path + ": " + std::generic_category().message(errno));
  const int rc = ::fchmod(fd, 0600);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return Status::io_error("chmod " + path + ": " + std::generic_category().message(err));
  for (const char* suffix : {"-wal", "-shm"}) (void)::chmod((path + suffix).c_str(), 0600);
  return {};
}

}  // namespace

Result<std::unique_ptr<JobStore>> JobStore::open(const std::string& path, std::shared_ptr<Env> env,
                                                 StoreOptions options) {
  if (Status s = env->create_dirs(parent_dir(path)); !s.ok()) return s;
  if (Status s = make_private(path); !s.ok()) return s;
  auto pool = std::make_unique<Pool>(path, options);
  auto lease = pool->acquire();
  if (!lease.ok()) return refuse(path, lease.status().message());
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  static_assert(kSchemaVersion > 0);
  if (latest_schema_version() != kSchemaVersion)
    return Status::internal("schema migrations reach version " +
                            std::to_string(latest_schema_version()) + ", JobStore expects " +
                            std::to_string(kSchemaVersion));
  if (Status s = check_at_start(db, *env, path); !s.ok()) return s;
  if (Status s = apply_schema(db, path); !s.ok()) return s;
  if (Status s = tx.commit(); !s.ok()) return s;
  return std::unique_ptr<JobStore>(
      new JobStore(std::move(env), std::move(pool), parent_dir(path)));
}

Result<CreateResult> JobStore::create(const NewJob& nj) {
  auto canonical = canonical_spec(nj.spec);
  if (!canonical.ok()) return canonical.status();
  const std::string hash = fnv1a64_hex(*canonical);
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();

  if (nj.idempotency_key) {
    sql::Stmt q(db, "SELECT id, spec_hash FROM jobs WHERE idempotency_key = ?1");
    q.bind(1, *nj.idempotency_key);
    Result<bool> row = q.step();
    if (!row.ok()) return row.status();
    if (*row) {
      if (q.text(1) != hash)
        return Status::conflict("idempotency_key: already used for job " + q.text(0) +
                                " with a different spec");
      auto job = load_job(db, q.text(0));
      if (!job.ok()) return job.status();
      return CreateResult{std::move(*job), false};
    }
  }
  auto id = insert_job(db, *env_, data_dir_, nj, *canonical, format_utc(env_->now()));
  if (!id.ok()) return id.status();
  auto job = load_job(db, *id);
  if (!job.ok()) return job.status();
  if (Status s = tx.commit(); !s.ok()) return s;
  return CreateResult{std::move(*job), true};
}

Result<Job> JobStore::get(const std::string& id) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  return load_job(lease->get(), id);
}

Result<JobPage> JobStore::list(const ListOptions& o) {
  const int limit = std::clamp(o.limit, 1, 1000);
  std::int64_t after = 0;
  if (!o.cursor.empty()) {
    auto c = parse_cursor(o.cursor);
    if (!c.ok()) return c.status();
    after = *c;
  }
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  const std::string q = std::string("SELECT ") + kJobColumns +
                        " FROM jobs WHERE seq > ?1 AND (?2 IS NULL OR state = ?2) "
                        "ORDER BY seq LIMIT ?3";
  sql::Stmt s(db, q.c_str());
  s.bind(1, after).bind(3, limit + 1);
  if (o.state) s.bind(2, std::string(job_state_name(*o.state))); else s.bind_null(2);
  JobPage page;
  std::int64_t last_seq = 0;
  for (;;) {
    Result<bool> row = s.step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    if (static_cast<int>(page.jobs.size()) == limit) {
      page.next_cursor = cursor_for(last_seq);
      break;
    }
    page.jobs.push_back(row_to_job(s));
    last_seq = s.int64(0);
  }
  for (Job& j : page.jobs) {
    auto cps = load_checkpoints(db, j.id);
    if (!cps.ok()) return cps.status();
    j.checkpoints = std::move(*cps);
  }
  return page;
}

Result<std::optional<Job>> JobStore::claim_next(const std::string& worker,
                                                const std::string& executor) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  // The claim's source and target states are the table's (job_states.def).
  const JobState from = JobState::kQueued;
  const std::string to = job_state_sql(*transition_target(JobAction::kClaim, from));
  // Only a job nobody holds: a job paused (or cancelled) while running stays its worker's until
  // that worker has stopped and let go (job_states.def, "The owner"); taking it sooner ran it
  // on two workers at once.
  const std::string pick_q = "SELECT id FROM jobs WHERE state = " + job_state_sql(from) +
                             " AND owner IS NULL ORDER BY priority DESC, seq LIMIT 1";
  sql::Stmt pick(db, pick_q.c_str());
  Result<bool> row = pick.step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<Job>();
  const std::string id = pick.text(0);
  const std::string now = format_utc(env_->now());
  const std::string up_q =
      "UPDATE jobs SET state = " + to + ", owner = ?1, attempts = attempts + 1, "
      "started_at = COALESCE(started_at, ?2), updated_at = ?2, "
      "strain = COALESCE((SELECT MAX(strain) FROM checkpoints WHERE job_id = ?3), 0), "
      "executor = ?4, slurm_job_id = NULL WHERE id = ?3 AND owner IS NULL AND state = " +
      job_state_sql(from);
  sql::Stmt up(db, up_q.c_str());
  if (Status s = up.bind(1, worker).bind(2, now).bind(3, id).bind(4, executor).run(); !s.ok())
    return s;
  auto job = load_job(db, id);
  if (!job.ok()) return job.status();
  if (Status s = tx.commit(); !s.ok()) return s;
  return std::optional<Job>(std::move(*job));
}

Status JobStore::update_progress(const std::string& id, const std::string& worker,
                                 const Progress& p) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db, lease->gate());
  if (!tx.status().ok()) return tx.status();
  // Only the owner of a running job (the state a worker's actions start from) reports.
  const std::string q = "UPDATE jobs SET strain = ?1, eta_r = ?2, wall_seconds = ?3, "
                        "steps_per_second = ?4, updated_at = ?5 WHERE id = ?6 AND state = " +
                        job_state_sql(JobState::kRunning) + " AND owner = ?7";
  sql::Stmt up(db, q.c_str());
  up.bind(1, p.strain).bind(2, p.eta_r).bind(3, p.wall_seconds).bind(4, p.steps_per_second);
  up.bind(5, format_utc(env_->now())).bind(6, id).bind(7, worker);
  if (Status s = up.run(); !s.ok()) return s;
  if (sqlite3_changes(db) == 0) {
    auto job = load_job(db, id);
    if (!job.ok()) return job.status();
    return Status::conflict("job " + id + " is " + job_state_name(job->state) +
                            (job->owner ? " under " + *job->owner : std::string()) +
                            ", not running under " + worker);
  }
  return tx.commit();
}

Status JobStore::set_slurm_job_id(const std::string& id, const std::string& worker,
                                  const std::string& slurm_job_id) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  const std::string q = "UPDATE jobs SET slurm_job_id = ?1, error = NULL, updated_at = ?2 "
                        "WHERE id = ?3 AND state = " + job_state_sql(JobState::kRunning) +
                        " AND owner = ?4";
  sql::Stmt up(db, q.c_str());
  up.bind(1, slurm_job_id).bind(2, format_utc(env_->now())).bind(3, id).bind(4, worker);
  if (Status s = up.run(); !s.ok()) return s;
  if (sqlite3_changes(db) == 0)
    return Status::conflict("job " + id + " is not running under " + worker);
  return {};
}

Result<std::map<JobState, std::int64_t>> JobStore::count_by_state() {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sql::Stmt s(lease->get(), "SELECT state, COUNT(*) FROM jobs GROUP BY state");
  std::map<JobState, std::int64_t> out;
  for (JobState st : all_job_states()) out[st] = 0;
  for (;;) {
    Result<bool> row = s.step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    if (auto st = parse_job_state(s.text(0))) out[*st] = s.int64(1);
  }
  return out;
}

}  // namespace lfdem::store
