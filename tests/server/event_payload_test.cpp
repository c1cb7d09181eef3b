#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "events.hpp"
#include "json/spec_json.hpp"
#include "server_test_support.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

// One payload of every type, with values unlike the defaults.
std::vector<EventPayload> one_of_each() {
  return {SweepSubmitted{"small", json{{"seeds", 2}}, {"a", "b"}},
          JobCreated{json{{"phi", 0.85}}, "{phi:0.85}", 3, 1.5, 150, 6},
          JobExtended{json{{"phi", 0.85}}, "{phi:0.85}", 2.0, 200, 8},
          JobLeased{"host:12", 1.0e9 + 60.0},
          Heartbeat{75, 0.75, 1.0e9 + 90.0},
          SamplesStored{4, 2, {}},
          CheckpointStored{100, 1.0, 4, 2048, "ab12"},
          LeaseReleased{true},
          LeaseExpired{"lease of attempt 1 expired"},
          AttemptFailed{"diverged"},
          JobRetried{"failed", 5},
          JobCompleted{},
          JobFailed{"gave up"},
          JobCancelled{"not needed"}};
}

TEST(EventPayload, EveryTypeHasOnePayloadAndAName) {
  const auto payloads = one_of_each();
  ASSERT_EQ(payloads.size(), std::variant_size_v<EventPayload>);
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    const EventType type = type_of(payloads[i]);
    EXPECT_EQ(static_cast<std::size_t>(type), i);
    EXPECT_EQ(parse_event_type(to_string(type)), type) << to_string(type);
  }
  EXPECT_EQ(to_string(EventType::SamplesStored), "samples_stored");
}

TEST(EventPayload, RoundTripsEveryTypeThroughItsJsonText) {
  for (const EventPayload& payload : one_of_each()) {
    const json text = json::parse(payload_to_json(payload).dump());
    const EventPayload read = payload_from_json(type_of(payload), text);
    EXPECT_EQ(type_of(read), type_of(payload));
    EXPECT_EQ(payload_to_json(read), payload_to_json(payload)) << to_string(type_of(payload));
  }
}

TEST(EventPayload, SamplesStoredNamesItsRowsNotTheirBytes) {
  SamplesStored stored{4, 2, {}};
  stored.samples.push_back(sample_from_json(testing::fake_sample(4)));
  stored.samples.push_back(sample_from_json(testing::fake_sample(5)));
  EXPECT_EQ(payload_to_json(stored), (json{{"first_index", 4}, {"count", 2}, {"samples", {4, 5}}}));
  const auto read =
      std::get<SamplesStored>(payload_from_json(EventType::SamplesStored, payload_to_json(stored)));
  EXPECT_EQ(read.first_index, 4u);
  EXPECT_EQ(read.count, 2u);
  EXPECT_TRUE(read.samples.empty());  // a replay reads them from the samples rows
}

TEST(EventPayload, ReadsTheInlineSamplesOfSchemaFive) {
  const json legacy{{"first_index", 0}, {"samples", testing::fake_samples(0, 3)}};
  const auto read = std::get<SamplesStored>(payload_from_json(EventType::SamplesStored, legacy));
  EXPECT_EQ(read.first_index, 0u);
  EXPECT_EQ(read.count, 3u);
  ASSERT_EQ(read.samples.size(), 3u);
  EXPECT_EQ(read.samples[2].index, 2u);
  EXPECT_EQ(read.samples[2].v_x, sample_from_json(testing::fake_sample(2)).v_x);
}

// The message of payload_from_json(type, payload), or "" when it reads.
std::string refusal(EventType type, const json& payload) {
  try {
    payload_from_json(type, payload);
    return "";
  } catch (const std::runtime_error& error) {
    return error.what();
  }
}

TEST(EventPayload, NamesTheTypeAndFieldOfABadPayload) {
  const std::string missing = refusal(EventType::JobLeased, json{{"lease_expires_at", 1.0}});
  EXPECT_NE(missing.find("job_leased"), std::string::npos) << missing;
  EXPECT_NE(missing.find("'worker' is missing"), std::string::npos) << missing;

  const std::string negative =
      refusal(EventType::Heartbeat, json{{"step", -1}, {"time", 0.5}, {"lease_expires_at", 2.0}});
  EXPECT_NE(negative.find("'step' = -1"), std::string::npos) << negative;

  const std::string mistyped = refusal(EventType::JobCancelled, json{{"reason", 7}});
  EXPECT_NE(mistyped.find("'reason' = 7"), std::string::npos) << mistyped;

  const std::string miscounted =
      refusal(EventType::SamplesStored, json{{"first_index", 2}, {"count", 2}, {"samples", {2}}});
  EXPECT_NE(miscounted.find("'count' = 2"), std::string::npos) << miscounted;

  const std::string not_object = refusal(EventType::JobCompleted, json::array());
  EXPECT_NE(not_object.find("not an object"), std::string::npos) << not_object;
}

TEST(EventPayload, NamesAnUnknownType) {
  try {
    parse_event_type("forged");
    FAIL() << "an unknown type was read";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("'forged'"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace shearflow
