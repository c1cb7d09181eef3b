#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <type_traits>
#include <vector>

namespace shearflow {

class SqliteDatabase;

// Group commits so far, for /metrics: how many commands each transaction carried.
struct GroupCommitStats {
  // Upper bounds of the batch-size histogram's buckets (the last one is +Inf).
  static constexpr std::array<double, 9> kBounds = {1, 2, 4, 8, 16, 32, 64, 128, 256};
  std::array<std::uint64_t, kBounds.size()> at_most{};  // batches of size <= each bound
  std::uint64_t batches = 0;
  std::uint64_t commands = 0;
};

// Runs the commands of concurrent threads on the single writer connection, gathered into
// one transaction (one commit, one WAL write) per batch: a writer thread of its own takes
// every command queued so far and runs them one after the other, while the commands
// arriving meanwhile queue for the next batch. The writer is the service's one serial
// stage, so it is a thread that nothing else runs on, rather than whichever caller came
// first (which then also parsed requests and answered its own). A command that throws
// rolls the transaction back and the batch's other commands run again without it, in
// a new transaction (so a command may run more than once, and only its last run
// counts: it must not consume what it captures). Each caller returns (or throws) only
// after the batch's COMMIT, so nothing is acknowledged before it is committed. When
// SQLite itself rolls the transaction back (a full disk), or the COMMIT fails, every
// command still in the batch gets that error, as none of them is stored.
class GroupCommit {
 public:
  // Starts the writer thread (with every signal blocked, so that signals go to the
  // threads that wait for them).
  explicit GroupCommit(SqliteDatabase& db);
  // Runs what is queued, then stops the writer.
  ~GroupCommit();
  GroupCommit(const GroupCommit&) = delete;
  GroupCommit& operator=(const GroupCommit&) = delete;

  // Runs `command` (which writes through the writer connection and must not start a
  // transaction) in the next batch and returns its result once the batch is committed.
  template <typename Command>
  auto run(Command&& command) -> std::invoke_result_t<Command&> {
    using Result = std::invoke_result_t<Command&>;
    if constexpr (std::is_void_v<Result>) {
      Item item([&] { command(); });
      submit(item);
      if (item.error) std::rethrow_exception(item.error);
    } else {
      std::optional<Result> result;
      Item item([&] { result.emplace(command()); });
      submit(item);
      if (item.error) std::rethrow_exception(item.error);
      return std::move(*result);
    }
  }

  GroupCommitStats stats();

  // Inside a command: `committed` runs on the writer thread once the command's writes
  // are committed, before any later batch starts and before its caller returns;
  // `rolled_back` runs each time they are undone (the command threw, or another did
  // and it runs again, or the batch failed), before anything runs after. For state kept
  // beside the database (in memory) that must follow it.
  static void on_outcome(std::function<void()> committed, std::function<void()> rolled_back);

 private:
  struct Item {
    explicit Item(std::function<void()> command_in) : command(std::move(command_in)) {}
    std::function<void()> command;
    std::exception_ptr error;
    std::vector<std::function<void()>> on_commit;    // see on_outcome
    std::vector<std::function<void()>> on_rollback;  // see on_outcome
    bool done = false;
    // Notified (under mutex_) when the item's batch is committed: each waiting thread
    // wakes once for its answer, not at every batch's end.
    std::condition_variable wake;
  };
  // Queues `item` and waits until its batch has ended.
  void submit(Item& item);
  // The writer thread: runs one batch after another until stopped with nothing queued.
  void write_batches();
  void run_batch(const std::vector<Item*>& batch);
  // Runs the on_rollback hooks of `items`, the last item's first, and drops all hooks.
  static void undo(const std::vector<Item*>& items);
  // Runs `item`'s command with on_outcome recording into it.
  static void run_command(Item& item);
  // Runs the on_commit hooks of the items stored (those without an error).
  static void settle(const std::vector<Item*>& batch);

  SqliteDatabase& db_;
  std::mutex mutex_;
  std::condition_variable queued_or_stopping_;
  std::vector<Item*> queued_;
  bool stopping_ = false;
  GroupCommitStats stats_;
  std::thread writer_;  // last: it starts once the rest is set up
};

}  // namespace shearflow
