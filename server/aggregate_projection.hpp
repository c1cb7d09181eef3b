#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "analysis/ensemble.hpp"
#include "analysis/yield_stress.hpp"
#include "job_records.hpp"
#include "sample.hpp"
#include "spec.hpp"

// The aggregate projections (schema/0002_aggregates.sql): per parameter point (a spec
// minus seed and t_end) and sample index, sums over seeds of every sampled quantity, so
// that the curves and tables of docs/API.md read a few rows instead of every sample.
namespace shearflow {

class SqliteDatabase;
class SqliteStatement;

// Jackknife groups of seeds: seed mod kSeedGroups.
inline constexpr std::size_t kSeedGroups = 10;
// The scalars of a sample, in the order they follow the profiles in a sums vector.
inline constexpr std::size_t kAggregateScalars = 11;
using AggregateScalar = analysis::ScalarQuantity;
// The profiles, each `bins` long.
using AggregateProfile = analysis::ProfileQuantity;

// Layout of a sums (or squares) vector of a sample with `bins` bins:
// [v_x | v_y | dvy2 | phi | 11 scalars | dvy2_phase | dvy2_phase samples].
// dvy2_phase is optional in a sample (older engines lack it): its part holds zeros then
// and the last entry, 1 for a sample that has it, counts the samples behind its sums.
// Vectors written before dvy2_phase end after the scalars (legacy_size); readers pad
// them with zeros (padded_to_layout), i.e. no sample with dvy2_phase.
struct AggregateLayout {
  std::size_t bins = 0;
  std::size_t legacy_size() const { return 4 * bins + kAggregateScalars; }
  std::size_t size() const { return 5 * bins + kAggregateScalars + 1; }
  std::size_t profile(AggregateProfile p) const {
    return p == AggregateProfile::VelocityFluctuationPhase ? legacy_size()
                                                           : static_cast<std::size_t>(p) * bins;
  }
  std::size_t scalar(AggregateScalar s) const { return 4 * bins + static_cast<std::size_t>(s); }
  // The entry that counts the samples behind a profile's sums, given the seeds (or
  // samples) behind the others: dvy2_phase's own count, else `all`.
  double samples_of(AggregateProfile p, const std::vector<double>& sums, double all) const {
    return p == AggregateProfile::VelocityFluctuationPhase ? sums[size() - 1] : all;
  }
};

// A sample's quantities in that layout.
std::vector<double> aggregate_values(const Sample& sample);
// A stored sums vector of `bins` bins in the current layout: a legacy one padded with
// zeros. Throws std::runtime_error for any other length.
std::vector<double> padded_to_layout(std::vector<double> values, std::size_t bins);

// A parameter point: the spec without seed and t_end, its canonical text and key.
struct ParameterPoint {
  nlohmann::json spec;    // spec_to_json without seed and t_end
  std::string canonical;  // canonical_values(spec)
  std::string key;        // content_id(canonical)
};
ParameterPoint parameter_point(const ExperimentSpec& spec);

// Doubles <-> BLOB bytes (host order; the server and its database live on one machine).
std::vector<std::uint8_t> to_blob(std::span<const double> values);
std::vector<double> from_blob(const std::vector<std::uint8_t>& bytes);

// The strain of a yield run from the 10 columns of job_strains (schema/0004) that follow
// `first` in a row: samples, last_time, last_strain, max_abs_strain, late_count, late_mean_time,
// late_mean_strain, late_m_tt, late_m_ts, late_m_ss. Leaves the run's other fields.
void job_strain_from_row(SqliteStatement& row, int first, analysis::YieldRun& run);

// Applies the events that change aggregates; called by Projector::apply in the same
// transaction as the other projections, reading only the event and projections.
class AggregateProjection {
 public:
  static const std::vector<std::string>& tables();
  // (table, key columns) in the order of Store::projection_dump.
  static const std::vector<std::pair<std::string, std::string>>& dump_order();
  static void apply_job_created(SqliteDatabase& db, const std::string& job_id,
                                const JobCreated& event);
  // The job's new samples, parsed once by the store (or read from their rows by a replay).
  static void apply_samples_stored(SqliteDatabase& db, const std::string& job_id,
                                   std::span<const Sample> samples);
  // A later t_end moves the job's steady window (time >= t_end / 2): its steady sums are
  // summed again from the samples stored so far, in index order, as a job that had the
  // later t_end from the start would have summed them.
  static void apply_job_extended(SqliteDatabase& db, const std::string& job_id,
                                 const JobExtended& event);
};

}  // namespace shearflow
