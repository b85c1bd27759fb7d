#include "sqlite_util.hpp"

#include <cerrno>

namespace lfdem::store::sql {

Status error(sqlite3* db, int rc, const std::string& what) {
  std::string msg = what + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED: return Status::busy(msg);
    case SQLITE_CONSTRAINT: return Status::conflict(msg);
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB: return Status::corruption(msg);
    case SQLITE_FULL: return Status::no_space(msg);
    case SQLITE_IOERR:
      // A write refused for lack of room shows as SQLITE_IOERR_WRITE (or _FSYNC, _TRUNCATE)
      // with the OS's errno kept on the connection.
      if (db && (sqlite3_system_errno(db) == ENOSPC || sqlite3_system_errno(db) == EDQUOT))
        return Status::no_space(msg);
      return Status::io_error(msg);
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY: return Status::io_error(msg);
    default: return Status::internal(msg);
  }
}

Status exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  if (rc == SQLITE_OK) return {};
  std::string msg = err ? err : sqlite3_errstr(rc);
  sqlite3_free(err);
  return error(nullptr, rc, std::string(sql).substr(0, 40) + "...: " + msg);
}

Stmt::Stmt(sqlite3* db, const char* sql) : db_(db) {
  int rc = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  if (rc != SQLITE_OK) status_ = error(db, rc, "prepare");
}

Stmt::~Stmt() { sqlite3_finalize(stmt_); }

namespace {
// Bind failures are kept and reported by step(); the first one wins.
void keep(Status& s, sqlite3* db, int rc) {
  if (rc != SQLITE_OK && s.ok()) s = error(db, rc, "bind");
}
}  // namespace

Stmt& Stmt::bind(int i, const std::string& v) {
  if (stmt_) keep(status_, db_, sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()),
                                                  SQLITE_TRANSIENT));
  return *this;
}
Stmt& Stmt::bind(int i, std::int64_t v) {
  if (stmt_) keep(status_, db_, sqlite3_bind_int64(stmt_, i, v));
  return *this;
}
Stmt& Stmt::bind(int i, double v) {
  if (stmt_) keep(status_, db_, sqlite3_bind_double(stmt_, i, v));
  return *this;
}
Stmt& Stmt::bind(int i, const std::optional<std::string>& v) {
  return v ? bind(i, *v) : bind_null(i);
}
Stmt& Stmt::bind(int i, const std::optional<double>& v) { return v ? bind(i, *v) : bind_null(i); }
Stmt& Stmt::bind_null(int i) {
  if (stmt_) keep(status_, db_, sqlite3_bind_null(stmt_, i));
  return *this;
}

Result<bool> Stmt::step() {
  if (!status_.ok()) return status_;
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  status_ = error(db_, rc, "step");
  return status_;
}

Status Stmt::run() {
  for (;;) {
    Result<bool> r = step();
    if (!r.ok()) return r.status();
    if (!*r) return {};
  }
}

std::string Stmt::text(int col) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
           : std::string();
}
std::optional<std::string> Stmt::opt_text(int col) const {
  if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
  return text(col);
}
std::int64_t Stmt::int64(int col) const { return sqlite3_column_int64(stmt_, col); }
double Stmt::real(int col) const { return sqlite3_column_double(stmt_, col); }
std::optional<double> Stmt::opt_real(int col) const {
  if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
  return real(col);
}

bool WriteGate::enter() {
  std::unique_lock<std::mutex> lock(mu_);
  if (!held_ && waiting_.empty()) {
    held_ = true;
    return true;
  }
  auto me = waiting_.insert(waiting_.end(), false);
  const bool granted = cv_.wait_for(lock, timeout_, [&] { return *me; });
  waiting_.erase(me);
  return granted;
}

void WriteGate::leave() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (waiting_.empty()) {
      held_ = false;
      return;
    }
    // The turn passes straight to the oldest waiter (held_ stays true), so a writer that
    // leaves and enters again at once queues behind it.
    waiting_.front() = true;
  }
  cv_.notify_all();
}

Tx::Tx(sqlite3* db, WriteGate* gate) : db_(db), gate_(gate) {
  if (gate_ && !gate_->enter()) {
    gate_ = nullptr;
    status_ = Status::busy("database is locked: no turn at the write lock within " +
                           std::to_string(gate->timeout().count()) + " ms");
    return;
  }
  // The busy handler already waits busy_timeout for the lock; a few more rounds cover a
  // writer that holds it unusually long (a slow fsync) without surfacing "database is locked".
  for (int attempt = 0; attempt < 3; ++attempt) {
    status_ = exec(db_, "BEGIN IMMEDIATE");
    if (status_.code() != ErrorCode::kBusy) break;
  }
  open_ = status_.ok();
  if (!open_) leave_gate();
}

Tx::~Tx() {
  if (open_) (void)exec(db_, "ROLLBACK");
  leave_gate();
}

void Tx::leave_gate() {
  if (gate_) gate_->leave();
  gate_ = nullptr;
}

Status Tx::commit() {
  if (!open_) return status_.ok() ? Status::internal("commit without transaction") : status_;
  Status s = exec(db_, "COMMIT");
  if (s.ok()) {
    open_ = false;
    leave_gate();
  }
  return s;
}

}  // namespace lfdem::store::sql
