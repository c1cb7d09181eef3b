#include "sqlite_db.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "store_errors.hpp"

namespace shearflow {
namespace {

// A full disk is an outage the client can wait out (503), not a bug (500).
[[noreturn]] void throw_sqlite_error(int code, const std::string& message) {
  if ((code & 0xff) == SQLITE_FULL) throw StorageFullError("sqlite: disk full: " + message);
  throw std::runtime_error("sqlite: " + message);
}

// Statements kept compiled per connection: the store's SQL texts are a few dozen.
constexpr std::size_t kCachedStatements = 256;

}  // namespace

SqliteDatabase::SqliteDatabase(const std::string& path, SqliteAccess access) : path_(path) {
  const int flags = access == SqliteAccess::ReadOnly
                        ? SQLITE_OPEN_READONLY | SQLITE_OPEN_FULLMUTEX
                        : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX;
  const int code = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (code != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(code);
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error("sqlite: cannot open database '" + path + "': " + message);
  }
  sqlite3_extended_result_codes(db_, 1);
  if (sqlite3_busy_timeout(db_, 5000) != SQLITE_OK) {
    throw std::runtime_error("sqlite: cannot set busy timeout on '" + path + "'");
  }
  if (access == SqliteAccess::ReadOnly) {
    // The writer switched the file to WAL (a persistent mode); a reader only checks it.
    auto mode = prepare("PRAGMA journal_mode");
    if (!mode.step() || mode.column_text(0) != "wal") {
      throw std::runtime_error("sqlite: '" + path + "' is not in WAL journal mode");
    }
    exec("PRAGMA query_only=ON;");
    return;
  }
  // A new file gets 16 KiB pages (set before WAL, which fixes the page size): the
  // aggregate and sample rows (2-3 kB each) then share pages instead of taking a 4 KiB
  // page (and overflow pages) each, while a batch that touches a few rows of many
  // pages writes 16 KiB frames rather than 64 KiB ones (docs/RELIABILITY.md, "500
  // workers: the allocator, the page size and the sample reader"). An existing file
  // keeps its page size.
  exec("PRAGMA page_size = 16384");
  auto mode = prepare("PRAGMA journal_mode=WAL");
  if (!mode.step() || mode.column_text(0) != "wal") {
    throw std::runtime_error("sqlite: cannot switch '" + path + "' to WAL journal mode");
  }
  exec("PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;");
  // Checkpoint the WAL once it holds about 4 MiB, whatever the page size (SQLite's
  // default of 1000 pages is 4 MiB of 4 KiB pages but 64 MiB of 64 KiB ones): the WAL of
  // a full disk must not need more room than it did.
  const std::int64_t page_size = query_int("PRAGMA page_size");
  exec("PRAGMA wal_autocheckpoint = " +
       std::to_string(std::max<std::int64_t>(1, (std::int64_t{4} << 20) / page_size)));
}

SqliteDatabase::~SqliteDatabase() {
  for (auto& [sql, statement] : statement_cache_) sqlite3_finalize(statement);
  sqlite3_close_v2(db_);
}

void SqliteDatabase::exec(std::string_view sql) {
  char* error = nullptr;
  const std::string text(sql);
  const int code = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error);
  if (code != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errstr(code);
    sqlite3_free(error);
    throw_sqlite_error(code, message + " (in: " + text.substr(0, 120) + ")");
  }
}

std::int64_t SqliteDatabase::last_insert_rowid() const {
  return sqlite3_last_insert_rowid(db_);
}

bool SqliteDatabase::in_transaction() const {
  return sqlite3_get_autocommit(db_) == 0;
}

int SqliteDatabase::changes() const {
  return sqlite3_changes(db_);
}

std::int64_t SqliteDatabase::query_int(std::string_view sql) {
  auto statement = prepare(sql);
  return statement.step() ? statement.column_int(0) : 0;
}

SqliteStatement::SqliteStatement(SqliteDatabase& db, std::string_view sql) : db_(db) {
  auto cached = db_.statement_cache_.find(sql);
  if (cached == db_.statement_cache_.end()) {
    cached = db_.statement_cache_.emplace(std::string(sql), nullptr);
  }
  entry_ = db_.statement_cache_.extract(cached);
  statement_ = entry_.mapped();
  if (statement_) return;
  check(sqlite3_prepare_v2(db_.db_, sql.data(), static_cast<int>(sql.size()), &statement_, nullptr),
        "prepare");
  entry_.mapped() = statement_;
}

SqliteStatement::~SqliteStatement() {
  if (!statement_) return;
  // A failed step reports its error again here; the statement is reset all the same.
  sqlite3_reset(statement_);
  sqlite3_clear_bindings(statement_);
  if (db_.statement_cache_.size() >= kCachedStatements) {
    sqlite3_finalize(statement_);
    return;
  }
  db_.statement_cache_.insert(std::move(entry_));
}

void SqliteStatement::check(int code, const char* what) const {
  if (code == SQLITE_OK || code == SQLITE_ROW || code == SQLITE_DONE) return;
  throw_sqlite_error(code, std::string(what) + " failed: " + sqlite3_errmsg(db_.db_) +
                               " (in: " + entry_.key().substr(0, 120) + ")");
}

SqliteStatement& SqliteStatement::bind(int index, std::int64_t value) {
  check(sqlite3_bind_int64(statement_, index, value), "bind");
  return *this;
}

SqliteStatement& SqliteStatement::bind(int index, std::uint64_t value) {
  if (value > static_cast<std::uint64_t>(INT64_MAX)) {
    throw std::invalid_argument("value " + std::to_string(value) +
                                " exceeds the 64-bit signed range");
  }
  return bind(index, static_cast<std::int64_t>(value));
}

SqliteStatement& SqliteStatement::bind(int index, double value) {
  check(sqlite3_bind_double(statement_, index, value), "bind");
  return *this;
}

SqliteStatement& SqliteStatement::bind(int index, std::string_view value) {
  check(sqlite3_bind_text64(statement_, index, value.data(), value.size(), SQLITE_TRANSIENT,
                            SQLITE_UTF8),
        "bind");
  return *this;
}

SqliteStatement& SqliteStatement::bind(int index, std::nullopt_t) {
  check(sqlite3_bind_null(statement_, index), "bind");
  return *this;
}

SqliteStatement& SqliteStatement::bind_blob(int index, std::span<const std::uint8_t> bytes) {
  static const std::uint8_t empty = 0;
  check(sqlite3_bind_blob64(statement_, index, bytes.empty() ? &empty : bytes.data(), bytes.size(),
                            SQLITE_TRANSIENT),
        "bind");
  return *this;
}

bool SqliteStatement::step() {
  const int code = sqlite3_step(statement_);
  check(code, "step");
  return code == SQLITE_ROW;
}

void SqliteStatement::run() {
  while (step()) {
  }
}

void SqliteStatement::reset() {
  check(sqlite3_reset(statement_), "reset");
  check(sqlite3_clear_bindings(statement_), "clear bindings");
}

int SqliteStatement::column_count() const {
  return sqlite3_column_count(statement_);
}

bool SqliteStatement::is_null(int column) const {
  return sqlite3_column_type(statement_, column) == SQLITE_NULL;
}

std::int64_t SqliteStatement::column_int(int column) const {
  return sqlite3_column_int64(statement_, column);
}

double SqliteStatement::column_double(int column) const {
  return sqlite3_column_double(statement_, column);
}

std::string SqliteStatement::column_text(int column) const {
  const auto* text = sqlite3_column_text(statement_, column);
  const int size = sqlite3_column_bytes(statement_, column);
  return text ? std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(size))
              : std::string();
}

std::vector<std::uint8_t> SqliteStatement::column_blob(int column) const {
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(statement_, column));
  const int size = sqlite3_column_bytes(statement_, column);
  return data ? std::vector<std::uint8_t>(data, data + size) : std::vector<std::uint8_t>();
}

std::optional<std::string> SqliteStatement::column_optional_text(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_text(column);
}

std::optional<double> SqliteStatement::column_optional_double(int column) const {
  if (is_null(column)) return std::nullopt;
  return column_double(column);
}

std::string SqliteStatement::column_dump(int column) const {
  switch (sqlite3_column_type(statement_, column)) {
    case SQLITE_NULL:
      return "NULL";
    case SQLITE_INTEGER:
      return "i:" + std::to_string(column_int(column));
    case SQLITE_FLOAT: {
      char buffer[40];
      std::snprintf(buffer, sizeof buffer, "r:%.17g", column_double(column));
      return buffer;
    }
    case SQLITE_BLOB: {
      const auto bytes = column_blob(column);
      std::string hex = "b:";
      static const char* digits = "0123456789abcdef";
      for (auto byte : bytes) {
        hex += digits[byte >> 4];
        hex += digits[byte & 15];
      }
      return hex;
    }
    default:
      return "t:" + column_text(column);
  }
}

SqliteTransaction::SqliteTransaction(SqliteDatabase& db) : db_(db) {
  db_.exec("BEGIN IMMEDIATE");
}

SqliteTransaction::~SqliteTransaction() {
  if (!done_) {
    try {
      db_.exec("ROLLBACK");
    } catch (...) {
      // The connection already rolled back (e.g. after SQLITE_FULL); nothing to undo.
    }
  }
}

void SqliteTransaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

namespace {

// A raw connection for the backup, closed on every path out.
struct BackupConnection {
  BackupConnection(const std::string& path, int flags, const char* role) {
    const int code = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
    if (code != SQLITE_OK) {
      const std::string message = db ? sqlite3_errmsg(db) : sqlite3_errstr(code);
      sqlite3_close(db);
      throw std::runtime_error(std::string("backup: cannot open the ") + role + " '" + path +
                               "': " + message);
    }
    sqlite3_extended_result_codes(db, 1);
    if (sqlite3_busy_timeout(db, 5000) != SQLITE_OK) {
      throw std::runtime_error("backup: cannot set busy timeout on '" + path + "'");
    }
  }
  ~BackupConnection() { sqlite3_close_v2(db); }
  BackupConnection(const BackupConnection&) = delete;
  BackupConnection& operator=(const BackupConnection&) = delete;

  void exec(const std::string& sql) {
    char* error = nullptr;
    const int code = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
    if (code != SQLITE_OK) {
      const std::string message = error ? error : sqlite3_errstr(code);
      sqlite3_free(error);
      throw_sqlite_error(code, "backup: " + message + " (in: " + sql + ")");
    }
  }
  std::string text(const std::string& sql) {
    sqlite3_stmt* statement = nullptr;
    int code = sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr);
    std::string value;
    if (code == SQLITE_OK) {
      code = sqlite3_step(statement);
      if (code == SQLITE_ROW) {
        const auto* row = sqlite3_column_text(statement, 0);
        value = row ? reinterpret_cast<const char*>(row) : "";
        code = SQLITE_OK;
      }
    }
    sqlite3_finalize(statement);
    if (code != SQLITE_OK && code != SQLITE_DONE) {
      throw_sqlite_error(code, "backup: " + std::string(sqlite3_errmsg(db)) + " (in: " + sql + ")");
    }
    return value;
  }

  sqlite3* db = nullptr;
};

// Makes the rename of `path` durable: fsync of the folder that holds it.
void sync_parent_folder(const std::filesystem::path& path) {
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) throw std::runtime_error("backup: cannot open folder '" + folder.string() + "'");
  const int synced = ::fsync(fd);
  ::close(fd);
  if (synced != 0) throw std::runtime_error("backup: cannot sync folder '" + folder.string() + "'");
}

}  // namespace

BackupReport backup_database(const std::string& source, const std::string& destination,
                             BackupOptions options) {
  namespace fs = std::filesystem;
  if (options.pages_per_step < 1) {
    throw std::invalid_argument("backup: pages per step = " +
                                std::to_string(options.pages_per_step) + " must be at least 1");
  }
  if (!fs::exists(source)) {
    throw std::invalid_argument("backup: --db '" + source + "' does not exist");
  }
  if (fs::exists(destination)) {
    throw std::invalid_argument("backup: --out '" + destination +
                                "' exists already; refusing to overwrite it");
  }
  if (fs::weakly_canonical(source) == fs::weakly_canonical(destination)) {
    throw std::invalid_argument("backup: --out '" + destination + "' is the database itself");
  }
  const std::string partial = destination + ".partial";
  for (const char* suffix : {"", "-journal", "-wal", "-shm"}) fs::remove(partial + suffix);

  BackupReport report;
  {
    BackupConnection from(source, SQLITE_OPEN_READWRITE, "database");
    // Pin one snapshot for the whole copy: in WAL mode a reader never blocks the writer,
    // and with its read transaction open every step copies from the same snapshot (the
    // backup restarts only when it sees the source change between its own transactions).
    from.exec("BEGIN");
    from.text("SELECT COUNT(*) FROM sqlite_master");
    BackupConnection to(partial, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, "copy");
    sqlite3_backup* backup = sqlite3_backup_init(to.db, "main", from.db, "main");
    if (!backup) {
      throw_sqlite_error(sqlite3_errcode(to.db),
                         "backup: cannot start: " + std::string(sqlite3_errmsg(to.db)));
    }
    int code = SQLITE_OK;
    while (true) {
      code = sqlite3_backup_step(backup, options.pages_per_step);
      ++report.steps;
      if (code == SQLITE_DONE) break;
      if (code != SQLITE_OK && code != SQLITE_BUSY && code != SQLITE_LOCKED) break;
      std::this_thread::sleep_for(std::chrono::duration<double>(options.pause_seconds));
    }
    report.pages = sqlite3_backup_pagecount(backup);
    sqlite3_backup_finish(backup);
    if (code != SQLITE_DONE) {
      throw_sqlite_error(code, "backup: step failed: " + std::string(sqlite3_errstr(code)));
    }
    from.exec("COMMIT");
    const std::string check = to.text("PRAGMA quick_check");
    if (check != "ok") throw std::runtime_error("backup: the copy fails quick_check: " + check);
    // One self-contained file (no -wal beside it); the server opening it switches to WAL.
    if (to.text("PRAGMA journal_mode=DELETE") != "delete") {
      throw std::runtime_error("backup: cannot switch the copy '" + partial + "' to one file");
    }
  }
  const int fd = ::open(partial.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("backup: cannot sync the copy '" + partial + "'");
  }
  ::close(fd);
  fs::rename(partial, destination);
  sync_parent_folder(destination);
  report.bytes = static_cast<std::int64_t>(fs::file_size(destination));
  return report;
}

}  // namespace shearflow
