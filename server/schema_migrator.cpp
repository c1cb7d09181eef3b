#include "schema_migrator.hpp"

#include <stdexcept>
#include <string>

#include "sqlite_db.hpp"

namespace shearflow {

int schema_version(SqliteDatabase& db) {
  return static_cast<int>(db.query_int("PRAGMA user_version"));
}

int migrate_schema(SqliteDatabase& db, std::span<const Migration> migrations) {
  for (std::size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      throw std::runtime_error("schema: migration " + std::string(migrations[i].name) +
                               " is out of sequence: expected version " + std::to_string(i + 1));
    }
  }
  const int newest = static_cast<int>(migrations.size());
  const int current = schema_version(db);
  if (current > newest) {
    throw std::runtime_error("database '" + db.path() + "' has schema version " +
                             std::to_string(current) + ", newer than this server's " +
                             std::to_string(newest) +
                             "; it was written by a newer shearflow-server: run that version "
                             "(refusing to open it rather than risk corrupting it)");
  }
  for (int version = current + 1; version <= newest; ++version) {
    const Migration& migration = migrations[static_cast<std::size_t>(version - 1)];
    SqliteTransaction transaction(db);
    try {
      db.exec(migration.sql);
    } catch (const std::exception& error) {
      throw std::runtime_error("schema: migration " + std::string(migration.name) +
                               " failed: " + error.what());
    }
    db.exec("PRAGMA user_version = " + std::to_string(version));
    transaction.commit();
  }
  return newest;
}

}  // namespace shearflow
