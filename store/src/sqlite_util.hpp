// Thin RAII over the SQLite C API for JobStore: statements, transactions, error mapping.
// Internal to store/. A Stmt or Tx is used by the one thread that holds its connection.
#pragma once

#include <sqlite3.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <list>
#include <mutex>
#include <optional>
#include <string>

#include "lfdem/store/status.hpp"

namespace lfdem::store::sql {

// Maps an SQLite result code to a Status: BUSY/LOCKED -> kBusy, CONSTRAINT -> kConflict,
// CORRUPT/NOTADB -> kCorruption, IOERR/CANTOPEN/FULL -> kIoError, anything else kInternal.
Status error(sqlite3* db, int rc, const std::string& what);

Status exec(sqlite3* db, const char* sql);

class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  // Status of prepare; check before binding.
  const Status& status() const { return status_; }

  Stmt& bind(int index, const std::string& v);
  Stmt& bind(int index, std::int64_t v);
  Stmt& bind(int index, int v) { return bind(index, static_cast<std::int64_t>(v)); }
  Stmt& bind(int index, double v);
  Stmt& bind(int index, const std::optional<std::string>& v);
  Stmt& bind(int index, const std::optional<double>& v);
  Stmt& bind_null(int index);

  // true: a row is available; false: done. Errors (including bind errors) come back here.
  Result<bool> step();
  // Runs to completion, for statements without rows.
  Status run();

  std::string text(int col) const;
  std::optional<std::string> opt_text(int col) const;
  std::int64_t int64(int col) const;
  double real(int col) const;
  std::optional<double> opt_real(int col) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;
};

// First come, first served turns at one database's write lock for the connections of this
// process. SQLite's busy handler makes a waiting writer sleep and retry, so a writer that
// commits and begins again at once (a sweep's batches) keeps winning: a submit waited 22.7 s
// behind a 10 000-point insert made of 100-point transactions. A Tx takes its turn here before
// BEGIN IMMEDIATE and hands it to the oldest waiter at COMMIT or ROLLBACK.
// Thread-safe; the JobStore's connection pool owns one.
class WriteGate {
 public:
  explicit WriteGate(std::chrono::milliseconds timeout) : timeout_(timeout) {}
  // False when no turn came within the timeout (the caller reports the database busy).
  bool enter();
  void leave();
  std::chrono::milliseconds timeout() const { return timeout_; }

 private:
  const std::chrono::milliseconds timeout_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool held_ = false;
  std::list<bool> waiting_;  // oldest first; true once the turn was handed to it
};

// BEGIN IMMEDIATE on construction (waiting up to the busy timeout for the write lock, after
// its turn at `gate` when given); ROLLBACK on destruction unless commit() succeeded.
class Tx {
 public:
  explicit Tx(sqlite3* db, WriteGate* gate = nullptr);
  ~Tx();
  Tx(const Tx&) = delete;
  Tx& operator=(const Tx&) = delete;
  const Status& status() const { return status_; }
  Status commit();

 private:
  void leave_gate();

  sqlite3* db_;
  WriteGate* gate_;
  Status status_;
  bool open_ = false;
};

}  // namespace lfdem::store::sql
