#pragma once

#include <span>

#include "migrations.hpp"

namespace shearflow {

class SqliteDatabase;

// Brings a database to the newest embedded schema: applies each missing migration in
// its own transaction and records the version in PRAGMA user_version. Throws
// std::runtime_error for a database written by a newer server or for a gap in the
// migration numbers. Returns the resulting schema version.
int migrate_schema(SqliteDatabase& db, std::span<const Migration> migrations);

// The schema version recorded in the database (0 for a new file).
int schema_version(SqliteDatabase& db);

}  // namespace shearflow
