#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sample.hpp"

namespace shearflow {

class SqliteDatabase;

// The samples table (schema/0006): each stored sample once, as its JSON text
// (sample_to_json), keyed by job and index. Part of the log, like the events that name
// the rows (samples_stored): written with the event, never changed or cleared.

// Writes one row per sample of the job.
void insert_sample_rows(SqliteDatabase& db, const std::string& job_id,
                        std::span<const Sample> samples);

// The job's samples first .. first + count - 1, parsed; throws std::runtime_error when
// one of them is not stored.
std::vector<Sample> stored_samples(SqliteDatabase& db, const std::string& job_id,
                                   std::uint64_t first, std::uint64_t count);

}  // namespace shearflow
