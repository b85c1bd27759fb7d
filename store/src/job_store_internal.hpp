// Shared by the JobStore translation units: the connection pool and row mapping. Internal.
#pragma once

#include <sqlite3.h>

#include <mutex>
#include <string>
#include <vector>

#include "lfdem/store/job_store.hpp"
#include "sqlite_util.hpp"

namespace lfdem::store {

// Hands out one connection per calling thread at a time; idle ones are kept for reuse. Owns
// the write gate every write transaction of this store takes its turn at (sql::WriteGate).
// Thread-safe (mu_ guards idle_).
class JobStore::Pool {
 public:
  Pool(std::string path, StoreOptions options)
      : path_(std::move(path)),
        options_(options),
        gate_(std::chrono::milliseconds(3 * static_cast<long>(options.busy_timeout_ms))) {}
  ~Pool();

  // Returns the connection to the pool on destruction.
  class Lease {
   public:
    Lease(Pool* pool, sqlite3* db) : pool_(pool), db_(db) {}
    Lease(Lease&& o) noexcept : pool_(o.pool_), db_(o.db_) { o.db_ = nullptr; }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() {
      if (db_) pool_->release(db_);
    }
    sqlite3* get() const { return db_; }
    sql::WriteGate* gate() const { return &pool_->gate_; }

   private:
    Pool* pool_;
    sqlite3* db_;
  };

  Result<Lease> acquire();

 private:
  void release(sqlite3* db);
  Result<sqlite3*> open_connection();

  static constexpr std::size_t kMaxIdle = 16;
  std::string path_;
  StoreOptions options_;
  std::mutex mu_;
  std::vector<sqlite3*> idle_;
  sql::WriteGate gate_;
};

// The column list every job SELECT uses, in the order row_to_job reads it.
extern const char* const kJobColumns;
Job row_to_job(const sql::Stmt& stmt);

// The job with its checkpoints, read on `db` (inside or outside a transaction).
Result<Job> load_job(sqlite3* db, const std::string& id);
Result<std::vector<CheckpointRecord>> load_checkpoints(sqlite3* db, const std::string& id);

// Inserts a queued job inside the caller's transaction; returns its id. `canonical` is the
// canonical form of nj.spec (its hash is stored). Refuses (kConflict) when the new id's
// directory under `data_dir` already exists: a job directory is never reused.
Result<std::string> insert_job(sqlite3* db, Env& env, const std::string& data_dir,
                               const NewJob& nj, const std::string& canonical,
                               const std::string& now);

// A chained sweep's chain and links (chain_store.cpp), read into `w` / inserted inside the
// caller's transaction.
Status load_chain(sqlite3* db, Sweep& w);
Status insert_chain(sqlite3* db, const std::string& sweep_id, const SweepChain& chain,
                    const std::vector<ChainLink>& links);

// Sweeps (sweep_store.cpp), inside the caller's transaction. check_cap: kConflict unless the
// sweep, holding `held` points, may take the distinct new ones of `points`. insert_points:
// points[from, to) and the jobs they need from index `next` on, skipping those the sweep holds
// (`added` gets the indices made). insert_sweep: the sweep row, its chain and its first
// kSweepPointsPerTransaction points; returns the new sweep's id.
Status check_cap(sqlite3* db, const std::string& id, std::int64_t held,
                 const std::vector<NewSweepPoint>& points);
Status insert_points(sqlite3* db, Env& env, const std::string& data_dir, const std::string& id,
                     int next, const std::vector<NewSweepPoint>& points, std::size_t from,
                     std::size_t to, const std::string& now, std::vector<int>* added,
                     int* jobs_created);
Result<std::string> insert_sweep(sqlite3* db, Env& env, const std::string& data_dir,
                                 const NewSweep& ns, const std::string& now, int* jobs_created);

// Canonical (key-sorted, compact) form of a JSON object text, or kInvalidArgument.
Result<std::string> canonical_spec(const std::string& spec);

}  // namespace lfdem::store
