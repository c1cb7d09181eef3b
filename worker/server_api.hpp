#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "net/http_client.hpp"
#include "protocol/lease.hpp"
#include "spec.hpp"

namespace shearflow::worker {

// A job leased to this worker under one attempt (the fencing token of every write).
using Lease = protocol::Lease;
// The HTTP client (net/) this interface speaks through, and its answers and errors.
using net::error_message;
using net::HttpClient;
using net::HttpResponse;
using net::HttpTransportError;

// How the server answered a write.
enum class WriteOutcome {
  Accepted,      // 2xx
  LeaseLost,     // 409: stale attempt or expired lease; abandon the job
  Retry,         // unreachable, 5xx, 408, 429: try again later
  Unauthorized,  // 401/403: the token is wrong; nothing will succeed
  Rejected,      // another 4xx: the request itself is wrong
};

WriteOutcome classify(const HttpResponse& response);

// An answer the protocol does not allow for, or a fatal status, with its message.
class ServerError : public std::runtime_error {
 public:
  ServerError(int status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

// The worker side of docs/PROTOCOL.md: leases and the requests made under them.
// Uploads are described as (method, path, body) so the spool can keep them on disk.
class ServerApi {
 public:
  ServerApi(HttpClient client, std::string worker_name);

  // The next queued job, nullopt on 204. Throws HttpTransportError when unreachable,
  // ServerError for any other answer.
  std::optional<Lease> lease();
  // The checkpoint bytes at `url`; nullopt on 404. Throws like lease().
  std::optional<std::vector<std::uint8_t>> fetch_checkpoint(const std::string& url);
  // Extends the lease and records progress. Throws HttpTransportError when unreachable.
  HttpResponse heartbeat(const std::string& job_id, std::uint64_t attempt, std::uint64_t step,
                         double time);
  // Sends one spooled request. Throws HttpTransportError when unreachable.
  HttpResponse send(const std::string& method, const std::string& path, const std::string& body);

  const std::string& worker_name() const { return worker_name_; }
  const std::string& base_url() const { return client_.base_url(); }

 private:
  HttpClient client_;
  std::string worker_name_;
};

// Bodies of the uploads made under a lease (their paths: protocol/paths.hpp).
std::string samples_body(std::uint64_t attempt, const nlohmann::json& samples);
std::string attempt_body(std::uint64_t attempt);
std::string fail_body(std::uint64_t attempt, const std::string& reason);

}  // namespace shearflow::worker
