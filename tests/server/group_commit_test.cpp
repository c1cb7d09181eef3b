#include "group_commit.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "server_test_support.hpp"
#include "sqlite_db.hpp"
#include "sqlite_reader_pool.hpp"

namespace shearflow {
namespace {

class GroupCommitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db = std::make_unique<SqliteDatabase>(file.path());
    db->exec("CREATE TABLE rows (id INTEGER PRIMARY KEY, value INTEGER NOT NULL)");
  }
  std::int64_t count(const std::string& where = "1") {
    SqliteDatabase reader(file.path(), SqliteAccess::ReadOnly);
    return reader.query_int("SELECT COUNT(*) FROM rows WHERE " + where);
  }

  testing::TempDatabase file;
  std::unique_ptr<SqliteDatabase> db;
};

TEST_F(GroupCommitTest, StoresEveryCommandOfConcurrentThreadsOnce) {
  GroupCommit writes(*db);
  constexpr int kThreads = 16, kCommands = 50;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int c = 0; c < kCommands; ++c) {
        const std::int64_t id = writes.run([&] {
          db->prepare("INSERT INTO rows (value) VALUES (?)").bind_all(t * 1000 + c).run();
          return db->last_insert_rowid();
        });
        EXPECT_GT(id, 0);
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(count(), kThreads * kCommands);
  const GroupCommitStats stats = writes.stats();
  EXPECT_EQ(stats.commands, static_cast<std::uint64_t>(kThreads * kCommands));
  EXPECT_LE(stats.batches, stats.commands);
  EXPECT_EQ(stats.at_most.back(), stats.batches);  // no batch above 256 commands
}

TEST_F(GroupCommitTest, ACommandThatThrowsUndoesOnlyItsOwnWrites) {
  GroupCommit writes(*db);
  constexpr int kThreads = 8, kCommands = 40;
  std::atomic<int> refused{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int c = 0; c < kCommands; ++c) {
        const bool odd = c % 2 == 1;
        try {
          writes.run([&] {
            db->prepare("INSERT INTO rows (value) VALUES (?)").bind_all(odd ? -1 : t).run();
            if (odd) throw std::invalid_argument("odd command refused after its write");
          });
        } catch (const std::invalid_argument&) {
          ++refused;
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(refused.load(), kThreads * kCommands / 2);
  EXPECT_EQ(count("value = -1"), 0);
  EXPECT_EQ(count(), kThreads * kCommands / 2);
}

TEST_F(GroupCommitTest, EndsEveryCommandWithItsCommitHookOrItsRollbackHook) {
  // A command may run again when another of its batch throws: its rollback hook runs for
  // each undone run, and what ran last tells whether its writes were kept.
  GroupCommit writes(*db);
  constexpr int kThreads = 8, kCommands = 40;
  std::atomic<int> committed{0}, ended_right{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int c = 0; c < kCommands; ++c) {
        const bool odd = c % 2 == 1;
        enum class Last { None, Committed, RolledBack } last = Last::None;
        try {
          writes.run([&] {
            db->prepare("INSERT INTO rows (value) VALUES (?)").bind_all(odd ? -1 : t).run();
            GroupCommit::on_outcome(
                [&] {
                  last = Last::Committed;
                  ++committed;
                },
                [&] { last = Last::RolledBack; });
            if (odd) throw std::invalid_argument("odd command refused after its hooks");
          });
        } catch (const std::invalid_argument&) {
        }
        if (last == (odd ? Last::RolledBack : Last::Committed)) ++ended_right;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(committed.load(), kThreads * kCommands / 2);  // once each
  EXPECT_EQ(ended_right.load(), kThreads * kCommands);
  EXPECT_EQ(count("value = -1"), 0);
  EXPECT_EQ(count(), kThreads * kCommands / 2);
}

TEST_F(GroupCommitTest, OnOutcomeOutsideACommandIsALogicError) {
  EXPECT_THROW(GroupCommit::on_outcome([] {}, [] {}), std::logic_error);
}

TEST_F(GroupCommitTest, ReturnsOnlyOnceTheCommandIsVisibleToReaders) {
  GroupCommit writes(*db);
  SqliteReaderPool readers(file.path(), 1);
  for (int value = 1; value <= 20; ++value) {
    writes.run([&] { db->prepare("INSERT INTO rows (value) VALUES (?)").bind_all(value).run(); });
    auto reader = readers.borrow();
    EXPECT_EQ(reader.db().query_int("SELECT MAX(value) FROM rows"), value);
  }
}

TEST(SqliteReaderPool, ReadsTheLastCommitWhileAWriteIsOpen) {
  testing::TempDatabase file;
  SqliteDatabase writer(file.path());
  writer.exec("CREATE TABLE rows (value INTEGER); INSERT INTO rows VALUES (1)");
  SqliteReaderPool readers(file.path(), 2);
  writer.exec("BEGIN IMMEDIATE; INSERT INTO rows VALUES (2)");
  {
    // The writer holds its transaction open: the reader neither waits nor sees it.
    auto reader = readers.borrow();
    EXPECT_EQ(reader.db().query_int("SELECT COUNT(*) FROM rows"), 1);
  }
  writer.exec("COMMIT");
  auto reader = readers.borrow();
  EXPECT_EQ(reader.db().query_int("SELECT COUNT(*) FROM rows"), 2);
}

TEST(SqliteReaderPool, KeepsOneSnapshotForTheWholeLease) {
  testing::TempDatabase file;
  SqliteDatabase writer(file.path());
  writer.exec("CREATE TABLE rows (value INTEGER); INSERT INTO rows VALUES (1)");
  SqliteReaderPool readers(file.path(), 1);
  auto reader = readers.borrow();
  EXPECT_EQ(reader.db().query_int("SELECT COUNT(*) FROM rows"), 1);
  writer.exec("INSERT INTO rows VALUES (2)");  // committed meanwhile
  EXPECT_EQ(reader.db().query_int("SELECT COUNT(*) FROM rows"), 1);
}

TEST(SqliteReaderPool, RefusesWrites) {
  testing::TempDatabase file;
  SqliteDatabase writer(file.path());
  writer.exec("CREATE TABLE rows (value INTEGER)");
  SqliteReaderPool readers(file.path(), 1);
  auto reader = readers.borrow();
  EXPECT_THROW(reader.db().exec("INSERT INTO rows VALUES (1)"), std::runtime_error);
}

}  // namespace
}  // namespace shearflow
