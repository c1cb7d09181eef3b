#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "spec.hpp"

// The keys of an ExperimentSpec, one row each (spec_fields.cpp): spec JSON
// (core/json/spec_json.cpp), checkpoints (checkpoint.cpp), same_trajectory and the
// dashboard's form (GET /api/v1/spec/fields) iterate this table. Adding a key is a
// member in ExperimentSpec, a row in the table, and its semantics (validate(), the
// simulation).
namespace shearflow {

enum class FieldKind {
  Number,   // a double
  Integer,  // a non-negative integer (std::uint64_t)
  Word,     // one of a list of words (an enum class)
};

struct SpecField {
  const char* key = "";
  FieldKind kind = FieldKind::Number;
  bool required = false;   // no default: the submitter must give it
  bool trajectory = true;  // part of what a checkpoint continues (all but t_end)
  // Number / Integer: the member.
  double ExperimentSpec::*number = nullptr;
  std::uint64_t ExperimentSpec::*integer = nullptr;
  // Word: the allowed words, in the order of the enum's values (a checkpoint stores the
  // position), the spec's word, and the setter (throws std::invalid_argument naming the
  // key for another word).
  std::vector<std::string> words;
  std::string (*word)(const ExperimentSpec&) = nullptr;
  void (*set_word)(ExperimentSpec&, const std::string&) = nullptr;
};

// Every key, in the order of spec JSON and of a checkpoint's spec.
const std::vector<SpecField>& spec_fields();
// The row of `key`; nullptr for an unknown key.
const SpecField* find_spec_field(const std::string& key);

}  // namespace shearflow
