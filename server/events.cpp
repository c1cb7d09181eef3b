#include "events.hpp"

#include <array>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "json/spec_json.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

constexpr std::array<std::pair<EventType, std::string_view>, 14> kNames = {{
    {EventType::SweepSubmitted, "sweep_submitted"},
    {EventType::JobCreated, "job_created"},
    {EventType::JobExtended, "job_extended"},
    {EventType::JobLeased, "job_leased"},
    {EventType::Heartbeat, "heartbeat"},
    {EventType::SamplesStored, "samples_stored"},
    {EventType::CheckpointStored, "checkpoint_stored"},
    {EventType::LeaseReleased, "lease_released"},
    {EventType::LeaseExpired, "lease_expired"},
    {EventType::AttemptFailed, "attempt_failed"},
    {EventType::JobRetried, "job_retried"},
    {EventType::JobCompleted, "job_completed"},
    {EventType::JobFailed, "job_failed"},
    {EventType::JobCancelled, "job_cancelled"},
}};

// Each payload struct sits at the variant index of its enumerator, so that type_of and
// payload_from_json agree.
template <std::size_t I = 0>
constexpr bool variant_follows_enum() {
  if constexpr (I == std::variant_size_v<EventPayload>) {
    return true;
  } else {
    return static_cast<std::size_t>(std::variant_alternative_t<I, EventPayload>::kType) == I &&
           variant_follows_enum<I + 1>();
  }
}
static_assert(variant_follows_enum<>(), "EventPayload must list the payloads in EventType order");
static_assert(std::variant_size_v<EventPayload> == kNames.size());

constexpr bool names_follow_enum() {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (static_cast<std::size_t>(kNames[i].first) != i) return false;
  }
  return true;
}
static_assert(names_follow_enum(), "kNames must list the types in EventType order");

// Reads one field of a payload with at(): a missing key or a value of the wrong kind
// throws naming the field and the value.
template <typename T>
T field(const json& payload, const char* key) {
  const auto found = payload.find(key);
  if (found == payload.end()) throw std::runtime_error(std::string("'") + key + "' is missing");
  try {
    return found->get<T>();
  } catch (const json::exception& error) {
    throw std::runtime_error(std::string("'") + key + "' = " + found->dump() + ": " + error.what());
  }
}

// An unsigned field: get<std::uint64_t>() alone would take -1 as 2^64 - 1.
std::uint64_t count_field(const json& payload, const char* key) {
  const auto found = payload.find(key);
  if (found == payload.end()) throw std::runtime_error(std::string("'") + key + "' is missing");
  if (!found->is_number_unsigned() &&
      !(found->is_number_integer() && found->get<std::int64_t>() >= 0)) {
    throw std::runtime_error(std::string("'") + key + "' = " + found->dump() +
                             " is not a non-negative integer");
  }
  return found->get<std::uint64_t>();
}

const json& object_field(const json& payload, const char* key) {
  const auto found = payload.find(key);
  if (found == payload.end()) throw std::runtime_error(std::string("'") + key + "' is missing");
  return *found;
}

json to_json_of(const SweepSubmitted& p) {
  return json{{"name", p.name}, {"request", p.request}, {"job_ids", p.job_ids}};
}
json to_json_of(const JobCreated& p) {
  return json{
      {"spec", p.spec},   {"canonical", p.canonical},     {"seed", p.seed},
      {"t_end", p.t_end}, {"total_steps", p.total_steps}, {"samples_expected", p.samples_expected}};
}
json to_json_of(const JobExtended& p) {
  return json{{"spec", p.spec},
              {"canonical", p.canonical},
              {"t_end", p.t_end},
              {"total_steps", p.total_steps},
              {"samples_expected", p.samples_expected}};
}
json to_json_of(const JobLeased& p) {
  return json{{"worker", p.worker}, {"lease_expires_at", p.lease_expires_at}};
}
json to_json_of(const Heartbeat& p) {
  return json{{"step", p.step}, {"time", p.time}, {"lease_expires_at", p.lease_expires_at}};
}
json to_json_of(const SamplesStored& p) {
  json indices = json::array();
  for (std::uint64_t i = 0; i < p.count; ++i) indices.push_back(p.first_index + i);
  return json{{"first_index", p.first_index}, {"count", p.count}, {"samples", indices}};
}
json to_json_of(const CheckpointStored& p) {
  return json{{"step", p.step},
              {"time", p.time},
              {"samples_done", p.samples_done},
              {"bytes", p.bytes},
              {"sha256", p.sha256}};
}
json to_json_of(const LeaseReleased& p) {
  return p.extended ? json{{"extended", true}} : json::object();
}
json to_json_of(const LeaseExpired& p) {
  return json{{"reason", p.reason}};
}
json to_json_of(const AttemptFailed& p) {
  return json{{"reason", p.reason}};
}
json to_json_of(const JobRetried& p) {
  return json{{"previous_state", p.previous_state}, {"failed_attempts", p.failed_attempts}};
}
json to_json_of(const JobCompleted&) {
  return json::object();
}
json to_json_of(const JobFailed& p) {
  return json{{"reason", p.reason}};
}
json to_json_of(const JobCancelled& p) {
  return json{{"reason", p.reason}};
}

// samples: the indices of the rows the event stored, or (schema 5 and before) the
// samples themselves.
SamplesStored samples_stored_from_json(const json& payload) {
  SamplesStored p;
  p.first_index = count_field(payload, "first_index");
  const json& samples = object_field(payload, "samples");
  if (!samples.is_array()) {
    throw std::runtime_error("'samples' = " + samples.dump().substr(0, 60) + " is not a list");
  }
  if (payload.contains("count")) {
    p.count = count_field(payload, "count");
    if (samples.size() != p.count) {
      throw std::runtime_error("'samples' lists " + std::to_string(samples.size()) +
                               " indices, 'count' = " + std::to_string(p.count));
    }
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!samples[i].is_number_unsigned() ||
          samples[i].get<std::uint64_t>() != p.first_index + i) {
        throw std::runtime_error("'samples'[" + std::to_string(i) + "] = " + samples[i].dump() +
                                 " is not index " + std::to_string(p.first_index + i));
      }
    }
    return p;
  }
  p.count = samples.size();
  p.samples.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    try {
      p.samples.push_back(sample_from_json(samples[i]));
    } catch (const std::exception& error) {
      throw std::runtime_error("'samples'[" + std::to_string(i) + "]: " + error.what());
    }
  }
  return p;
}

EventPayload read_payload(EventType type, const json& payload) {
  switch (type) {
    case EventType::SweepSubmitted:
      return SweepSubmitted{field<std::string>(payload, "name"), object_field(payload, "request"),
                            field<std::vector<std::string>>(payload, "job_ids")};
    case EventType::JobCreated:
      return JobCreated{
          object_field(payload, "spec"),       field<std::string>(payload, "canonical"),
          count_field(payload, "seed"),        field<double>(payload, "t_end"),
          count_field(payload, "total_steps"), count_field(payload, "samples_expected")};
    case EventType::JobExtended:
      return JobExtended{object_field(payload, "spec"), field<std::string>(payload, "canonical"),
                         field<double>(payload, "t_end"), count_field(payload, "total_steps"),
                         count_field(payload, "samples_expected")};
    case EventType::JobLeased:
      return JobLeased{field<std::string>(payload, "worker"),
                       field<double>(payload, "lease_expires_at")};
    case EventType::Heartbeat:
      return Heartbeat{count_field(payload, "step"), field<double>(payload, "time"),
                       field<double>(payload, "lease_expires_at")};
    case EventType::SamplesStored:
      return samples_stored_from_json(payload);
    case EventType::CheckpointStored:
      return CheckpointStored{count_field(payload, "step"), field<double>(payload, "time"),
                              count_field(payload, "samples_done"), count_field(payload, "bytes"),
                              field<std::string>(payload, "sha256")};
    case EventType::LeaseReleased:
      return LeaseReleased{payload.contains("extended") && field<bool>(payload, "extended")};
    case EventType::LeaseExpired:
      return LeaseExpired{field<std::string>(payload, "reason")};
    case EventType::AttemptFailed:
      return AttemptFailed{field<std::string>(payload, "reason")};
    case EventType::JobRetried:
      return JobRetried{field<std::string>(payload, "previous_state"),
                        field<std::int64_t>(payload, "failed_attempts")};
    case EventType::JobCompleted:
      return JobCompleted{};
    case EventType::JobFailed:
      return JobFailed{field<std::string>(payload, "reason")};
    case EventType::JobCancelled:
      return JobCancelled{field<std::string>(payload, "reason")};
  }
  throw std::logic_error("event type " + std::to_string(static_cast<int>(type)) + " unnamed");
}

}  // namespace

std::string_view to_string(EventType type) {
  return kNames[static_cast<std::size_t>(type)].second;
}

EventType parse_event_type(std::string_view text) {
  for (const auto& [type, name] : kNames) {
    if (name == text) return type;
  }
  throw std::runtime_error("event type '" + std::string(text) + "' is unknown to this server");
}

EventType type_of(const EventPayload& payload) {
  return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::kType; }, payload);
}

json payload_to_json(const EventPayload& payload) {
  return std::visit([](const auto& p) { return to_json_of(p); }, payload);
}

EventPayload payload_from_json(EventType type, const json& payload) {
  try {
    if (!payload.is_object()) throw std::runtime_error("it is not an object");
    return read_payload(type, payload);
  } catch (const std::runtime_error& error) {
    throw std::runtime_error(std::string(to_string(type)) + " payload: " + error.what());
  }
}

}  // namespace shearflow
