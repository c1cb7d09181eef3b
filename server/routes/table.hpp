#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

// The CSV form of an aggregate route's answer. Each column is named by the JSON key its
// values are read from, so a quantity has one name in both forms (docs/API.md).
namespace shearflow {

class Table {
 public:
  Table() = default;
  explicit Table(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  const std::vector<std::string>& columns() const { return columns_; }
  void add_column(const std::string& name) { columns_.push_back(name); }

  // One row: the value of each column's key in `values`. Throws std::logic_error when
  // `values` lacks a column (a route that serves a column it does not compute).
  void add_row(const nlohmann::json& values);
  // `count` rows from one series object: row i takes element i of an array-valued key
  // and the value itself of any other key.
  void add_rows(const nlohmann::json& series, std::size_t count);

  // RFC 4180 text: the header line, then one line per row; null is an empty cell, text
  // holding a comma, quote or newline is quoted, arrays and objects as JSON text.
  std::string csv() const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<nlohmann::json>> rows_;
};

}  // namespace shearflow
