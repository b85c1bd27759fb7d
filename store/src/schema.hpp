// The SQLite schema of the job database and its migrations. Internal to store/. The functions
// run on a connection the caller holds inside an open transaction (JobStore::open), so an
// interrupted migration leaves the database at its old version.
#pragma once

#include <sqlite3.h>

#include <string>

#include "lfdem/store/status.hpp"
#include "sqlite_util.hpp"

namespace lfdem::store {

// The version the newest migration reaches (JobStore::kSchemaVersion must equal it).
int latest_schema_version();

// The version-1 tables and the schema_version row (when the database is empty); the first
// step of apply_schema. (tests/store keeps a frozen copy of the v1 SQL of its own, so a
// change here cannot hide a broken migration.)
Status create_schema_v1(sqlite3* db);

// Creates a fresh database at the latest version, or migrates an older one in place; refuses
// a version this build does not know (kConflict, naming `path` and both versions).
Status apply_schema(sqlite3* db, const std::string& path);

}  // namespace lfdem::store
