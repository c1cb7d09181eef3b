#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "../sample.hpp"
#include "../spec.hpp"

namespace shearflow {

// Parses and validates a spec; unknown keys, wrong types and bad values throw
// std::invalid_argument naming the key and the value.
ExperimentSpec spec_from_json(const nlohmann::json& object);
// Every key of the spec; b_t and bulk_temperature only when not 0 (so that the specs of
// engines before them keep their canonical form and job id).
nlohmann::json spec_to_json(const ExperimentSpec& spec);
// Every spec key with its default value, those that spec_to_json omits at 0 included.
nlohmann::json spec_defaults_json();

// The text by which a float of a spec is compared and named: 12 significant digits, so
// that 0.1 + 0.2 and 0.3 name one job.
std::string quantised(double value);
// The canonical form of spec values (spec_to_json's object or a part of it): keys sorted,
// floats quantised, plus the engine version. Job, trajectory and point ids hash it.
std::string canonical_values(const nlohmann::json& values);

// The canonical form of a spec: every key, sorted, floats quantised to 12 significant
// digits, plus the engine version.
std::string canonical_spec(const ExperimentSpec& spec);

// The canonical form of the trajectory a spec names: canonical_spec without t_end, so
// that a run and its extension to a later t_end are one trajectory (one job).
std::string canonical_trajectory(const ExperimentSpec& spec);

// The spec's fields (spec_fields.hpp) as served by GET /api/v1/spec/fields:
// {"fields": [{"key", "kind": number|integer|word|numbers, "default" (null when
// required; a Couette key's in a Couette spec), "required", "trajectory", "geometry"
// (planar or couette for a key of one cell only, else null), "words" (a word's)}]}, in
// the table's order.
nlohmann::json spec_fields_to_json();

nlohmann::json sample_to_json(const Sample& sample);
Sample sample_from_json(const nlohmann::json& object);  // throws std::invalid_argument

}  // namespace shearflow
