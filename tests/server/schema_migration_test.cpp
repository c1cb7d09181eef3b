#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "migrations.hpp"
#include "schema_migrator.hpp"
#include "server_test_support.hpp"
#include "sqlite_db.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using testing::TempDatabase;

TEST(SchemaMigrator, EmbedsNumberedMigrationsInOrder) {
  const auto migrations = embedded_migrations();
  ASSERT_FALSE(migrations.empty());
  for (std::size_t i = 0; i < migrations.size(); ++i) {
    EXPECT_EQ(migrations[i].version, static_cast<int>(i) + 1);
    // Each file made it in whole enough to hold a schema statement.
    const bool changes_schema = migrations[i].sql.find("CREATE") != std::string_view::npos ||
                                migrations[i].sql.find("ALTER TABLE") != std::string_view::npos;
    EXPECT_TRUE(changes_schema) << migrations[i].name;
  }
  EXPECT_EQ(migrations[0].name, "0001_init.sql");
}

TEST(SchemaMigrator, NewDatabaseGetsTheNewestVersionAndTables) {
  TempDatabase file;
  SqliteDatabase db(file.path());
  EXPECT_EQ(schema_version(db), 0);
  const int version = migrate_schema(db, embedded_migrations());
  EXPECT_EQ(version, static_cast<int>(embedded_migrations().size()));
  EXPECT_EQ(schema_version(db), version);
  for (const char* table : {"events", "sweeps", "sweep_jobs", "jobs", "samples",
                            "latest_checkpoints", "checkpoint_blobs"}) {
    auto row = db.prepare("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = ?");
    row.bind_all(table);
    ASSERT_TRUE(row.step());
    EXPECT_EQ(row.column_int(0), 1) << table;
  }
}

TEST(SchemaMigrator, ReopeningAMigratedDatabaseChangesNothing) {
  TempDatabase file;
  {
    Store store(file.path());
    store.submit_sweep(testing::small_sweep());
  }
  Store reopened(file.path());
  EXPECT_EQ(reopened.schema_version(), static_cast<int>(embedded_migrations().size()));
  EXPECT_EQ(reopened.jobs_by_state().at("queued"), 4);
}

TEST(SchemaMigrator, RefusesADatabaseFromANewerServer) {
  TempDatabase file;
  {
    SqliteDatabase db(file.path());
    migrate_schema(db, embedded_migrations());
    db.exec("PRAGMA user_version = 999");
  }
  try {
    Store store(file.path());
    FAIL() << "a schema version 999 database was opened";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("schema version 999"), std::string::npos) << message;
    EXPECT_NE(message.find("newer"), std::string::npos) << message;
  }
}

TEST(SchemaMigrator, RefusesAGapInMigrationNumbers) {
  TempDatabase file;
  SqliteDatabase db(file.path());
  const Migration gap[] = {{1, "0001_a.sql", "CREATE TABLE a (x);"},
                           {3, "0003_c.sql", "CREATE TABLE c (x);"}};
  EXPECT_THROW(migrate_schema(db, gap), std::runtime_error);
  EXPECT_EQ(schema_version(db), 0);
}

TEST(SchemaMigrator, AFailingMigrationLeavesTheVersionBefore) {
  TempDatabase file;
  SqliteDatabase db(file.path());
  const Migration broken[] = {{1, "0001_a.sql", "CREATE TABLE a (x);"},
                              {2, "0002_b.sql", "CREATE TABLE b (x); THIS IS NOT SQL;"}};
  EXPECT_THROW(migrate_schema(db, broken), std::runtime_error);
  EXPECT_EQ(schema_version(db), 1);
  EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM sqlite_master WHERE name = 'b'"), 0);
}

}  // namespace
}  // namespace shearflow
