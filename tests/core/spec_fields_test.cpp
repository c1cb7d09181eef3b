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

TEST(SpecFields, JsonHasOneKeyPerFieldAndReadsEachBack) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 3;
  spec.omega = 1.0;  // so that either wall may be vibrated
  spec.t_end = 100.0;
  const nlohmann::json object = spec_to_json(spec);
  std::set<std::string> keys;
  for (const SpecField& field : spec_fields()) keys.insert(field.key);
  std::set<std::string> served;
  for (const auto& item : object.items()) served.insert(item.key());
  EXPECT_EQ(served, keys);
  for (const SpecField& field : spec_fields()) {
    if (field.kind != FieldKind::Word) continue;
    for (const std::string& word : field.words) {
      nlohmann::json with_word = object;
      with_word[field.key] = word;
      EXPECT_EQ(spec_to_json(spec_from_json(with_word)).at(field.key), word) << field.key;
    }
  }
}

}  // namespace
}  // namespace shearflow
