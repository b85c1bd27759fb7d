// Thin RAII over the SQLite C API for JobStore: statements, transactions, error mapping.
// Internal to store/. A Stmt or Tx is used by the one thread that holds its connection.
#pragma once

#include <sqlite3.h>

#include <cstdint>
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

// BEGIN IMMEDIATE on construction (waiting up to the busy timeout for the write lock);
// ROLLBACK on destruction unless commit() succeeded.
class Tx {
 public:
  explicit Tx(sqlite3* db);
  ~Tx();
  Tx(const Tx&) = delete;
  Tx& operator=(const Tx&) = delete;
  const Status& status() const { return status_; }
  Status commit();

 private:
  sqlite3* db_;
  Status status_;
  bool open_ = false;
};

}  // namespace lfdem::store::sql
