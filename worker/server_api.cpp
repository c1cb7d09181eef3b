#include "server_api.hpp"

#include <stdexcept>

#include "protocol/paths.hpp"

namespace shearflow::worker {
namespace {

using nlohmann::json;

[[noreturn]] void throw_unexpected(const char* what, const HttpResponse& response) {
  throw ServerError(response.status, std::string(what) + ": server answered " +
                                         std::to_string(response.status) + ": " +
                                         error_message(response));
}

json parse_object(const char* what, const HttpResponse& response) {
  auto parsed = json::parse(response.body, nullptr, false);
  if (!parsed.is_object()) {
    throw ServerError(response.status, std::string(what) + ": answer is not a JSON object: " +
                                           response.body.substr(0, 200));
  }
  return parsed;
}

}  // namespace

WriteOutcome classify(const HttpResponse& response) {
  const int status = response.status;
  if (status >= 200 && status < 300) return WriteOutcome::Accepted;
  if (status == 409) return WriteOutcome::LeaseLost;
  if (status == 401 || status == 403) return WriteOutcome::Unauthorized;
  if (status >= 500 || status == 408 || status == 429) return WriteOutcome::Retry;
  return WriteOutcome::Rejected;
}

ServerApi::ServerApi(HttpClient client, std::string worker_name)
    : client_(std::move(client)), worker_name_(std::move(worker_name)) {}

std::optional<Lease> ServerApi::lease() {
  const HttpResponse response =
      client_.post_json(protocol::kLeasesPath, json{{"worker", worker_name_}}.dump());
  if (response.status == 204) return std::nullopt;
  if (response.status != 200) throw_unexpected("lease", response);
  const json body = parse_object("lease", response);
  try {
    return protocol::lease_from_json(body);
  } catch (const std::invalid_argument& error) {
    throw ServerError(response.status, std::string("malformed answer: ") + error.what());
  }
}

std::optional<std::vector<std::uint8_t>> ServerApi::fetch_checkpoint(const std::string& url) {
  const HttpResponse response = client_.get(url);
  if (response.status == 404) return std::nullopt;
  if (response.status != 200) throw_unexpected("checkpoint download", response);
  return std::vector<std::uint8_t>(response.body.begin(), response.body.end());
}

HttpResponse ServerApi::heartbeat(const std::string& job_id, std::uint64_t attempt,
                                  std::uint64_t step, double time) {
  const json body = {{"attempt", attempt}, {"step", step}, {"time", time}};
  return client_.post_json(protocol::job_path(job_id, "heartbeat"), body.dump());
}

HttpResponse ServerApi::send(const std::string& method, const std::string& path,
                             const std::string& body) {
  if (method == "PUT") {
    return client_.put_binary(
        path, std::span(reinterpret_cast<const std::uint8_t*>(body.data()), body.size()));
  }
  return client_.post_json(path, body);
}

std::string samples_body(std::uint64_t attempt, const json& samples) {
  return json{{"attempt", attempt}, {"samples", samples}}.dump();
}

std::string attempt_body(std::uint64_t attempt) {
  return json{{"attempt", attempt}}.dump();
}

std::string fail_body(std::uint64_t attempt, const std::string& reason) {
  return json{{"attempt", attempt}, {"reason", reason}}.dump();
}

}  // namespace shearflow::worker
