#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "group_commit.hpp"
#include "job_records.hpp"
#include "lease_table.hpp"
#include "sqlite_db.hpp"
#include "sqlite_reader_pool.hpp"

namespace shearflow {

struct StoreOptions {
  double lease_seconds = 60.0;  // a lease lasts this long past the last lease/heartbeat
  int max_attempts = 5;         // attempts failed without progress before a job is failed for good
};

// Totals for /metrics.
struct StoreCounters {
  std::int64_t events = 0;
  std::int64_t sweeps = 0;
  std::int64_t samples = 0;
  std::int64_t leases_granted = 0;
  std::int64_t leases_expired = 0;
  std::int64_t checkpoint_bytes = 0;
};

// The event store: every command validates against the projections, appends its
// events and applies them to the projections atomically on the single writer
// connection, in a transaction it shares with the commands of other threads that
// arrive meanwhile (GroupCommit); it returns once that transaction is committed. Reads
// go through read-only connections (SqliteReaderPool), each on one committed snapshot,
// and never wait for the writer. Thread-safe. Domain refusals throw NotFoundError,
// ConflictError or UnprocessableError; malformed input throws std::invalid_argument.
class Store {
 public:
  using Clock = std::function<double()>;  // Unix seconds
  static double wall_clock();

  // Opens (creating if missing) and migrates the database at `path`.
  Store(const std::string& path, StoreOptions options = {}, Clock clock = wall_clock);

  // Commands.
  SubmitResult submit_sweep(const nlohmann::json& request);
  std::optional<LeaseGrant> lease(const std::string& worker);
  double heartbeat(const std::string& job_id, std::int64_t attempt, std::uint64_t step,
                   double time);  // returns the new lease expiry
  SampleUploadResult store_samples(const std::string& job_id, std::int64_t attempt,
                                   const nlohmann::json& samples);
  // The same for samples already read, texts[k] being the row text of samples[k]
  // (sample_row_text, or the upload's own text of it: read_sample_upload).
  SampleUploadResult store_samples(const std::string& job_id, std::int64_t attempt,
                                   const std::vector<Sample>& samples,
                                   const std::vector<std::string>& texts);
  CheckpointUploadResult store_checkpoint(const std::string& job_id, std::int64_t attempt,
                                          std::span<const std::uint8_t> bytes);
  void complete(const std::string& job_id, std::int64_t attempt);
  void fail(const std::string& job_id, std::int64_t attempt, const std::string& reason);
  void release(const std::string& job_id, std::int64_t attempt);
  void cancel_job(const std::string& job_id, const std::string& reason);
  std::int64_t cancel_sweep(const std::string& sweep_id, const std::string& reason);
  // Puts the named failed or cancelled jobs back in the queue (event job_retried, failed
  // attempts reset); they resume from their latest checkpoint. Other jobs are skipped.
  // An unknown sweep or job id throws NotFoundError naming it, before any write.
  RetryResult retry_jobs(const RetryRequest& request);
  // Puts every job whose lease has expired back in the queue (or fails it after
  // max_attempts); returns how many leases expired.
  std::int64_t expire_leases();
  // Clears every projection and replays all events into it; returns the event count.
  std::int64_t rebuild_projections();

  // Reads.
  std::vector<SweepRecord> sweeps();
  SweepRecord sweep(const std::string& sweep_id);
  std::vector<JobRecord> jobs(const JobFilter& filter);
  JobRecord job(const std::string& job_id);
  std::vector<Event> job_events(const std::string& job_id);
  // Stored samples with from <= index < to, each as its JSON text.
  std::vector<std::string> job_samples(const std::string& job_id, std::uint64_t from,
                                       std::uint64_t to);
  std::optional<std::vector<std::uint8_t>> latest_checkpoint(const std::string& job_id);
  std::map<std::string, std::int64_t> jobs_by_state();
  StoreCounters counters();
  // Every projection row as text, in key order: equal dumps mean equal projections.
  std::string projection_dump();
  int schema_version();

  // Runs `reader` on a read-only connection (one committed snapshot) and returns its
  // result: for queries of the projections (the aggregate routes).
  template <typename Reader>
  auto read(Reader&& reader) {
    auto lease = readers_.borrow();
    return reader(lease.db());
  }
  // How many commands each write transaction carried so far (/metrics).
  GroupCommitStats group_commit_stats() { return writes_.stats(); }

  const StoreOptions& options() const { return options_; }
  double now() const { return clock_(); }

 private:
  struct EventDraft {
    std::optional<std::string> sweep_id;
    std::optional<std::string> job_id;
    std::optional<std::int64_t> attempt;
    EventPayload payload;
  };
  // What a write under a lease needs of its job: the projection's row (the writer's
  // view) and the lease held in memory.
  struct LeasedJob {
    std::uint64_t total_steps = 0;
    std::uint64_t samples_expected = 0;
    std::uint64_t samples_stored = 0;
    std::shared_ptr<const ExperimentSpec> spec;
  };
  std::int64_t append(EventDraft draft, double time);
  LeasedJob require_current_lease(const std::string& job_id, std::int64_t attempt, double now);
  // Throws the ConflictError (or NotFoundError) that explains why `attempt` holds no
  // lease of the job, from the projection as `db` sees it.
  [[noreturn]] void refuse_lease(SqliteDatabase& db, const std::string& job_id,
                                 std::int64_t attempt, double now);
  // Ends the job's lease in memory now, and grants it again if the command is undone.
  void end_lease(const std::string& job_id);
  // A running job's lease expiry and heartbeat progress, from memory.
  void add_held_lease(JobRecord& job) const;
  // Every running job of the projection gets a fresh lease of lease_seconds from now.
  void load_running_leases();
  std::int64_t expire_leases_locked(double now);
  // Fails the job for good once max_attempts of its attempts failed without progress.
  void give_up_if_exhausted(const std::string& job_id, const std::string& last_reason, double now);
  // Whether the job's t_end was extended after its current lease was granted.
  bool extended_during_lease(const std::string& job_id);
  // Whether the job's latest checkpoint ends its run before t_end (spec end_at decided,
  // core/run_end.hpp) after exactly samples_stored samples: then it completes with them.
  bool ended_decided(const std::string& job_id, std::uint64_t samples_stored);
  void drop_unreferenced_blobs();

  StoreOptions options_;
  Clock clock_;
  SqliteDatabase db_;  // the writer, used only inside writes_' batches
  GroupCommit writes_;
  LeaseTable leases_;  // changed by commands as their events commit (GroupCommit::on_outcome)
  SqliteReaderPool readers_;
};

}  // namespace shearflow
