#include "wal_checkpointer.hpp"

#include <cstdio>
#include <exception>

namespace shearflow {

WalCheckpointer::WalCheckpointer(SqliteDatabase& writer)
    : writer_(writer), own_(writer.path()), threshold_(writer.autocheckpoint_frames()) {
  thread_ = std::thread([this] { run(); });
  writer_.on_wal_commit([this](int frames) { after_commit(frames); });
}

WalCheckpointer::~WalCheckpointer() {
  writer_.on_wal_commit(nullptr);  // SQLite's automatic checkpoint again
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

// On the writer thread, inside its COMMIT.
void WalCheckpointer::after_commit(int frames) {
  if (frames < threshold_) return;
  if (frames >= 2 * threshold_) {
    try {
      writer_.checkpoint();
    } catch (const std::exception& error) {
      std::fprintf(stderr, "shearflow-server: %s\n", error.what());
    }
    std::lock_guard lock(mutex_);
    ++inline_;
    return;
  }
  {
    std::lock_guard lock(mutex_);
    requested_ = true;
  }
  wake_.notify_one();
}

void WalCheckpointer::run() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [&] { return requested_ || stopping_; });
    if (stopping_) return;
    requested_ = false;
    lock.unlock();
    try {
      own_.checkpoint();
    } catch (const std::exception& error) {
      // A full disk, say: the next commit over the threshold asks again.
      std::fprintf(stderr, "shearflow-server: %s\n", error.what());
    }
    lock.lock();
    ++background_;
  }
}

std::int64_t WalCheckpointer::background_checkpoints() {
  std::lock_guard lock(mutex_);
  return background_;
}

std::int64_t WalCheckpointer::inline_checkpoints() {
  std::lock_guard lock(mutex_);
  return inline_;
}

}  // namespace shearflow
