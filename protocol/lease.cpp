#include "protocol/lease.hpp"

#include <stdexcept>

#include "protocol/paths.hpp"

namespace shearflow::protocol {

namespace {

using nlohmann::json;

// body.at(key) as T; std::invalid_argument naming `where`.key when missing or mistyped.
template <typename T>
T field(const json& body, const char* where, const char* key) {
  const auto it = body.find(key);
  if (it == body.end()) {
    throw std::invalid_argument(std::string(where) + ": '" + key + "' is missing");
  }
  try {
    return it->get<T>();
  } catch (const json::exception&) {
    throw std::invalid_argument(std::string(where) + ": '" + key +
                                "' = " + it->dump().substr(0, 100) + " has the wrong type");
  }
}

}  // namespace

json checkpoint_to_json(const std::string& job_id, const CheckpointRef& checkpoint) {
  return json{{"step", checkpoint.step},
              {"time", checkpoint.time},
              {"samples_done", checkpoint.samples_done},
              {"bytes", checkpoint.bytes},
              {"sha256", checkpoint.sha256},
              {"attempt", checkpoint.attempt},
              {"stored_at", checkpoint.stored_at},
              {"url", checkpoint_url(job_id)}};
}

json lease_to_json(const Lease& lease) {
  return json{{"job_id", lease.job_id},
              {"attempt", lease.attempt},
              {"lease_expires_at", lease.lease_expires_at},
              {"lease_seconds", lease.lease_seconds},
              {"spec", lease.spec},
              {"samples_stored", lease.samples_stored},
              {"checkpoint", lease.checkpoint ? checkpoint_to_json(lease.job_id, *lease.checkpoint)
                                              : json(nullptr)}};
}

Lease lease_from_json(const json& body) {
  if (!body.is_object()) {
    throw std::invalid_argument("lease: answer is not a JSON object: " +
                                body.dump().substr(0, 200));
  }
  Lease lease;
  lease.job_id = field<std::string>(body, "lease", "job_id");
  lease.attempt = field<std::int64_t>(body, "lease", "attempt");
  if (lease.attempt < 1) {
    throw std::invalid_argument("lease: 'attempt' = " + std::to_string(lease.attempt) +
                                " must be a positive integer");
  }
  lease.lease_expires_at = field<double>(body, "lease", "lease_expires_at");
  lease.lease_seconds = field<double>(body, "lease", "lease_seconds");
  lease.spec = field<json>(body, "lease", "spec");
  if (!lease.spec.is_object()) {
    throw std::invalid_argument("lease: 'spec' = " + lease.spec.dump().substr(0, 100) +
                                " must be an object");
  }
  lease.samples_stored = field<std::uint64_t>(body, "lease", "samples_stored");
  const json checkpoint = field<json>(body, "lease", "checkpoint");
  if (!checkpoint.is_null()) {
    CheckpointRef ref;
    ref.step = field<std::uint64_t>(checkpoint, "lease checkpoint", "step");
    ref.time = field<double>(checkpoint, "lease checkpoint", "time");
    ref.samples_done = field<std::uint64_t>(checkpoint, "lease checkpoint", "samples_done");
    ref.bytes = field<std::uint64_t>(checkpoint, "lease checkpoint", "bytes");
    ref.sha256 = field<std::string>(checkpoint, "lease checkpoint", "sha256");
    ref.attempt = field<std::int64_t>(checkpoint, "lease checkpoint", "attempt");
    ref.stored_at = field<double>(checkpoint, "lease checkpoint", "stored_at");
    lease.checkpoint = ref;
  }
  return lease;
}

}  // namespace shearflow::protocol
