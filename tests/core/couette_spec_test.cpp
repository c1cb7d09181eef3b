#include <gtest/gtest.h>

#include <string>

#include "json/spec_json.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

json couette_spec() {
  return json{{"geometry", "couette"}, {"phi", 0.845}, {"seed", 1},    {"t_end", 100.0},
              {"R_1", 10.0},           {"R_2", 35.0},  {"Omega", 0.01}};
}

// The message with which `spec` is refused, or "" if it is accepted.
std::string refusal(const json& spec) {
  try {
    spec_from_json(spec);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

void expect_refused_naming(const json& spec, const std::string& key) {
  const std::string message = refusal(spec);
  EXPECT_NE(message.find("'" + key + "'"), std::string::npos)
      << spec.dump() << " -> \"" << message << "\"";
}

TEST(CouetteSpec, AcceptsThePaperPointWithRadialBins) {
  const ExperimentSpec spec = spec_from_json(couette_spec());
  EXPECT_EQ(spec.geometry, Geometry::Couette);
  EXPECT_EQ(spec.R_1, 10.0);
  EXPECT_EQ(spec.R_2, 35.0);
  EXPECT_EQ(spec.Omega, 0.01);
  EXPECT_EQ(spec.bin_height, 2.8);
  EXPECT_EQ(spec.bin_count(), 9);  // 25 / 2.8 rounded
}

TEST(CouetteSpec, LeftOutRadiiTakeTheDefaults) {
  json input = couette_spec();
  input.erase("R_1");
  input.erase("R_2");
  const ExperimentSpec spec = spec_from_json(input);
  EXPECT_EQ(spec.R_1, kCouetteDefaultR1);
  EXPECT_EQ(spec.R_2, kCouetteDefaultR2);
}

TEST(CouetteSpec, RoundTripsThroughJsonWithItsOwnKeysOnly) {
  const ExperimentSpec spec = spec_from_json(couette_spec());
  const json written = spec_to_json(spec);
  for (const char* key : {"u", "L_y", "aspect", "omega", "vibrated_wall", "amplitude", "mode",
                          "stress", "protocol"}) {
    EXPECT_FALSE(written.contains(key)) << key;
  }
  EXPECT_EQ(written.at("geometry"), "couette");
  const ExperimentSpec again = spec_from_json(written);
  EXPECT_TRUE(same_trajectory(spec, again));
  ExperimentSpec faster = spec;
  faster.Omega = 0.02;
  EXPECT_FALSE(same_trajectory(spec, faster));
  EXPECT_NE(canonical_trajectory(spec), canonical_trajectory(faster));
}

TEST(CouetteSpec, PlanarCanonicalFormKeepsExactlyItsOldKeys) {
  const ExperimentSpec planar = spec_from_json(json{{"phi", 0.9}, {"seed", 1}, {"t_end", 100.0}});
  const json canonical = json::parse(canonical_spec(planar));
  std::set<std::string> keys;
  for (const auto& item : canonical.items()) keys.insert(item.key());
  const std::set<std::string> expected = {
      "phi",        "u",        "b_n",   "seed",   "omega", "vibrated_wall", "amplitude",
      "mode",       "stress",   "L_y",   "aspect", "dt",    "t_end",         "sample_interval",
      "bin_height", "protocol", "engine"};
  EXPECT_EQ(keys, expected);
  // Saying "planar" outright is the same job as leaving it out.
  const ExperimentSpec said =
      spec_from_json(json{{"phi", 0.9}, {"seed", 1}, {"t_end", 100.0}, {"geometry", "planar"}});
  EXPECT_EQ(canonical_trajectory(said), canonical_trajectory(planar));
}

TEST(CouetteSpec, RefusesPlanarKeysNamingThem) {
  const std::pair<const char*, json> planar_keys[] = {
      {"u", 0.1},           {"L_y", 72.7},   {"aspect", 0.25},         {"omega", 0.5},
      {"amplitude", 0.2},   {"stress", 0.0}, {"vibrated_wall", "top"}, {"mode", "velocity"},
      {"protocol", "shear"}};
  for (const auto& [key, value] : planar_keys) {
    json spec = couette_spec();
    spec[key] = value;
    expect_refused_naming(spec, key);
    EXPECT_NE(refusal(spec).find("geometry 'couette'"), std::string::npos) << refusal(spec);
  }
}

TEST(CouetteSpec, RefusesCouetteKeysInAPlanarSpec) {
  for (const char* key : {"R_1", "R_2", "Omega"}) {
    json spec{{"phi", 0.9}, {"seed", 1}, {"t_end", 100.0}};
    spec[key] = 1.0;
    expect_refused_naming(spec, key);
  }
}

TEST(CouetteSpec, RefusesBadRadiiSpeedsAndBins) {
  auto with = [](const char* key, const json& value) {
    json spec = couette_spec();
    spec[key] = value;
    return spec;
  };
  expect_refused_naming(with("R_2", 10.0), "R_2");  // R_2 = R_1
  expect_refused_naming(with("R_2", 5.0), "R_2");   // R_2 < R_1
  expect_refused_naming(with("R_2", 14.0), "R_2");  // gap under four large diameters
  expect_refused_naming(with("R_1", 2.0), "R_1");   // inner ring thinner than 2.8
  expect_refused_naming(with("R_1", -1.0), "R_1");
  expect_refused_naming(with("Omega", 0.2), "Omega");  // ring speed 2
  expect_refused_naming(with("Omega", "fast"), "Omega");
  expect_refused_naming(with("bin_height", 30.0), "bin_height");  // wider than the gap
  expect_refused_naming(with("geometry", "spherical"), "geometry");
  EXPECT_NE(refusal(with("R_1", 2.0)).find("not rough"), std::string::npos);
}

TEST(CouetteSpec, ValidateRefusesAStructWithPlanarFieldsSet) {
  ExperimentSpec spec = spec_from_json(couette_spec());
  spec.L_y = 20.0;
  try {
    spec.validate();
    FAIL() << "L_y was accepted in a Couette spec";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'L_y' = 20"), std::string::npos) << error.what();
  }
  ExperimentSpec planar = spec_from_json(json{{"phi", 0.9}, {"seed", 1}, {"t_end", 100.0}});
  planar.Omega = 0.01;
  EXPECT_THROW(planar.validate(), std::invalid_argument);
}

TEST(CouetteSample, RoundTripsThroughJsonAndPlanarSamplesCarryNoneOfItsKeys) {
  Sample sample;
  sample.phi = {0.8, 0.85};
  sample.v_theta = {0.09, 0.01};
  sample.v_r = {1e-4, -2e-4};
  sample.dv_theta2 = {1e-3, 1e-5};
  sample.torque_inner = 1.5;
  sample.torque_outer = -1.25;
  sample.rotations = 0.75;
  sample.tracers = {1.0, 2.0, -3.0, 4.5};
  const Sample again = sample_from_json(sample_to_json(sample));
  EXPECT_EQ(again.v_theta, sample.v_theta);
  EXPECT_EQ(again.v_r, sample.v_r);
  EXPECT_EQ(again.dv_theta2, sample.dv_theta2);
  EXPECT_EQ(again.torque_inner, sample.torque_inner);
  EXPECT_EQ(again.torque_outer, sample.torque_outer);
  EXPECT_EQ(again.rotations, sample.rotations);
  EXPECT_EQ(again.tracers, sample.tracers);
  const json planar = sample_to_json(Sample{});
  for (const char* key :
       {"v_theta", "v_r", "dv_theta2", "torque_inner", "torque_outer", "rotations", "tracers"}) {
    EXPECT_FALSE(planar.contains(key)) << key;
  }
}

}  // namespace
}  // namespace shearflow
