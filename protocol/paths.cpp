#include "protocol/paths.hpp"

namespace shearflow::protocol {

std::string job_record_path(const std::string& job_id) {
  return "/api/v1/jobs/" + job_id;
}

std::string job_path(const std::string& job_id, const std::string& action) {
  return job_record_path(job_id) + "/" + action;
}

std::string checkpoint_url(const std::string& job_id) {
  return job_path(job_id, "checkpoint");
}

std::string checkpoint_upload_path(const std::string& job_id, std::uint64_t attempt) {
  return checkpoint_url(job_id) + "?attempt=" + std::to_string(attempt);
}

}  // namespace shearflow::protocol
