#include "job_records.hpp"

#include <stdexcept>

namespace shearflow {

std::string to_string(JobState state) {
  switch (state) {
    case JobState::Queued:
      return "queued";
    case JobState::Running:
      return "running";
    case JobState::Completed:
      return "completed";
    case JobState::Failed:
      return "failed";
    case JobState::Cancelled:
      return "cancelled";
  }
  return "queued";
}

JobState parse_job_state(const std::string& text) {
  for (JobState state : all_job_states()) {
    if (to_string(state) == text) return state;
  }
  throw std::invalid_argument("state: '" + text +
                              "' is not one of queued, running, completed, failed, cancelled");
}

bool is_terminal(JobState state) {
  return state == JobState::Completed || state == JobState::Failed || state == JobState::Cancelled;
}

const std::vector<JobState>& all_job_states() {
  static const std::vector<JobState> states = {JobState::Queued, JobState::Running,
                                               JobState::Completed, JobState::Failed,
                                               JobState::Cancelled};
  return states;
}

}  // namespace shearflow
