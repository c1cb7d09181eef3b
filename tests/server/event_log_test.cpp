#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "server_test_support.hpp"
#include "sqlite_db.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using testing::TempDatabase;

class EventLog : public ::testing::Test {
 protected:
  void SetUp() override {
    Store store(file.path());
    store.submit_sweep(testing::small_sweep());
  }
  TempDatabase file;
};

TEST_F(EventLog, RecordsASweepAndItsJobs) {
  SqliteDatabase db(file.path());
  EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM events WHERE type = 'sweep_submitted'"), 1);
  EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM events WHERE type = 'job_created'"), 4);
}

TEST_F(EventLog, RefusesUpdate) {
  SqliteDatabase db(file.path());
  try {
    db.exec("UPDATE events SET type = 'forged' WHERE seq = 1");
    FAIL() << "UPDATE on events succeeded";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("append-only"), std::string::npos) << error.what();
  }
  EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM events WHERE type = 'forged'"), 0);
}

TEST_F(EventLog, RefusesDelete) {
  SqliteDatabase db(file.path());
  const auto before = db.query_int("SELECT COUNT(*) FROM events");
  EXPECT_THROW(db.exec("DELETE FROM events"), std::runtime_error);
  EXPECT_THROW(db.exec("DELETE FROM events WHERE seq = 1"), std::runtime_error);
  EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM events"), before);
}

TEST_F(EventLog, RefusesPayloadsThatAreNotJson) {
  SqliteDatabase db(file.path());
  EXPECT_THROW(db.exec("INSERT INTO events (time, type, payload) VALUES (1, 'x', 'not json')"),
               std::runtime_error);
}

TEST(SqliteTransaction, RollsBackWhenNotCommitted) {
  TempDatabase file;
  SqliteDatabase db(file.path());
  db.exec("CREATE TABLE t (x INTEGER)");
  {
    SqliteTransaction transaction(db);
    db.exec("INSERT INTO t VALUES (1)");
  }
  EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM t"), 0);
}

TEST(SqliteDatabase, UsesTheWriteAheadLog) {
  TempDatabase file;
  SqliteDatabase db(file.path());
  auto mode = db.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(mode.step());
  EXPECT_EQ(mode.column_text(0), "wal");
}

}  // namespace
}  // namespace shearflow
