#pragma once

#include <string>
#include <vector>

#include "job_records.hpp"

namespace shearflow {

class SqliteDatabase;

// Applies one event to the projections (sweeps, sweep_jobs, jobs, latest_checkpoints,
// and the aggregates of aggregate_projection.hpp), switching on its type. The only code
// that writes projections: live commands and --rebuild-projections both go through
// apply(), so a rebuild equals the live state. It reads nothing but the event, the rows
// its event names (samples, sample_rows.hpp) and the projections, never the clock.
class Projector {
 public:
  // The projection tables, in the order they are cleared and compared.
  static const std::vector<std::string>& projection_tables();

  // Deletes every projection row (the schema stays).
  static void clear(SqliteDatabase& db);

  // Throws std::runtime_error for an event that names no job where it needs one.
  static void apply(SqliteDatabase& db, const Event& event);
};

}  // namespace shearflow
