#pragma once

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "backoff.hpp"
#include "progress_reporter.hpp"
#include "server_api.hpp"
#include "simulation.hpp"
#include "spool.hpp"
#include "worker_options.hpp"

namespace shearflow::worker {

// How one leased job ended for this worker.
enum class JobOutcome {
  Completed,    // all samples stored and the completion acknowledged
  Stopped,      // a signal: checkpointed, everything delivered, lease released
  LeaseLost,    // 409: another attempt owns the job now; its spool was dropped
  Failed,       // the run or the server refused it; the failure was reported
  Undelivered,  // uploads are left in the spool for a later try
};

// Result of sending a spool's entries in order for as long as the server acknowledges.
enum class DrainResult { Empty, Pending, LeaseLost, Rejected };

// Sends a spool's entries oldest first until it is empty, the server is unreachable
// (Pending, `backoff` updated), or the server refuses one (`refusal` says why).
// Throws ServerError on 401/403.
DrainResult drain_spool(ServerApi& api, JobSpool& spool, Backoff& backoff, std::string& refusal);

// Runs one leased job to its end: prepares or resumes the simulation, advances it
// in short chunks, spools sample batches and checkpoints, drains the spool, sends
// heartbeats, and on a stop signal checkpoints and releases the lease.
class JobRunner {
 public:
  JobRunner(ServerApi& api, const WorkerOptions& options, const Lease& lease, Backoff& backoff,
            ProgressReporter& progress);

  JobOutcome run();

 private:
  using Clock = std::chrono::steady_clock;

  std::optional<Simulation> start_simulation();
  // The inner ring's rotations for the progress line (Couette jobs only).
  std::optional<double> rotations() const;
  std::optional<std::vector<std::uint8_t>> download_checkpoint();
  void spool_samples();
  void spool_checkpoint();
  // Drains once; true while the job can go on. Sets outcome_ otherwise.
  bool drain_once();
  // Sends a heartbeat when one is due; false when the lease is lost.
  bool heartbeat_if_due();
  // Drains until the spool is empty or `deadline` passes (never when nullopt).
  JobOutcome deliver_all(std::optional<Clock::time_point> deadline, JobOutcome on_success);
  JobOutcome finish_with(JobOutcome outcome);
  JobOutcome fail(const std::string& reason);
  JobOutcome stop();
  void note(const std::string& message);

  ServerApi& api_;
  const WorkerOptions& options_;
  Lease lease_;
  Backoff& backoff_;
  ProgressReporter& progress_;
  ExperimentSpec spec_;
  std::optional<JobSpool> spool_;
  std::optional<Simulation> simulation_;
  nlohmann::json pending_samples_ = nlohmann::json::array();
  std::optional<std::uint64_t> last_checkpoint_step_;
  Clock::time_point last_upload_;
  Clock::time_point last_checkpoint_;
  Clock::time_point last_heartbeat_;
  double heartbeat_interval_ = 10.0;
  std::string refusal_;
  JobOutcome outcome_ = JobOutcome::Failed;  // why drain_once() ended the job
  bool reported_unreachable_ = false;
};

}  // namespace shearflow::worker
