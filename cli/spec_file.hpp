#pragma once

#include <fstream>
#include <stdexcept>
#include <string>

#include "json/spec_json.hpp"

namespace shearflow::cli {

// Reads and validates a spec JSON file; errors name the file and the problem.
inline ExperimentSpec read_spec_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read spec file '" + path + "'");
  nlohmann::json object;
  try {
    object = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& error) {
    throw std::invalid_argument(path + ": malformed JSON: " + error.what());
  }
  try {
    return spec_from_json(object);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(path + ": " + error.what());
  }
}

}  // namespace shearflow::cli
