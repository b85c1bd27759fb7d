// The job database's schema: the version-1 tables and the list of migrations that take a
// database from one version to the next. A fresh database is built the same way an old one is
// upgraded (version-1 tables, then every migration in order), so the two cannot differ.
#include "schema.hpp"

#include <string>

namespace lfdem::store {
namespace {

// Version 1: jobs and their checkpoints (as shipped before sweeps).
const char* const kSchemaV1 = R"sql(
CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  name TEXT NOT NULL DEFAULT '',
  priority INTEGER NOT NULL DEFAULT 0,
  state TEXT NOT NULL CHECK (state IN
      ('queued','running','paused','completed','failed','cancelled')),
  spec TEXT NOT NULL,
  spec_hash TEXT NOT NULL,
  idempotency_key TEXT UNIQUE,
  strain REAL NOT NULL DEFAULT 0,
  target_strain REAL NOT NULL DEFAULT 0,
  eta_r REAL,
  wall_seconds REAL NOT NULL DEFAULT 0,
  steps_per_second REAL NOT NULL DEFAULT 0,
  created_at TEXT NOT NULL,
  started_at TEXT,
  updated_at TEXT NOT NULL,
  finished_at TEXT,
  attempts INTEGER NOT NULL DEFAULT 0,
  error TEXT,
  owner TEXT
);
CREATE INDEX IF NOT EXISTS jobs_by_queue ON jobs (state, priority DESC, seq);
CREATE TABLE IF NOT EXISTS checkpoints (
  job_id TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  strain REAL NOT NULL,
  file TEXT NOT NULL,
  committed_at TEXT NOT NULL,
  bytes INTEGER NOT NULL,
  checksum TEXT NOT NULL,
  PRIMARY KEY (job_id, file)
);
CREATE INDEX IF NOT EXISTS checkpoints_by_strain ON checkpoints (job_id, strain);
)sql";

// Version 1 -> 2: sweeps, their points, and the index the reuse-by-spec-hash query reads.
const char* const kV1ToV2 = R"sql(
CREATE TABLE sweeps (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  name TEXT NOT NULL DEFAULT '',
  mode TEXT NOT NULL CHECK (mode IN ('product','zip')),
  replicas INTEGER NOT NULL,
  base TEXT NOT NULL,
  axes TEXT NOT NULL,
  body_hash TEXT NOT NULL,
  idempotency_key TEXT UNIQUE,
  created_at TEXT NOT NULL,
  updated_at TEXT NOT NULL
);
CREATE TABLE sweep_points (
  sweep_id TEXT NOT NULL REFERENCES sweeps (id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  axis_values TEXT NOT NULL,
  replica INTEGER NOT NULL,
  job_id TEXT NOT NULL REFERENCES jobs (id),
  reused INTEGER NOT NULL DEFAULT 0,
  error TEXT,
  PRIMARY KEY (sweep_id, idx)
);
CREATE INDEX jobs_by_spec_hash ON jobs (spec_hash, seq);
)sql";

// Version 2 -> 3: which executor ran a job, and its Slurm job id (issue 8). NULL for jobs
// never claimed and, for slurm_job_id, for jobs the local executor ran.
const char* const kV2ToV3 = R"sql(
ALTER TABLE jobs ADD COLUMN executor TEXT;
ALTER TABLE jobs ADD COLUMN slurm_job_id TEXT;
)sql";

// Version 3 -> 4: the indexes adding a sweep's points reads. Without them each added point
// scanned every stored point twice: the "does the sweep hold it yet" check, and the foreign-key
// check of sweep_points.job_id when the new job's row gets its id (an update of jobs.id, the
// parent key): O(points^2), 24-58 s for 5000 points added to a large sweep.
const char* const kV3ToV4 = R"sql(
CREATE INDEX IF NOT EXISTS sweep_points_by_values ON sweep_points (sweep_id, axis_values, replica);
CREATE INDEX IF NOT EXISTS sweep_points_by_job ON sweep_points (job_id);
)sql";

// Version 4 -> 5: ramps (issue 17). A chained sweep's axis and order, and its links: every
// point along a chain with the point it starts from; a waiting link keeps its spec until its
// predecessor completes (a daemon restart then submits it as well).
const char* const kV4ToV5 = R"sql(
CREATE TABLE sweep_chains (
  sweep_id TEXT PRIMARY KEY REFERENCES sweeps (id) ON DELETE CASCADE,
  axis TEXT NOT NULL,
  chain_order TEXT NOT NULL CHECK (chain_order IN ('up','down','up-down'))
);
CREATE TABLE sweep_links (
  sweep_id TEXT NOT NULL REFERENCES sweeps (id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  after_idx INTEGER,
  step INTEGER NOT NULL,
  axis_values TEXT NOT NULL,
  replica INTEGER NOT NULL,
  job_spec TEXT NOT NULL,
  target_strain REAL NOT NULL,
  job_name TEXT NOT NULL,
  priority INTEGER NOT NULL,
  state TEXT NOT NULL CHECK (state IN ('waiting','submitted','stopped')),
  reason TEXT,
  PRIMARY KEY (sweep_id, idx)
);
CREATE INDEX sweep_links_by_state ON sweep_links (state);
)sql";

// Version 5 -> 6: studies that place their own points (issue 17, item 6). A study owns one
// sweep (its points) and the ordered list of its planner's decisions; a decision is stored
// before it is carried out and gets its job id after, so a restarted daemon finishes a
// decision it had begun and never makes one twice.
const char* const kV5ToV6 = R"sql(
CREATE TABLE studies (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL CHECK (kind IN ('jamming')),
  sweep_id TEXT NOT NULL REFERENCES sweeps (id),
  request TEXT NOT NULL,
  state TEXT NOT NULL CHECK (state IN ('running','stopped','failed','cancelled')),
  stopped TEXT CHECK (stopped IN ('target','budget')),
  reason TEXT,
  created_at TEXT NOT NULL,
  updated_at TEXT NOT NULL
);
CREATE TABLE study_decisions (
  study_id TEXT NOT NULL REFERENCES studies (id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  action TEXT NOT NULL CHECK (action IN ('add_phi','extend','replica')),
  detail TEXT NOT NULL,
  job_id TEXT REFERENCES jobs (id),
  decided_at TEXT NOT NULL,
  applied_at TEXT,
  PRIMARY KEY (study_id, idx)
);
CREATE INDEX studies_by_state ON studies (state);
)sql";

struct Migration {
  int to_version;
  const char* sql;
};

// Append a migration here (and raise JobStore::kSchemaVersion) to change the schema.
const Migration kMigrations[] = {{2, kV1ToV2}, {3, kV2ToV3}, {4, kV3ToV4}, {5, kV4ToV5}, {6, kV5ToV6}};

Status set_version(sqlite3* db, int version) {
  sql::Stmt up(db, "UPDATE schema_version SET version = ?1");
  return up.bind(1, version).run();
}

}  // namespace

int latest_schema_version() {
  int v = 1;
  for (const Migration& m : kMigrations) v = m.to_version;
  return v;
}

Status create_schema_v1(sqlite3* db) {
  if (Status s = sql::exec(db, kSchemaV1); !s.ok()) return s;
  sql::Stmt q(db, "SELECT COUNT(*) FROM schema_version");
  Result<bool> row = q.step();
  if (!row.ok()) return row.status();
  if (q.int64(0) != 0) return {};
  sql::Stmt ins(db, "INSERT INTO schema_version (version) VALUES (1)");
  return ins.run();
}

Status apply_schema(sqlite3* db, const std::string& path) {
  if (Status s = create_schema_v1(db); !s.ok()) return s;
  sql::Stmt q(db, "SELECT version FROM schema_version");
  Result<bool> row = q.step();
  if (!row.ok()) return row.status();
  if (!*row) return Status::corruption(path + ": schema_version has no row");
  int version = static_cast<int>(q.int64(0));
  const int latest = latest_schema_version();
  if (version < 1 || version > latest)
    return Status::conflict(path + ": schema_version " + std::to_string(version) +
                            ", this build knows 1 to " + std::to_string(latest));
  for (const Migration& m : kMigrations) {
    if (m.to_version <= version) continue;
    if (Status s = sql::exec(db, m.sql); !s.ok())
      return Status(s.code(), path + ": migration to schema_version " +
                                  std::to_string(m.to_version) + ": " + s.message());
    if (Status s = set_version(db, m.to_version); !s.ok()) return s;
    version = m.to_version;
  }
  return {};
}

}  // namespace lfdem::store
