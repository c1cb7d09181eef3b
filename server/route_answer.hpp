#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace shearflow {

// An aggregate route's answer: a JSON body and the same as CSV rows.
struct Answer {
  nlohmann::json body = nlohmann::json::object();
  std::vector<std::string> header;
  std::vector<std::vector<nlohmann::json>> rows;
};

// One CSV cell: null empty, booleans as words, numbers as JSON writes them, text
// quoted when it holds a comma, a quote or a newline.
std::string csv_cell(const nlohmann::json& value);
// The header line and one line per row.
std::string csv_text(const Answer& answer);

}  // namespace shearflow
