#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

// The lease of docs/PROTOCOL.md: what POST /api/v1/leases grants, as the server builds
// it and the worker reads it.
namespace shearflow::protocol {

// A job's latest checkpoint as stored (and described in a lease and a job record).
struct CheckpointRef {
  std::uint64_t step = 0;
  double time = 0.0;
  std::uint64_t samples_done = 0;
  std::uint64_t bytes = 0;
  std::string sha256;
  std::int64_t attempt = 0;  // the attempt that stored it
  double stored_at = 0.0;
};

// A job leased under one attempt (the fencing token of every write).
struct Lease {
  std::string job_id;
  std::int64_t attempt = 0;
  double lease_expires_at = 0.0;
  double lease_seconds = 0.0;
  nlohmann::json spec;  // spec_to_json of the job's spec
  std::uint64_t samples_stored = 0;
  std::optional<CheckpointRef> checkpoint;
};

// The checkpoint of job `job_id` as JSON, with the URL it is downloaded from.
nlohmann::json checkpoint_to_json(const std::string& job_id, const CheckpointRef& checkpoint);
nlohmann::json lease_to_json(const Lease& lease);
// Reads a lease answer; throws std::invalid_argument naming the missing or mistyped field.
Lease lease_from_json(const nlohmann::json& body);

}  // namespace shearflow::protocol
