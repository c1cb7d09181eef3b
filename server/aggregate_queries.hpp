#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "analysis/seed_groups.hpp"
#include "analysis/yield_stress.hpp"

// Reads of the aggregate projections (aggregate_projection.hpp) and the selection of
// parameter points by the spec values of a query (docs/API.md, "Aggregates").
namespace shearflow {

class SqliteDatabase;

using QueryParams = std::multimap<std::string, std::string>;

// A parameter point as stored, with the state of its jobs.
struct PointSummary {
  std::string key;
  nlohmann::json spec;  // spec_to_json without seed and t_end
  std::int64_t jobs = 0;
  std::int64_t completed = 0;
  std::int64_t with_samples = 0;  // jobs with at least one stored sample
  bool in_progress = false;       // some job queued or running
};

// Sums over the seeds that reached one sample index (layout: AggregateLayout).
struct EnsembleSums {
  std::int64_t index = 0;
  double time = 0.0;
  std::int64_t seeds = 0;
  std::size_t bins = 0;
  std::vector<double> sums, squares;
};

// v_x sums per seed group at one sample index (kSeedGroups counts, kSeedGroups x bins sums).
using VxGroupSums = analysis::GroupedProfileSums;

// One job's sums over its steady-state samples (time >= t_end / 2).
struct SteadySums {
  std::string job_id;
  std::int64_t samples = 0;
  std::size_t bins = 0;
  std::vector<double> sums;
};

// One shear-wave job's sampled transverse currents.
// The ids of a sweep's jobs.
std::set<std::string> read_sweep_jobs(SqliteDatabase& db, const std::string& sweep_id);

struct CurrentSeries {
  std::string job_id;
  std::vector<double> time;
  std::vector<std::vector<double>> current;
  double shear_modulus = 0.0;
};

// A yield run's job: its seed, t_end, state and strain so far (schema/0004; `run` holds
// no samples before the job has stored any, and no stress: the point's).
struct JobStrain {
  std::string job_id;
  std::int64_t seed = 0;
  double t_end = 0.0;
  std::string state;  // to_string(JobState)
  // Completed with fewer samples than its t_end holds: its run ended once decided.
  bool ended_early = false;
  analysis::YieldRun run;
};

// Every point (of one sweep when given; NotFoundError for an unknown sweep), by key.
std::vector<PointSummary> read_points(SqliteDatabase& db, const std::optional<std::string>& sweep);
std::vector<EnsembleSums> read_ensemble(SqliteDatabase& db, const std::string& point_key);
std::vector<VxGroupSums> read_vx_groups(SqliteDatabase& db, const std::string& point_key);
std::vector<SteadySums> read_steady(SqliteDatabase& db, const std::string& point_key);
std::vector<CurrentSeries> read_currents(SqliteDatabase& db, const std::string& point_key);
// Every job of the point, by seed, the longest (t_end) of a seed first.
std::vector<JobStrain> read_job_strains(SqliteDatabase& db, const std::string& point_key);

// A query's spec values and route options.
struct PointQuery {
  nlohmann::json given = nlohmann::json::object();   // spec keys named in the query, typed
  nlohmann::json values = nlohmann::json::object();  // the spec defaults overridden by `given`
  std::map<std::string, std::string> options;        // the other (route) parameters
  bool has(const std::string& key) const { return given.contains(key); }
};

// The text of a query value (a spec key's, a route option's, or one item of a list option)
// as a finite number; throws std::invalid_argument naming the key and the text otherwise.
double parse_query_number(const std::string& key, const std::string& text);

// Parses the query: spec keys (not seed, t_end) with typed, validated values, and the
// route options named in `route_options`. Throws std::invalid_argument naming the key
// for an unknown or repeated key or a bad value. `defaults`: the spec keys a query may
// name with their defaults (the planar cell's when null; couette_point_defaults()).
PointQuery parse_point_query(const QueryParams& params, const std::set<std::string>& route_options,
                             const nlohmann::json* defaults = nullptr);

// The keys of a Couette point (spec_to_json of a Couette spec without seed and t_end)
// with their defaults.
const nlohmann::json& couette_point_defaults();

// True when every spec key of `wanted` outside `ignored` equals the point's (floats
// compared at 12 significant digits, as job ids are).
bool point_matches(const nlohmann::json& point_spec, const nlohmann::json& wanted,
                   const std::set<std::string>& ignored);

// The text of a spec value as it is compared.
std::string compared_value(const nlohmann::json& value);

}  // namespace shearflow
