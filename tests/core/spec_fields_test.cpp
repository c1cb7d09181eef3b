#include "spec_fields.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "json/spec_json.hpp"

namespace shearflow {
namespace {

// A spec that differs from `spec` in `field` only.
ExperimentSpec changed(ExperimentSpec spec, const SpecField& field) {
  switch (field.kind) {
    case FieldKind::Number:
      spec.*field.number += 1.0;
      break;
    case FieldKind::Integer:
      spec.*field.integer += 1;
      break;
    case FieldKind::Word:
      field.set_word(spec, field.words.at(field.words.at(0) == field.word(spec) ? 1 : 0));
      break;
    case FieldKind::NumberList:
      (spec.*field.numbers).push_back(1.0);
      break;
  }
  return spec;
}

TEST(SpecFields, SameTrajectoryComparesEveryFieldButTEnd) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.t_end = 100.0;
  for (const SpecField& field : spec_fields()) {
    EXPECT_EQ(same_trajectory(spec, changed(spec, field)), !field.trajectory) << field.key;
  }
  EXPECT_FALSE(find_spec_field("t_end")->trajectory);
  EXPECT_EQ(find_spec_field("no_such_key"), nullptr);
}

TEST(SpecFields, JsonHasOneKeyPerFieldItHoldsAndReadsEachWordBack) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 3;
  spec.omega = 1.0;  // so that either wall may be vibrated
  spec.t_end = 100.0;
  const nlohmann::json object = spec_to_json(spec);
  std::set<std::string> keys;
  for (const SpecField& field : spec_fields()) {
    if (in_spec_json(field, spec)) keys.insert(field.key);
  }
  std::set<std::string> served;
  for (const auto& item : object.items()) served.insert(item.key());
  EXPECT_EQ(served, keys);
  for (const SpecField& field : spec_fields()) {
    if (field.kind != FieldKind::Word || !in_spec_json(field, spec)) continue;
    for (const std::string& word : field.words) {
      if (word == "glass") continue;  // needs its schedule (GlassSpec tests)
      nlohmann::json with_word = object;
      with_word[field.key] = word;
      EXPECT_EQ(spec_to_json(spec_from_json(with_word)).at(field.key), word) << field.key;
    }
  }
}

TEST(SpecFields, KeysAddedAfterTheFirstEngineAreLeftOutOfAnOldSpecsJson) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.t_end = 100.0;
  const nlohmann::json object = spec_to_json(spec);
  // The 16 keys of the first engine, so that its specs keep their canonical form and id.
  EXPECT_EQ(object.size(), 16u);
  for (const char* key : {"b_t", "bulk_temperature", "temperatures", "temperature_interval",
                          "equilibration_time", "geometry", "R_1", "R_2", "Omega"}) {
    EXPECT_FALSE(object.contains(key)) << key;
  }
  spec.b_t = 0.01;
  EXPECT_EQ(spec_to_json(spec).at("b_t"), 0.01);
}

TEST(SpecFields, CouetteSpecJsonHasTheCommonAndTheCouetteKeysOnly) {
  ExperimentSpec spec = spec_from_json(
      {{"geometry", "couette"}, {"phi", 0.8}, {"seed", 1}, {"t_end", 100.0}, {"Omega", 0.01}});
  EXPECT_EQ(spec.R_1, kCouetteDefaultR1);
  EXPECT_EQ(spec.R_2, kCouetteDefaultR2);
  const nlohmann::json object = spec_to_json(spec);
  std::set<std::string> served;
  for (const auto& item : object.items()) served.insert(item.key());
  const std::set<std::string> expected = {"geometry",  "phi",   "b_n", "seed",  "R_1",
                                          "R_2",       "Omega", "dt",  "t_end", "sample_interval",
                                          "bin_height"};
  EXPECT_EQ(served, expected);
  EXPECT_TRUE(same_trajectory(spec_from_json(object), spec));
  EXPECT_THROW(spec_from_json({{"phi", 0.8}, {"seed", 1}, {"t_end", 100.0}, {"R_1", 5.0}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace shearflow
