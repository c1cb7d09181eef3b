#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "../sample.hpp"
#include "../spec.hpp"

namespace shearflow {

// Parses and validates a spec; unknown keys, wrong types and bad values throw
// std::invalid_argument naming the key and the value.
ExperimentSpec spec_from_json(const nlohmann::json& object);
nlohmann::json spec_to_json(const ExperimentSpec& spec);

// The canonical form of a spec: every key, sorted, floats quantised to 12 significant
// digits, plus the engine version.
std::string canonical_spec(const ExperimentSpec& spec);

// The canonical form of the trajectory a spec names: canonical_spec without t_end, so
// that a run and its extension to a later t_end are one trajectory (one job).
std::string canonical_trajectory(const ExperimentSpec& spec);

nlohmann::json sample_to_json(const Sample& sample);
Sample sample_from_json(const nlohmann::json& object);  // throws std::invalid_argument

}  // namespace shearflow
