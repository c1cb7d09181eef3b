#include "group_commit.hpp"

#include <pthread.h>
#include <signal.h>

#include <stdexcept>

#include "sqlite_db.hpp"

namespace shearflow {
namespace {

// The item whose command runs on this thread (the writer of a batch), for on_outcome.
thread_local void* current_item = nullptr;

}  // namespace

void GroupCommit::on_outcome(std::function<void()> committed, std::function<void()> rolled_back) {
  auto* item = static_cast<Item*>(current_item);
  if (!item) throw std::logic_error("GroupCommit::on_outcome outside a command");
  if (committed) item->on_commit.push_back(std::move(committed));
  if (rolled_back) item->on_rollback.push_back(std::move(rolled_back));
}

void GroupCommit::run_command(Item& item) {
  current_item = &item;
  try {
    item.command();
  } catch (...) {
    current_item = nullptr;
    throw;
  }
  current_item = nullptr;
}

void GroupCommit::settle(const std::vector<Item*>& batch) {
  for (Item* item : batch) {
    if (!item->error) {
      for (auto& hook : item->on_commit) hook();
    }
    item->on_commit.clear();
    item->on_rollback.clear();
  }
}

GroupCommit::GroupCommit(SqliteDatabase& db) : db_(db) {
  writer_ = std::thread([this] {
    sigset_t all;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, nullptr);
    write_batches();
  });
}

GroupCommit::~GroupCommit() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  queued_or_stopping_.notify_one();
  writer_.join();
}

void GroupCommit::submit(Item& item) {
  std::unique_lock lock(mutex_);
  if (stopping_) throw std::logic_error("GroupCommit::run after the writer stopped");
  queued_.push_back(&item);
  if (queued_.size() == 1) queued_or_stopping_.notify_one();
  item.wake.wait(lock, [&] { return item.done; });
}

void GroupCommit::write_batches() {
  std::unique_lock lock(mutex_);
  while (true) {
    queued_or_stopping_.wait(lock, [this] { return stopping_ || !queued_.empty(); });
    if (queued_.empty()) return;  // stopping, nothing left
    std::vector<Item*> batch;
    batch.swap(queued_);
    lock.unlock();
    run_batch(batch);
    settle(batch);
    lock.lock();
    ++stats_.batches;
    stats_.commands += batch.size();
    for (std::size_t b = 0; b < GroupCommitStats::kBounds.size(); ++b) {
      if (static_cast<double>(batch.size()) <= GroupCommitStats::kBounds[b]) ++stats_.at_most[b];
    }
    // Under the lock: a waiting thread may return (and its Item end) once it sees `done`.
    for (Item* done : batch) {
      done->done = true;
      done->wake.notify_one();
    }
  }
}

void GroupCommit::run_batch(const std::vector<Item*>& batch) {
  // Every command still to be stored gets `error`: none of them is stored.
  auto fail_all = [](const std::vector<Item*>& items, std::exception_ptr error) {
    for (Item* item : items) item->error = error;
  };
  auto rollback = [this] {
    try {
      if (db_.in_transaction()) db_.exec("ROLLBACK");
    } catch (...) {
      // Already rolled back.
    }
  };
  // Without savepoints (each would copy every page its command touches into a
  // sub-journal, 64 KiB a page): a command that throws rolls the whole transaction
  // back, and the others run again in a new one, without it. Refusals are rare, so
  // a batch almost always runs once.
  std::vector<Item*> pending = batch;
  while (!pending.empty()) {
    try {
      db_.exec("BEGIN IMMEDIATE");
    } catch (...) {
      return fail_all(pending, std::current_exception());
    }
    std::size_t ran = 0;
    std::exception_ptr refused;
    for (; ran < pending.size(); ++ran) {
      try {
        run_command(*pending[ran]);
      } catch (...) {
        refused = std::current_exception();
        break;
      }
    }
    if (!refused) {
      try {
        db_.exec("COMMIT");
        return;
      } catch (...) {
        const std::exception_ptr error = std::current_exception();
        rollback();
        undo(pending);
        return fail_all(pending, error);
      }
    }
    const bool sqlite_ended_it = !db_.in_transaction();  // e.g. a full disk
    rollback();
    // Undone, the latest change first: the command that threw, then those before it.
    undo(std::vector<Item*>(pending.begin(),
                            pending.begin() + static_cast<std::ptrdiff_t>(ran) + 1));
    if (sqlite_ended_it) return fail_all(pending, refused);
    pending[ran]->error = refused;
    pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(ran));
  }
}

void GroupCommit::undo(const std::vector<Item*>& items) {
  for (auto item = items.rbegin(); item != items.rend(); ++item) {
    for (auto hook = (*item)->on_rollback.rbegin(); hook != (*item)->on_rollback.rend(); ++hook)
      (*hook)();
    (*item)->on_commit.clear();
    (*item)->on_rollback.clear();
  }
}

GroupCommitStats GroupCommit::stats() {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace shearflow
