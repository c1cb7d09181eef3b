#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "sqlite_db.hpp"

namespace shearflow {

// Keeps the writer's WAL short off the answers' path. SQLite's automatic checkpoint
// runs inside the COMMIT that crosses its threshold (copying and syncing some 4 MiB
// while every request of the batch waits); instead, once the WAL holds that much, a
// thread of its own copies it back through its own connection (a passive checkpoint,
// which neither waits for nor blocks the writer). Should the WAL still reach twice the
// threshold (the writer outran the passes), the writer checkpoints inline, as before,
// so the WAL needs no more room than twice what it did. Stops on destruction.
class WalCheckpointer {
 public:
  explicit WalCheckpointer(SqliteDatabase& writer);
  ~WalCheckpointer();
  WalCheckpointer(const WalCheckpointer&) = delete;
  WalCheckpointer& operator=(const WalCheckpointer&) = delete;

  // Passive checkpoints run so far by the thread and inline by the writer (/metrics).
  std::int64_t background_checkpoints();
  std::int64_t inline_checkpoints();

 private:
  void after_commit(int frames);
  void run();

  SqliteDatabase& writer_;
  SqliteDatabase own_;  // the thread's connection
  const int threshold_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool requested_ = false;
  bool stopping_ = false;
  std::int64_t background_ = 0;
  std::int64_t inline_ = 0;
  std::thread thread_;
};

}  // namespace shearflow
