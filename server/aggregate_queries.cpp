#include "aggregate_queries.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "aggregate_projection.hpp"
#include "job_records.hpp"
#include "json/spec_json.hpp"
#include "spec.hpp"
#include "spec_fields.hpp"
#include "sqlite_db.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

// The spec keys a query may name, with their defaults.
const json& default_point_values() {
  static const json defaults = [] {
    json values = spec_defaults_json();
    values.erase("seed");
    values.erase("t_end");
    return values;
  }();
  return defaults;
}

std::string parse_word(const std::string& key, const std::string& text) {
  try {
    if (key == "vibrated_wall") return to_string(parse_vibrated_wall(text));
    if (key == "mode") return to_string(parse_drive_mode(text));
    if (key == "protocol") return to_string(parse_protocol(text));
    if (key == "geometry") return to_string(parse_geometry(text));
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument("query '" + key + "' = \"" + text.substr(0, 60) +
                                "\": " + error.what());
  }
  throw std::invalid_argument("query '" + key + "' is not a word-valued spec key");
}

}  // namespace

double parse_query_number(const std::string& key, const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || !std::isfinite(value)) {
    throw std::invalid_argument("query '" + key + "' = \"" + text.substr(0, 60) +
                                "\" must be a finite number");
  }
  return value;
}

std::string compared_value(const json& value) {
  if (value.is_number_float()) return quantised(value.get<double>());
  return value.dump();
}

const json& couette_point_defaults() {
  static const json defaults = [] {
    ExperimentSpec spec;
    spec.geometry = Geometry::Couette;
    spec.R_1 = kCouetteDefaultR1;
    spec.R_2 = kCouetteDefaultR2;
    json values = spec_to_json(spec);
    // The keys spec JSON leaves out at 0 that a Couette spec may set (b_t): at 0, so that
    // a query without b_t selects the frictionless points only, as in the planar cell.
    for (const SpecField& field : spec_fields()) {
      const bool couette = !field.geometry || *field.geometry == Geometry::Couette;
      if (field.kind == FieldKind::Number && field.omitted_at_default && couette) {
        values[field.key] = spec.*field.number;
      }
    }
    values.erase("seed");
    values.erase("t_end");
    return values;
  }();
  return defaults;
}

PointQuery parse_point_query(const QueryParams& params, const std::set<std::string>& route_options,
                             const json* defaults) {
  const json& default_values = defaults ? *defaults : default_point_values();
  PointQuery query;
  query.values = default_values;
  for (const auto& [key, text] : params) {
    if (params.count(key) > 1) throw std::invalid_argument("query '" + key + "' is given twice");
    if (route_options.contains(key)) {
      query.options[key] = text;
      continue;
    }
    if (key == "seed" || key == "t_end") {
      throw std::invalid_argument("query '" + key +
                                  "' cannot select a parameter point (the seeds are averaged)");
    }
    if (!default_values.contains(key)) {
      std::string allowed;
      for (const auto& item : default_values.items()) allowed += " " + item.key();
      for (const auto& option : route_options) allowed += " " + option;
      throw std::invalid_argument("query '" + key +
                                  "' is not a spec key nor an option of this "
                                  "route; allowed:" +
                                  allowed);
    }
    const json& default_value = default_values.at(key);
    const json value = default_value.is_string() ? json(parse_word(key, text))
                                                 : json(parse_query_number(key, text));
    query.given[key] = value;
    query.values[key] = value;
  }
  // How often samples are taken, or observations made, does not make another
  // experiment: unless the query names it, any sample_interval (observation_interval)
  // matches.
  if (!query.has("sample_interval")) query.values.erase("sample_interval");
  if (!query.has("observation_interval")) query.values.erase("observation_interval");
  return query;
}

bool point_matches(const json& point_spec, const json& wanted,
                   const std::set<std::string>& ignored) {
  for (const auto& item : wanted.items()) {
    if (ignored.contains(item.key())) continue;
    if (!point_spec.contains(item.key())) {
      // A key that spec_to_json leaves out at its default (b_t, bulk_temperature).
      const json& defaults = default_point_values();
      if (!defaults.contains(item.key()) ||
          compared_value(defaults.at(item.key())) != compared_value(item.value())) {
        return false;
      }
      continue;
    }
    if (compared_value(point_spec.at(item.key())) != compared_value(item.value())) return false;
  }
  return true;
}

std::vector<PointSummary> read_points(SqliteDatabase& db, const std::optional<std::string>& sweep) {
  if (sweep) {
    auto exists = db.prepare("SELECT 1 FROM sweeps WHERE sweep_id = ?");
    exists.bind_all(*sweep);
    if (!exists.step()) throw NotFoundError("sweep '" + *sweep + "' does not exist");
  }
  const std::string sql =
      std::string(
          "SELECT p.point_key, p.spec, COUNT(*), SUM(j.state = 'completed'), "
          "SUM(j.samples_stored > 0), SUM(j.state IN ('queued', 'running')) "
          "FROM aggregate_points p JOIN point_jobs pj ON pj.point_key = p.point_key "
          "JOIN jobs j ON j.job_id = pj.job_id ") +
      (sweep ? "WHERE pj.job_id IN (SELECT job_id FROM sweep_jobs WHERE sweep_id = ?) " : "") +
      "GROUP BY p.point_key ORDER BY p.point_key";
  auto rows = db.prepare(sql);
  if (sweep) rows.bind_all(*sweep);
  std::vector<PointSummary> points;
  while (rows.step()) {
    PointSummary point;
    point.key = rows.column_text(0);
    // A point's stored spec leaves out the keys spec_to_json omits at 0: every key of
    // its geometry's defaults, overwritten by the point's own.
    const json stored = json::parse(rows.column_text(1));
    const bool couette = stored.value("geometry", std::string("planar")) == "couette";
    point.spec = couette ? couette_point_defaults() : default_point_values();
    point.spec.update(stored);
    point.jobs = rows.column_int(2);
    point.completed = rows.column_int(3);
    point.with_samples = rows.column_int(4);
    point.in_progress = rows.column_int(5) > 0;
    points.push_back(std::move(point));
  }
  return points;
}

std::vector<EnsembleSums> read_ensemble(SqliteDatabase& db, const std::string& point_key) {
  auto rows = db.prepare(
      "SELECT sample_index, time, seeds, bins, sums, squares FROM aggregate_samples "
      "WHERE point_key = ? ORDER BY sample_index");
  rows.bind_all(point_key);
  std::vector<EnsembleSums> result;
  while (rows.step()) {
    EnsembleSums row;
    row.index = rows.column_int(0);
    row.time = rows.column_double(1);
    row.seeds = rows.column_int(2);
    row.bins = static_cast<std::size_t>(rows.column_int(3));
    row.sums = padded_to_layout(from_blob(rows.column_blob(4)), row.bins);
    row.squares = padded_to_layout(from_blob(rows.column_blob(5)), row.bins);
    result.push_back(std::move(row));
  }
  return result;
}

std::vector<VxGroupSums> read_vx_groups(SqliteDatabase& db, const std::string& point_key) {
  auto rows = db.prepare(
      "SELECT sample_index, time, counts, sums FROM aggregate_vx_groups WHERE point_key = ? "
      "ORDER BY sample_index");
  rows.bind_all(point_key);
  std::vector<VxGroupSums> result;
  while (rows.step()) {
    VxGroupSums row;
    row.index = rows.column_int(0);
    row.time = rows.column_double(1);
    row.counts = from_blob(rows.column_blob(2));
    row.sums = from_blob(rows.column_blob(3));
    result.push_back(std::move(row));
  }
  return result;
}

std::vector<SteadySums> read_steady(SqliteDatabase& db, const std::string& point_key) {
  // One job a seed: the longest that has reached its steady state (schema/0003).
  auto rows = db.prepare(
      "SELECT s.job_id, s.samples, s.bins, s.sums FROM job_steady_sums s "
      "JOIN point_jobs pj ON pj.job_id = s.job_id WHERE s.point_key = ?1 "
      "AND s.job_id = (SELECT s2.job_id FROM job_steady_sums s2 "
      "                JOIN point_jobs pj2 ON pj2.job_id = s2.job_id "
      "                WHERE s2.point_key = ?1 AND pj2.seed = pj.seed "
      "                ORDER BY pj2.t_end DESC, s2.job_id LIMIT 1) "
      "ORDER BY s.job_id");
  rows.bind_all(point_key);
  std::vector<SteadySums> result;
  while (rows.step()) {
    SteadySums row;
    row.job_id = rows.column_text(0);
    row.samples = rows.column_int(1);
    row.bins = static_cast<std::size_t>(rows.column_int(2));
    row.sums = padded_to_layout(from_blob(rows.column_blob(3)), row.bins);
    result.push_back(std::move(row));
  }
  return result;
}

std::set<std::string> read_sweep_jobs(SqliteDatabase& db, const std::string& sweep_id) {
  auto rows = db.prepare("SELECT job_id FROM sweep_jobs WHERE sweep_id = ?");
  rows.bind_all(sweep_id);
  std::set<std::string> jobs;
  while (rows.step()) jobs.insert(rows.column_text(0));
  return jobs;
}

std::vector<CurrentSeries> read_currents(SqliteDatabase& db, const std::string& point_key) {
  auto rows = db.prepare(
      "SELECT c.job_id, c.time, c.current, c.shear_modulus FROM job_currents c "
      "JOIN point_jobs pj ON pj.job_id = c.job_id WHERE pj.point_key = ? "
      "ORDER BY c.job_id, c.sample_index");
  rows.bind_all(point_key);
  std::vector<CurrentSeries> result;
  while (rows.step()) {
    const std::string job_id = rows.column_text(0);
    if (result.empty() || result.back().job_id != job_id) result.push_back({job_id, {}, {}, 0.0});
    result.back().time.push_back(rows.column_double(1));
    result.back().current.push_back(from_blob(rows.column_blob(2)));
    result.back().shear_modulus = rows.column_double(3);
  }
  return result;
}

std::vector<JobStrain> read_job_strains(SqliteDatabase& db, const std::string& point_key) {
  auto rows = db.prepare(
      "SELECT pj.job_id, pj.seed, pj.t_end, j.state, s.samples, s.last_time, s.last_strain, "
      "s.max_abs_strain, s.late_count, s.late_mean_time, s.late_mean_strain, s.late_m_tt, "
      "s.late_m_ts, s.late_m_ss, j.samples_stored < j.samples_expected "
      "FROM point_jobs pj JOIN jobs j ON j.job_id = pj.job_id "
      "LEFT JOIN job_strains s ON s.job_id = pj.job_id WHERE pj.point_key = ? "
      "ORDER BY pj.seed, pj.t_end DESC, pj.job_id");
  rows.bind_all(point_key);
  std::vector<JobStrain> result;
  while (rows.step()) {
    JobStrain job;
    job.job_id = rows.column_text(0);
    job.seed = rows.column_int(1);
    job.t_end = rows.column_double(2);
    job.state = rows.column_text(3);
    job.ended_early = job.state == to_string(JobState::Completed) && rows.column_int(14) == 1;
    job.run.seed = job.seed;
    job.run.late_start = (1.0 - analysis::kYieldLateFraction) * job.t_end;
    if (!rows.is_null(4)) job_strain_from_row(rows, 4, job.run);
    result.push_back(std::move(job));
  }
  return result;
}

}  // namespace shearflow
