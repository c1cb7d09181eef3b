#include "sample_rows.hpp"

#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "json/spec_json.hpp"
#include "sqlite_db.hpp"

namespace shearflow {
namespace {

std::vector<Sample> read_rows(SqliteStatement& rows) {
  std::vector<Sample> samples;
  while (rows.step())
    samples.push_back(sample_from_json(nlohmann::json::parse(rows.column_text(0))));
  return samples;
}

std::int64_t clamped(std::uint64_t value) {
  return static_cast<std::int64_t>(
      std::min<std::uint64_t>(value, std::numeric_limits<std::int64_t>::max()));
}

}  // namespace

std::string sample_row_text(const Sample& sample) {
  return sample_to_json(sample).dump();
}

void insert_sample_rows(SqliteDatabase& db, const std::string& job_id,
                        std::span<const Sample> samples, std::span<const std::string_view> texts) {
  if (texts.size() != samples.size()) {
    throw std::logic_error("insert_sample_rows: " + std::to_string(texts.size()) + " texts for " +
                           std::to_string(samples.size()) + " samples");
  }
  auto insert = db.prepare(
      "INSERT INTO samples (job_id, sample_index, step, time, data) VALUES (?, ?, ?, ?, ?)");
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Sample& sample = samples[k];
    insert.bind_all(job_id, sample.index, sample.step, sample.time, texts[k]).run();
    insert.reset();
  }
}

std::vector<Sample> stored_samples(SqliteDatabase& db, const std::string& job_id,
                                   std::uint64_t first, std::uint64_t count) {
  auto rows = db.prepare(
      "SELECT data FROM samples WHERE job_id = ? AND sample_index >= ? AND sample_index < ? "
      "ORDER BY sample_index");
  rows.bind_all(job_id, clamped(first), clamped(first + count));
  std::vector<Sample> samples = read_rows(rows);
  if (samples.size() != count) {
    throw std::runtime_error("samples of job " + job_id + ": " + std::to_string(count) +
                             " from index " + std::to_string(first) + " are named by an event, " +
                             std::to_string(samples.size()) + " are stored");
  }
  return samples;
}

}  // namespace shearflow
