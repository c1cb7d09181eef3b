#include "sqlite_reader_pool.hpp"

#include <stdexcept>

namespace shearflow {

SqliteReaderPool::SqliteReaderPool(std::string path, std::size_t connections,
                                   std::function<void(SqliteDatabase&)> setup)
    : path_(std::move(path)), connections_(connections), setup_(std::move(setup)) {
  if (connections_ < 1) {
    throw std::invalid_argument("reader connections = " + std::to_string(connections_) +
                                " must be at least 1");
  }
}

SqliteReaderPool::Lease SqliteReaderPool::borrow() {
  std::unique_ptr<SqliteDatabase> db;
  {
    std::unique_lock lock(mutex_);
    returned_.wait(lock, [this] { return !idle_.empty() || opened_ < connections_; });
    if (!idle_.empty()) {
      db = std::move(idle_.back());
      idle_.pop_back();
    } else {
      ++opened_;
    }
  }
  if (!db) {
    try {
      db = std::make_unique<SqliteDatabase>(path_, SqliteAccess::ReadOnly);
      if (setup_) setup_(*db);
    } catch (...) {
      std::lock_guard lock(mutex_);
      --opened_;
      returned_.notify_one();
      throw;
    }
  }
  try {
    db->exec("BEGIN");
  } catch (...) {
    give_back(std::move(db));
    throw;
  }
  return Lease(*this, std::move(db));
}

void SqliteReaderPool::give_back(std::unique_ptr<SqliteDatabase> db) {
  std::lock_guard lock(mutex_);
  idle_.push_back(std::move(db));
  returned_.notify_one();
}

SqliteReaderPool::Lease::Lease(SqliteReaderPool& pool, std::unique_ptr<SqliteDatabase> db)
    : pool_(pool), db_(std::move(db)) {}

SqliteReaderPool::Lease::~Lease() {
  try {
    // Ends the read transaction (a reader wrote nothing: COMMIT only lets the snapshot go).
    if (db_->in_transaction()) db_->exec("COMMIT");
  } catch (...) {
    // A connection whose snapshot cannot be released is closed rather than lent again.
    std::lock_guard lock(pool_.mutex_);
    --pool_.opened_;
    pool_.returned_.notify_one();
    return;
  }
  pool_.give_back(std::move(db_));
}

}  // namespace shearflow
