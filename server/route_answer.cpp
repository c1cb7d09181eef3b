#include "route_answer.hpp"

namespace shearflow {

using nlohmann::json;

std::string csv_cell(const json& value) {
  if (value.is_null()) return "";
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number()) return value.dump();
  std::string text = value.is_string() ? value.get<std::string>() : value.dump();
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string csv_text(const Answer& answer) {
  std::string text;
  for (std::size_t i = 0; i < answer.header.size(); ++i) {
    if (i) text += ',';
    text += answer.header[i];
  }
  text += '\n';
  for (const auto& row : answer.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) text += ',';
      text += csv_cell(row[i]);
    }
    text += '\n';
  }
  return text;
}

}  // namespace shearflow
