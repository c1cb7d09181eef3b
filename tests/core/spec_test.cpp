#include <gtest/gtest.h>

#include <charconv>
#include <string>

#include "json/spec_json.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

json valid_spec() {
  return json{{"phi", 0.9}, {"seed", 1}, {"t_end", 100.0}};
}

// Expects the spec with `key` set to `value` to be refused with a message that names
// the key and shows the value.
void expect_refused(const std::string& key, const json& value, const json& extra = json::object()) {
  json spec = valid_spec();
  spec.update(extra);
  spec[key] = value;
  try {
    spec_from_json(spec);
    FAIL() << key << " = " << value.dump() << " was accepted";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("'" + key + "'"), std::string::npos) << message;
    std::string shown = value.is_string() ? value.get<std::string>() : value.dump();
    if (value.is_number_float()) {
      char buffer[32];
      const auto end = std::to_chars(buffer, buffer + sizeof buffer, value.get<double>()).ptr;
      shown.assign(buffer, end);
    }
    EXPECT_NE(message.find(shown), std::string::npos) << message << " (value " << shown << ")";
  }
}

TEST(SpecValidation, AcceptsTheMinimalSpecWithDefaults) {
  const ExperimentSpec spec = spec_from_json(valid_spec());
  EXPECT_EQ(spec.b_n, 0.0375);
  EXPECT_EQ(spec.L_y, 72.7);
  EXPECT_EQ(spec.aspect, 0.25);
  EXPECT_EQ(spec.bin_height, 2.8);
  EXPECT_EQ(spec.amplitude, 0.2);
  EXPECT_EQ(spec.vibrated_wall, VibratedWall::None);
  EXPECT_EQ(spec.mode, DriveMode::Velocity);
  EXPECT_EQ(spec.bin_count(), 26);
}

TEST(SpecValidation, RefusesBadValuesOfEveryKey) {
  for (const json& bad : {json(-0.5), json(0.0), json(1.2), json("dense")})
    expect_refused("phi", bad);
  for (const json& bad : {json(-1), json(1.5), json("one")}) expect_refused("seed", bad);
  for (const json& bad : {json(0.0), json(-10.0), json(true)}) expect_refused("t_end", bad);
  for (const json& bad : {json(50.0), json("fast")}) expect_refused("u", bad);
  for (const json& bad : {json(-0.1), json(20.0)}) expect_refused("b_n", bad);
  expect_refused("omega", json(-1.0));
  expect_refused("vibrated_wall", json("middle"));
  expect_refused("omega", json(0.0), json{{"vibrated_wall", "top"}});  // vibration needs omega
  expect_refused("amplitude", json(2.0));
  expect_refused("mode", json("sideways"));
  expect_refused("stress", json(1e-3));  // only in stress mode
  expect_refused("stress", json(5.0), json{{"mode", "stress"}});
  expect_refused("L_y", json(1.0));
  for (const json& bad : {json(0.0), json(-1.0), json(0.01)}) expect_refused("aspect", bad);
  for (const json& bad : {json(0.0), json(0.5), json(0.11)}) expect_refused("dt", bad);
  for (const json& bad : {json(0.0), json(0.001)}) expect_refused("sample_interval", bad);
  for (const json& bad : {json(0.1), json(100.0)}) expect_refused("bin_height", bad);
}

TEST(SpecValidation, AcceptsEveryDtUpToTheLargest) {
  for (double dt : {0.005, 0.04, 0.05, 0.08, kMaxDt}) {
    json spec = valid_spec();
    spec["dt"] = dt;
    spec["t_end"] = 1000.0;
    spec["sample_interval"] = 20.0;
    EXPECT_EQ(spec_from_json(spec).dt, dt);
  }
}

TEST(SpecValidation, RefusesATypoInsteadOfRunningWithTheDefault) {
  json spec = valid_spec();
  spec["b_m"] = 0.5;
  try {
    spec_from_json(spec);
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("unknown key 'b_m'"), std::string::npos);
  }
}

TEST(SpecValidation, RefusesAMissingRequiredKey) {
  for (const char* key : {"phi", "seed", "t_end"}) {
    json spec = valid_spec();
    spec.erase(key);
    try {
      spec_from_json(spec);
      FAIL() << key;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(std::string("'") + key + "' is required"),
                std::string::npos);
    }
  }
}

TEST(SpecValidation, RoundTripsThroughJson) {
  json input = valid_spec();
  input.update(json{{"u", 0.0727}, {"vibrated_wall", "top"}, {"omega", 0.8}});
  const ExperimentSpec spec = spec_from_json(input);
  const ExperimentSpec again = spec_from_json(spec_to_json(spec));
  EXPECT_TRUE(same_trajectory(spec, again));
  EXPECT_EQ(spec.t_end, again.t_end);
}

TEST(CanonicalSpec, SortedQuantisedAndVersioned) {
  ExperimentSpec a = spec_from_json(valid_spec());
  ExperimentSpec b = a;
  a.u = 0.1 + 0.2;
  b.u = 0.3;
  EXPECT_EQ(canonical_spec(a), canonical_spec(b));
  EXPECT_NE(canonical_spec(a).find("\"engine\""), std::string::npos);
  b.seed = 2;
  EXPECT_NE(canonical_spec(a), canonical_spec(b));
}

}  // namespace
}  // namespace shearflow
