#include "lease_table.hpp"

#include <algorithm>

namespace shearflow {

void LeaseTable::grant(const std::string& job_id, HeldLease lease) {
  std::lock_guard lock(mutex_);
  if (leases_.empty() || lease.expires_at < earliest_expiry_) earliest_expiry_ = lease.expires_at;
  leases_.insert_or_assign(job_id, std::move(lease));
}

std::optional<HeldLease> LeaseTable::remove(const std::string& job_id) {
  std::lock_guard lock(mutex_);
  const auto found = leases_.find(job_id);
  if (found == leases_.end()) return std::nullopt;
  HeldLease lease = std::move(found->second);
  leases_.erase(found);
  return lease;
}

std::vector<std::pair<std::string, HeldLease>> LeaseTable::take_expired(double now) {
  std::vector<std::pair<std::string, HeldLease>> expired;
  {
    std::lock_guard lock(mutex_);
    if (leases_.empty() || now < earliest_expiry_) return expired;
    double earliest = 0.0;
    bool first = true;
    for (auto entry = leases_.begin(); entry != leases_.end();) {
      if (entry->second.expires_at <= now) {
        expired.emplace_back(entry->first, std::move(entry->second));
        entry = leases_.erase(entry);
      } else {
        if (first || entry->second.expires_at < earliest) earliest = entry->second.expires_at;
        first = false;
        ++entry;
      }
    }
    earliest_expiry_ = earliest;
  }
  std::sort(expired.begin(), expired.end(), [](const auto& a, const auto& b) {
    return a.second.expires_at != b.second.expires_at ? a.second.expires_at < b.second.expires_at
                                                      : a.first < b.first;
  });
  return expired;
}

std::optional<HeldLease> LeaseTable::find(const std::string& job_id) const {
  std::lock_guard lock(mutex_);
  const auto found = leases_.find(job_id);
  if (found == leases_.end()) return std::nullopt;
  return found->second;
}

std::size_t LeaseTable::size() const {
  std::lock_guard lock(mutex_);
  return leases_.size();
}

}  // namespace shearflow
