#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "events.hpp"
#include "protocol/lease.hpp"

namespace shearflow {

enum class JobState { Queued, Running, Completed, Failed, Cancelled };

std::string to_string(JobState state);
JobState parse_job_state(const std::string& text);  // throws std::invalid_argument
bool is_terminal(JobState state);
const std::vector<JobState>& all_job_states();

// The latest stored checkpoint of a job (its bytes live in the content store), as the
// protocol describes it.
using CheckpointRecord = protocol::CheckpointRef;

// A job as the projection holds it.
struct JobRecord {
  std::string id;
  JobState state = JobState::Queued;
  std::int64_t attempt = 0;          // fencing token of the latest lease
  std::int64_t failed_attempts = 0;  // reported failures, and expired leases without progress
  std::optional<std::string> worker;
  std::optional<double> lease_expires_at;
  nlohmann::json spec;
  std::uint64_t seed = 0;
  double t_end = 0.0;
  std::uint64_t total_steps = 0;
  std::uint64_t samples_expected = 0;
  std::uint64_t samples_stored = 0;
  std::uint64_t progress_step = 0;
  double progress_time = 0.0;
  std::optional<std::string> last_error;
  double created_at = 0.0;
  double updated_at = 0.0;
  std::optional<double> finished_at;
  std::optional<CheckpointRecord> checkpoint;
  std::vector<std::string> sweep_ids;
};

// A sweep with counts of its jobs by state and its progress in steps.
struct SweepRecord {
  std::string id;
  std::string name;
  nlohmann::json request;  // {"base", "grid", "seeds"}
  double created_at = 0.0;
  std::int64_t jobs_total = 0;
  std::map<std::string, std::int64_t> jobs_by_state;
  std::uint64_t total_steps = 0;      // sum over its jobs
  std::uint64_t remaining_steps = 0;  // sum over its unfinished (queued/running) jobs
  std::uint64_t done_steps = 0;       // progress of all its jobs, completed ones in full
};

// What a worker gets from POST /api/v1/leases (the worker reads the same type).
using LeaseGrant = protocol::Lease;

struct SubmitResult {
  std::string sweep_id;
  bool sweep_created = false;
  std::int64_t created = 0;    // jobs new to the store
  std::int64_t existing = 0;   // jobs that were already there (from this or another sweep)
  std::int64_t extended = 0;   // of those, jobs whose t_end this submission made later
  std::int64_t failed = 0;     // of the sweep's jobs, those failed for good (see retry_jobs)
  std::int64_t cancelled = 0;  // of the sweep's jobs, those cancelled
  std::vector<std::string> job_ids;
};

// Which jobs POST /api/v1/jobs/retry names: a sweep's jobs, listed ids, or both.
struct RetryRequest {
  std::optional<std::string> sweep_id;
  std::vector<std::string> job_ids;
};

// A job the retry left alone (it was neither failed nor cancelled), with its state.
struct RetrySkipped {
  std::string job_id;
  JobState state = JobState::Queued;
};

struct RetryResult {
  std::vector<std::string> retried;  // back in the queue, in request order
  std::vector<RetrySkipped> skipped;
};

struct SampleUploadResult {
  std::int64_t stored = 0;
  std::int64_t duplicates = 0;
};

struct CheckpointUploadResult {
  bool stored = false;  // false when this step (or a later one) was already stored
  std::uint64_t step = 0;
};

struct JobFilter {
  std::optional<std::string> sweep_id;
  std::optional<JobState> state;
  std::int64_t limit = 1000;
  std::int64_t offset = 0;
};

}  // namespace shearflow
