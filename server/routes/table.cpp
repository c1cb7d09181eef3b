#include "routes/table.hpp"

#include <stdexcept>

namespace shearflow {

namespace {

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

const json& column_value(const json& values, const std::string& column) {
  const auto it = values.find(column);
  if (it == values.end()) throw std::logic_error("table: no value for column '" + column + "'");
  return *it;
}

}  // namespace

void Table::add_row(const json& values) {
  std::vector<json> row;
  row.reserve(columns_.size());
  for (const auto& column : columns_) row.push_back(column_value(values, column));
  rows_.push_back(std::move(row));
}

void Table::add_rows(const json& series, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    std::vector<json> row;
    row.reserve(columns_.size());
    for (const auto& column : columns_) {
      const json& value = column_value(series, column);
      row.push_back(value.is_array() ? value.at(i) : value);
    }
    rows_.push_back(std::move(row));
  }
}

std::string Table::csv() const {
  std::string text;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i) text += ',';
    text += columns_[i];
  }
  text += '\n';
  for (const auto& row : rows_) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) text += ',';
      text += csv_cell(row[i]);
    }
    text += '\n';
  }
  return text;
}

}  // namespace shearflow
