#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "spec.hpp"

// The keys of an ExperimentSpec, one row each (spec_fields.cpp): spec JSON
// (core/json/spec_json.cpp), checkpoints (checkpoint.cpp), same_trajectory and the
// dashboard's form (GET /api/v1/spec/fields) iterate this table. Adding a key is a
// member in ExperimentSpec, a row in the table, and its semantics (validate(), the
// simulation). A key added after the first engine must leave every older spec's JSON,
// canonical form and job id as they were: omitted_at_default, present or geometry say
// when spec JSON leaves it out, and checkpoint_since when checkpoints started carrying it.
namespace shearflow {

enum class FieldKind {
  Number,      // a double
  Integer,     // a non-negative integer (std::uint64_t)
  Word,        // one of a list of words (an enum class)
  NumberList,  // a list of doubles
};

struct SpecField {
  const char* key = "";
  FieldKind kind = FieldKind::Number;
  bool required = false;   // no default: the submitter must give it
  bool trajectory = true;  // part of what a checkpoint continues (all but t_end)
  // Number / Integer / NumberList: the member.
  double ExperimentSpec::*number = nullptr;
  std::uint64_t ExperimentSpec::*integer = nullptr;
  std::vector<double> ExperimentSpec::*numbers = nullptr;
  // Word: the allowed words, in the order of the enum's values (a checkpoint stores the
  // position), the spec's word, and the setter (throws std::invalid_argument naming the
  // key for another word).
  std::vector<std::string> words;
  std::string (*word)(const ExperimentSpec&) = nullptr;
  void (*set_word)(ExperimentSpec&, const std::string&) = nullptr;

  // The geometry whose cell the key describes (unset: both). In a spec of the other
  // geometry it means nothing: spec JSON refuses it and leaves it out.
  std::optional<Geometry> geometry;
  // Spec JSON leaves the key out while it holds its default (the engines before it).
  bool omitted_at_default = false;
  // When set, spec JSON has the key only in the specs where this holds (and validate()
  // refuses a value elsewhere), and checkpoints carry it only for those.
  bool (*present)(const ExperimentSpec&) = nullptr;
  // The first checkpoint format version that carries the field (older ones read its
  // default).
  std::uint32_t checkpoint_since = 1;
};

// Every key, in the order of a checkpoint's spec.
const std::vector<SpecField>& spec_fields();
// The row of `key`; nullptr for an unknown key.
const SpecField* find_spec_field(const std::string& key);

// Whether spec JSON (and so the canonical form and the job id) of `spec` has the key.
bool in_spec_json(const SpecField& field, const ExperimentSpec& spec);
// Whether a checkpoint of format `version` carries the field for `spec` (for reading,
// the spec as read so far: `present` looks only at fields before it).
bool in_checkpoint(const SpecField& field, const ExperimentSpec& spec, std::uint32_t version);
// Whether the field holds its default (ExperimentSpec{}'s) in `spec`.
bool at_default(const SpecField& field, const ExperimentSpec& spec);

}  // namespace shearflow
