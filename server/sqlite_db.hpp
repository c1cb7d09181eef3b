#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace shearflow {

class SqliteDatabase;

// Hashes SQL texts as std::string and std::string_view alike (lookups without a copy).
struct SqlHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view sql) const { return std::hash<std::string_view>{}(sql); }
};

// A prepared statement; every sqlite3 return code is checked and a failure throws
// std::runtime_error naming the SQL and SQLite's message. Compiled once per connection
// and SQL text: on destruction it is reset and kept for the next prepare of that text.
class SqliteStatement {
 public:
  SqliteStatement(SqliteDatabase& db, std::string_view sql);
  ~SqliteStatement();
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;

  // Binds 1-based parameter `index`.
  SqliteStatement& bind(int index, std::int64_t value);
  SqliteStatement& bind(int index, int value) { return bind(index, std::int64_t{value}); }
  SqliteStatement& bind(int index, std::uint64_t value);
  SqliteStatement& bind(int index, double value);
  SqliteStatement& bind(int index, std::string_view value);
  SqliteStatement& bind(int index, const char* value) {
    return bind(index, std::string_view(value));
  }
  SqliteStatement& bind(int index, const std::string& value) {
    return bind(index, std::string_view(value));
  }
  SqliteStatement& bind(int index, std::nullopt_t);
  SqliteStatement& bind_blob(int index, std::span<const std::uint8_t> bytes);
  template <typename T>
  SqliteStatement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind(index, std::nullopt);
  }
  // Binds every argument in order, starting at parameter 1.
  template <typename... Args>
  SqliteStatement& bind_all(const Args&... args) {
    int index = 0;
    (bind(++index, args), ...);
    return *this;
  }

  // Advances; true while a row is available.
  bool step();
  // Runs a statement that returns no rows.
  void run();
  void reset();

  int column_count() const;
  bool is_null(int column) const;
  std::int64_t column_int(int column) const;
  double column_double(int column) const;
  std::string column_text(int column) const;
  std::vector<std::uint8_t> column_blob(int column) const;
  std::optional<std::string> column_optional_text(int column) const;
  std::optional<double> column_optional_double(int column) const;
  // The column's value as an unambiguous text ("NULL", "i:42", "r:0.5", "t:...").
  std::string column_dump(int column) const;

 private:
  void check(int code, const char* what) const;
  SqliteDatabase& db_;
  sqlite3_stmt* statement_ = nullptr;
  // The statement's entry of its connection's cache, taken out while in use: its key
  // is the SQL text (no copy of it, no allocation, per prepare of a cached text).
  std::unordered_multimap<std::string, sqlite3_stmt*, SqlHash, std::equal_to<>>::node_type entry_;
};

// How a connection opens its database.
enum class SqliteAccess {
  ReadWrite,  // the server's single writer: creates the file, switches it to WAL
  ReadOnly,   // a reader beside it: never writes, never waits for the writer (WAL)
};

// One SQLite connection: WAL journal, foreign keys on.
class SqliteDatabase {
 public:
  explicit SqliteDatabase(const std::string& path, SqliteAccess access = SqliteAccess::ReadWrite);
  ~SqliteDatabase();
  SqliteDatabase(const SqliteDatabase&) = delete;
  SqliteDatabase& operator=(const SqliteDatabase&) = delete;

  // Runs one or more statements that return no rows.
  void exec(std::string_view sql);
  SqliteStatement prepare(std::string_view sql) { return SqliteStatement(*this, sql); }
  std::int64_t last_insert_rowid() const;
  int changes() const;
  // The first column of the first row of `sql`, as an integer (0 when no row).
  std::int64_t query_int(std::string_view sql);
  // Whether a transaction is open (SQLite rolls one back by itself after some errors,
  // e.g. a full disk).
  bool in_transaction() const;
  const std::string& path() const { return path_; }

 private:
  friend class SqliteStatement;
  sqlite3* db_ = nullptr;
  std::string path_;
  // Compiled statements not in use, by SQL text (at most kCachedStatements).
  std::unordered_multimap<std::string, sqlite3_stmt*, SqlHash, std::equal_to<>> statement_cache_;
};

// BEGIN IMMEDIATE on construction; rolls back on destruction unless committed, so a
// failure anywhere leaves nothing half-written.
class SqliteTransaction {
 public:
  explicit SqliteTransaction(SqliteDatabase& db);
  ~SqliteTransaction();
  SqliteTransaction(const SqliteTransaction&) = delete;
  SqliteTransaction& operator=(const SqliteTransaction&) = delete;
  void commit();

 private:
  SqliteDatabase& db_;
  bool done_ = false;
};

// How an online backup copies: `pages_per_step` pages a step, `pause_seconds` between
// steps, so the copy reads the source gently while the server goes on writing.
struct BackupOptions {
  int pages_per_step = 256;  // 1 MiB of 4 KiB pages
  double pause_seconds = 0.002;
};

struct BackupReport {
  std::int64_t pages = 0;  // pages in the copy
  std::int64_t steps = 0;  // sqlite3_backup_step calls
  std::int64_t bytes = 0;  // size of the copy
};

// Copies the live database at `source` (written meanwhile by a server) to the new file
// `destination` with SQLite's online backup API. The copy is the source as of the start
// of the backup: a read transaction holds that WAL snapshot across the steps, so the
// writer is never blocked and the backup never restarts. The copy is written to
// DESTINATION.partial, checked (PRAGMA quick_check), switched to a single file
// (journal_mode DELETE), synced and renamed into place. Refuses to overwrite an existing
// `destination` and to create a missing `source` (std::invalid_argument).
BackupReport backup_database(const std::string& source, const std::string& destination,
                             BackupOptions options = {});

}  // namespace shearflow
