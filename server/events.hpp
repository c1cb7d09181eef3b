#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "sample.hpp"

// The event log's vocabulary (docs/ARCHITECTURE.md, "An event"): one enumerator per
// kind of thing that happens to a sweep or a job, and one payload struct each, with its
// JSON (the text of events.payload). The projector switches on the type.
namespace shearflow {

enum class EventType {
  SweepSubmitted,
  JobCreated,
  JobExtended,
  JobLeased,
  Heartbeat,
  SamplesStored,
  CheckpointStored,
  LeaseReleased,
  LeaseExpired,
  AttemptFailed,
  JobRetried,
  JobCompleted,
  JobFailed,
  JobCancelled,
};

// The name stored in events.type and served by GET /api/v1/jobs/{id}/events.
std::string_view to_string(EventType type);
// Throws std::runtime_error naming the text for a type this server does not know.
EventType parse_event_type(std::string_view text);

struct SweepSubmitted {
  static constexpr EventType kType = EventType::SweepSubmitted;
  std::string name;
  nlohmann::json request;  // {"base", "grid", "seeds"} as submitted
  std::vector<std::string> job_ids;
};

struct JobCreated {
  static constexpr EventType kType = EventType::JobCreated;
  nlohmann::json spec;    // spec_to_json
  std::string canonical;  // canonical_spec, hashed into the job id
  std::uint64_t seed = 0;
  double t_end = 0.0;
  std::uint64_t total_steps = 0;
  std::uint64_t samples_expected = 0;
};

// A later t_end for the same trajectory.
struct JobExtended {
  static constexpr EventType kType = EventType::JobExtended;
  nlohmann::json spec;
  std::string canonical;
  double t_end = 0.0;
  std::uint64_t total_steps = 0;
  std::uint64_t samples_expected = 0;
};

struct JobLeased {
  static constexpr EventType kType = EventType::JobLeased;
  std::string worker;
  double lease_expires_at = 0.0;
};

struct Heartbeat {
  static constexpr EventType kType = EventType::Heartbeat;
  std::uint64_t step = 0;
  double time = 0.0;
  double lease_expires_at = 0.0;
};

// Samples first_index .. first_index + count - 1 of the job, stored. Their bytes live
// once, in the samples table (a row each, written in the event's transaction); the
// payload names their indices. `samples` holds the parsed values for the projector: the
// store hands over those of the upload, a replay reads them from the rows. Events of
// schema 5 and before carried the samples themselves in the payload: from_json reads
// them into `samples` (their rows exist as well), to_json never writes that form.
struct SamplesStored {
  static constexpr EventType kType = EventType::SamplesStored;
  std::uint64_t first_index = 0;
  std::uint64_t count = 0;
  std::vector<Sample> samples;  // not part of the JSON: empty, or all `count` of them
};

struct CheckpointStored {
  static constexpr EventType kType = EventType::CheckpointStored;
  std::uint64_t step = 0;
  double time = 0.0;
  std::uint64_t samples_done = 0;
  std::uint64_t bytes = 0;
  std::string sha256;  // the blob in checkpoint_blobs
};

// The worker gave its lease back (after a signal, or because the job was extended).
struct LeaseReleased {
  static constexpr EventType kType = EventType::LeaseReleased;
  bool extended = false;  // the job's t_end moved past the lease's
};

struct LeaseExpired {
  static constexpr EventType kType = EventType::LeaseExpired;
  std::string reason;
};

struct AttemptFailed {
  static constexpr EventType kType = EventType::AttemptFailed;
  std::string reason;
};

struct JobRetried {
  static constexpr EventType kType = EventType::JobRetried;
  std::string previous_state;  // failed or cancelled
  std::int64_t failed_attempts = 0;
};

struct JobCompleted {
  static constexpr EventType kType = EventType::JobCompleted;
};

struct JobFailed {
  static constexpr EventType kType = EventType::JobFailed;
  std::string reason;
};

struct JobCancelled {
  static constexpr EventType kType = EventType::JobCancelled;
  std::string reason;
};

using EventPayload = std::variant<SweepSubmitted, JobCreated, JobExtended, JobLeased, Heartbeat,
                                  SamplesStored, CheckpointStored, LeaseReleased, LeaseExpired,
                                  AttemptFailed, JobRetried, JobCompleted, JobFailed, JobCancelled>;

EventType type_of(const EventPayload& payload);

// The payload's text in events.payload.
nlohmann::json payload_to_json(const EventPayload& payload);
// Reads a payload of `type`; throws std::runtime_error naming the type, the field and
// its value for a missing or mistyped field.
EventPayload payload_from_json(EventType type, const nlohmann::json& payload);

// One row of the event log.
struct Event {
  std::int64_t seq = 0;
  double time = 0.0;
  std::optional<std::string> sweep_id;
  std::optional<std::string> job_id;
  std::optional<std::int64_t> attempt;
  EventPayload payload;

  EventType type() const { return type_of(payload); }
};

}  // namespace shearflow
