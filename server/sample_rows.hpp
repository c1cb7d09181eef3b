#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sample.hpp"

namespace shearflow {

class SqliteDatabase;

// The samples table (schema/0006): each stored sample once, as its JSON text (the
// upload's own text of it, minified, when read_sample_upload took the upload; else
// sample_to_json's; both read back as the same values), keyed by job and index. Part of the log,
// like the events that name the rows (samples_stored): written with the event, never changed or
// cleared.

// The text of a sample's row, sample_to_json(sample).dump(): made by the caller, before
// the command that stores it, so that the writer thread only copies it.
std::string sample_row_text(const Sample& sample);

// Writes one row per sample of the job, texts[k] being sample_row_text(samples[k]).
void insert_sample_rows(SqliteDatabase& db, const std::string& job_id,
                        std::span<const Sample> samples, std::span<const std::string_view> texts);

// The job's samples first .. first + count - 1, parsed; throws std::runtime_error when
// one of them is not stored.
std::vector<Sample> stored_samples(SqliteDatabase& db, const std::string& job_id,
                                   std::uint64_t first, std::uint64_t count);

}  // namespace shearflow
