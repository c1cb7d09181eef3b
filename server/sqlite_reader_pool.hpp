#pragma once

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sqlite_db.hpp"

namespace shearflow {

// A few read-only connections to one WAL database, lent one at a time. A lent
// connection holds one read transaction, so everything read through it comes from one
// committed snapshot; in WAL mode it never waits for the writer, nor the writer for it
// (SQLite's docs, "Write-Ahead Logging": readers do not block writers and vice versa).
class SqliteReaderPool {
 public:
  // Opens up to `connections` connections to `path` as they are first needed; `setup`
  // runs once on each (pragmas).
  SqliteReaderPool(std::string path, std::size_t connections,
                   std::function<void(SqliteDatabase&)> setup = {});
  SqliteReaderPool(const SqliteReaderPool&) = delete;
  SqliteReaderPool& operator=(const SqliteReaderPool&) = delete;

  // One connection inside its read transaction, given back on destruction.
  class Lease {
   public:
    Lease(SqliteReaderPool& pool, std::unique_ptr<SqliteDatabase> db);
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    SqliteDatabase& db() { return *db_; }

   private:
    SqliteReaderPool& pool_;
    std::unique_ptr<SqliteDatabase> db_;
  };

  // Waits for a free connection (opening one while fewer than `connections` exist).
  Lease borrow();

 private:
  void give_back(std::unique_ptr<SqliteDatabase> db);

  std::string path_;
  std::size_t connections_;
  std::function<void(SqliteDatabase&)> setup_;
  std::mutex mutex_;
  std::condition_variable returned_;
  std::vector<std::unique_ptr<SqliteDatabase>> idle_;
  std::size_t opened_ = 0;
};

}  // namespace shearflow
