#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "spec.hpp"

namespace shearflow {

// A running job's lease as the server holds it in memory.
struct HeldLease {
  std::int64_t attempt = 0;
  std::string worker;
  double expires_at = 0.0;          // extended by each heartbeat
  std::uint64_t total_steps = 0;    // a heartbeat's step may not pass it
  std::uint64_t progress_step = 0;  // the last heartbeat's (0 before one)
  double progress_time = 0.0;
  std::shared_ptr<const ExperimentSpec> spec;  // parsed once per lease, for the upload checks
};

// The leases of the running jobs, by job id: the authority on when each expires.
// A heartbeat extends a lease here only, without an event (docs/PROTOCOL.md): when the
// server starts, every running job gets a fresh full lease, so that no lease ends
// before the time its worker was last told. Thread-safe.
class LeaseTable {
 public:
  void grant(const std::string& job_id, HeldLease lease);
  // Removes the job's lease and returns it (none when none is held).
  std::optional<HeldLease> remove(const std::string& job_id);
  // Removes and returns every lease that expired at or before `now`, earliest first.
  std::vector<std::pair<std::string, HeldLease>> take_expired(double now);
  std::optional<HeldLease> find(const std::string& job_id) const;
  // Calls `visit` with the job's lease (nullptr when none is held) under the table's
  // lock and returns its result: a check and a change in one step.
  template <typename Visit>
  auto visit(const std::string& job_id, Visit&& visit) {
    std::lock_guard lock(mutex_);
    const auto found = leases_.find(job_id);
    return visit(found == leases_.end() ? nullptr : &found->second);
  }
  std::size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::unordered_map<std::string, HeldLease> leases_;
  // No lease expires before this (a heartbeat only moves an expiry later), so that a
  // scan that would find nothing is skipped.
  double earliest_expiry_ = 0.0;
};

}  // namespace shearflow
