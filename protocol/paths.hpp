#pragma once

#include <cstdint>
#include <string>

// The paths of the worker protocol (docs/PROTOCOL.md), built in one place.
namespace shearflow::protocol {

inline constexpr const char* kLeasesPath = "/api/v1/leases";

// /api/v1/jobs/ID/ACTION (heartbeat, samples, complete, fail, release, checkpoint).
std::string job_path(const std::string& job_id, const std::string& action);
// /api/v1/jobs/ID: the job's record (state, attempt, samples stored).
std::string job_record_path(const std::string& job_id);
// Where a job's latest checkpoint is downloaded.
std::string checkpoint_url(const std::string& job_id);
// Where a checkpoint is uploaded under an attempt.
std::string checkpoint_upload_path(const std::string& job_id, std::uint64_t attempt);

}  // namespace shearflow::protocol
