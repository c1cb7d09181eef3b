#include "group_commit.hpp"

#include "sqlite_db.hpp"

namespace shearflow {

void GroupCommit::submit(Item& item) {
  std::unique_lock lock(mutex_);
  queued_.push_back(&item);
  // Wait for a batch to carry this item, or to lead the next one: the thread ending a
  // batch wakes the first item queued meanwhile, whose thread then takes the queue.
  item.wake.wait(lock, [&] { return item.done || !batch_running_; });
  if (item.done) return;
  std::vector<Item*> batch;
  batch.swap(queued_);
  batch_running_ = true;
  lock.unlock();
  run_batch(batch);
  lock.lock();
  batch_running_ = false;
  ++stats_.batches;
  stats_.commands += batch.size();
  for (std::size_t b = 0; b < GroupCommitStats::kBounds.size(); ++b) {
    if (static_cast<double>(batch.size()) <= GroupCommitStats::kBounds[b]) ++stats_.at_most[b];
  }
  // Under the lock: a waiting thread may return (and its Item end) once it sees `done`.
  for (Item* done : batch) {
    done->done = true;
    if (done != &item) done->wake.notify_one();
  }
  if (!queued_.empty()) queued_.front()->wake.notify_one();
}

void GroupCommit::run_batch(const std::vector<Item*>& batch) {
  // Every command of the batch gets `error`: none of them is stored.
  auto fail_all = [&](std::exception_ptr error) {
    for (Item* item : batch) item->error = error;
  };
  try {
    db_.exec("BEGIN IMMEDIATE");
  } catch (...) {
    return fail_all(std::current_exception());
  }
  if (batch.size() == 1) {
    // Alone in its transaction: no savepoint (and no sub-journal of the pages it
    // changes) is needed, as a refusal rolls back the whole transaction.
    try {
      batch.front()->command();
    } catch (...) {
      batch.front()->error = std::current_exception();
      try {
        if (db_.in_transaction()) db_.exec("ROLLBACK");
      } catch (...) {
        // Already rolled back.
      }
      return;
    }
  } else {
    run_in_savepoints(batch);
    if (!db_.in_transaction()) return;  // every command got the error that ended it
  }
  try {
    db_.exec("COMMIT");
  } catch (...) {
    const std::exception_ptr error = std::current_exception();
    try {
      if (db_.in_transaction()) db_.exec("ROLLBACK");
    } catch (...) {
      // Already rolled back.
    }
    fail_all(error);
  }
}

void GroupCommit::run_in_savepoints(const std::vector<Item*>& batch) {
  auto fail_all = [&](std::exception_ptr error) {
    for (Item* item : batch) item->error = error;
  };
  for (Item* item : batch) {
    try {
      db_.exec("SAVEPOINT command");
    } catch (...) {
      if (!db_.in_transaction()) return fail_all(std::current_exception());
      item->error = std::current_exception();
      continue;
    }
    try {
      item->command();
      db_.exec("RELEASE command");
    } catch (...) {
      item->error = std::current_exception();
      if (!db_.in_transaction()) return fail_all(item->error);  // SQLite rolled it all back
      try {
        db_.exec("ROLLBACK TO command; RELEASE command");
      } catch (...) {
        try {
          db_.exec("ROLLBACK");
        } catch (...) {
          // Already rolled back.
        }
        return fail_all(item->error);
      }
    }
  }
}

GroupCommitStats GroupCommit::stats() {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace shearflow
