#include "aggregate_projection.hpp"

#include <cstring>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "json/spec_json.hpp"
#include "sample_rows.hpp"
#include "sha256.hpp"
#include "sqlite_db.hpp"
#include "version.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

// What the projection needs to know of a job.
struct PointJob {
  std::string point_key;
  std::int64_t seed = 0;
  std::uint64_t seed_group = 0;
  double t_end = 0.0;
  bool shear_wave = false;
  bool stress_mode = false;  // a yield run: its strain is kept per job
  bool couette = false;      // geometry couette: none of the planar profiles
};

PointJob point_job(SqliteDatabase& db, const std::string& job_id) {
  auto row = db.prepare(
      "SELECT pj.point_key, pj.seed_group, pj.t_end, p.spec, pj.seed FROM point_jobs pj "
      "JOIN aggregate_points p ON p.point_key = pj.point_key WHERE pj.job_id = ?");
  row.bind_all(job_id);
  if (!row.step()) throw std::runtime_error("aggregates: job " + job_id + " has no point");
  PointJob job;
  job.point_key = row.column_text(0);
  job.seed_group = static_cast<std::uint64_t>(row.column_int(1));
  job.t_end = row.column_double(2);
  job.seed = row.column_int(4);
  // A point's spec never changes (its key is the hash of its canonical text): its
  // kind is parsed once per process, not once per batch.
  struct PointKind {
    bool shear_wave, stress_mode, couette;
  };
  static std::mutex kinds_mutex;
  static std::unordered_map<std::string, PointKind> kinds;
  std::lock_guard lock(kinds_mutex);
  auto kind = kinds.find(job.point_key);
  if (kind == kinds.end()) {
    const json spec = json::parse(row.column_text(3));
    kind = kinds
               .emplace(job.point_key, PointKind{spec.value("protocol", "shear") == "shear_wave",
                                                 spec.value("mode", "velocity") == "stress",
                                                 spec.value("geometry", "planar") == "couette"})
               .first;
  }
  job.shear_wave = kind->second.shear_wave;
  job.stress_mode = kind->second.stress_mode;
  job.couette = kind->second.couette;
  return job;
}

void add_into(std::vector<double>& sums, const std::vector<double>& values, const char* what) {
  if (sums.size() != values.size()) {
    throw std::runtime_error(std::string("aggregates: ") + what + " holds " +
                             std::to_string(sums.size()) + " values, the sample " +
                             std::to_string(values.size()));
  }
  for (std::size_t i = 0; i < values.size(); ++i) sums[i] += values[i];
}

// A yield run's strain so far (schema/0004), empty before its first samples.
analysis::YieldRun read_job_strain(SqliteDatabase& db, const std::string& job_id, double t_end) {
  analysis::YieldRun run;
  run.late_start = (1.0 - analysis::kYieldLateFraction) * t_end;
  auto row = db.prepare(
      "SELECT samples, last_time, last_strain, max_abs_strain, late_count, late_mean_time, "
      "late_mean_strain, late_m_tt, late_m_ts, late_m_ss FROM job_strains WHERE job_id = ?");
  row.bind_all(job_id);
  if (row.step()) job_strain_from_row(row, 0, run);
  return run;
}

void write_job_strain(SqliteDatabase& db, const std::string& job_id, const PointJob& job,
                      const analysis::YieldRun& run) {
  db.prepare(
        "INSERT OR REPLACE INTO job_strains (job_id, point_key, samples, last_time, last_strain, "
        "max_abs_strain, late_start, late_count, late_mean_time, late_mean_strain, late_m_tt, "
        "late_m_ts, late_m_ss) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .bind_all(job_id, job.point_key, static_cast<std::int64_t>(run.samples), run.last_time,
                run.last_strain, run.max_abs_strain, run.late_start,
                static_cast<std::int64_t>(run.late.count), run.late.mean_x, run.late.mean_y,
                run.late.m_xx, run.late.m_xy, run.late.m_yy)
      .run();
}

// One job's sums over its steady state, time >= t_end / 2 (job_steady_sums, schema/0003).
struct JobSteadySums {
  std::optional<std::vector<double>> sums;
  std::int64_t samples = 0;
  std::size_t bins = 0;

  void add(const Sample& sample, const std::vector<double>& values) {
    if (!sums) {
      sums.emplace(values.size(), 0.0);
      bins = sample.v_x.size();
    }
    add_into(*sums, values, "job_steady_sums.sums");
    ++samples;
  }
  void write(SqliteDatabase& db, const std::string& job_id, const std::string& point_key) const {
    if (!sums) return;
    db.prepare(
          "INSERT OR REPLACE INTO job_steady_sums (job_id, point_key, samples, bins, sums) "
          "VALUES (?, ?, ?, ?, ?)")
        .bind_all(job_id, point_key, samples, static_cast<std::int64_t>(bins))
        .bind_blob(5, to_blob(*sums))
        .run();
  }
};

}  // namespace

void job_strain_from_row(SqliteStatement& row, int first, analysis::YieldRun& run) {
  run.samples = static_cast<std::size_t>(row.column_int(first));
  run.last_time = row.column_double(first + 1);
  run.last_strain = row.column_double(first + 2);
  run.max_abs_strain = row.column_double(first + 3);
  run.late.count = static_cast<std::size_t>(row.column_int(first + 4));
  run.late.mean_x = row.column_double(first + 5);
  run.late.mean_y = row.column_double(first + 6);
  run.late.m_xx = row.column_double(first + 7);
  run.late.m_xy = row.column_double(first + 8);
  run.late.m_yy = row.column_double(first + 9);
}

std::vector<double> aggregate_values(const Sample& sample) {
  const std::size_t bins = sample.v_x.size();
  if (sample.v_y.size() != bins || sample.dvy2.size() != bins || sample.phi.size() != bins) {
    throw std::runtime_error("aggregates: sample " + std::to_string(sample.index) +
                             " has profiles of different lengths");
  }
  std::vector<double> values;
  values.reserve(AggregateLayout{bins}.size());
  for (const auto* profile : {&sample.v_x, &sample.v_y, &sample.dvy2, &sample.phi}) {
    values.insert(values.end(), profile->begin(), profile->end());
  }
  for (double scalar :
       {sample.shear_stress, sample.shear_stress_kinetic, sample.shear_stress_conservative,
        sample.shear_stress_damping, sample.wall_stress_top, sample.wall_stress_bottom,
        sample.top_wall_displacement, sample.strain, sample.kinetic_energy, sample.potential_energy,
        sample.contact_number}) {
    values.push_back(scalar);
  }
  if (sample.dvy2_phase.empty()) {
    values.insert(values.end(), bins + 1, 0.0);
  } else {
    if (sample.dvy2_phase.size() != bins) {
      throw std::runtime_error("aggregates: sample " + std::to_string(sample.index) +
                               " has profiles of different lengths");
    }
    values.insert(values.end(), sample.dvy2_phase.begin(), sample.dvy2_phase.end());
    values.push_back(1.0);
  }
  return values;
}

std::vector<double> padded_to_layout(std::vector<double> values, std::size_t bins) {
  const AggregateLayout layout{bins};
  if (values.size() == layout.legacy_size()) values.resize(layout.size(), 0.0);
  if (values.size() != layout.size()) {
    throw std::runtime_error("aggregates: a sums vector of " + std::to_string(values.size()) +
                             " values fits no layout of " + std::to_string(bins) + " bins");
  }
  return values;
}

ParameterPoint parameter_point(const ExperimentSpec& spec) {
  ParameterPoint point;
  point.spec = spec_to_json(spec);
  point.spec.erase("seed");
  point.spec.erase("t_end");
  point.spec.erase("end_at");  // how long a run goes, like t_end: its samples pool
  point.canonical = canonical_values(point.spec);
  point.key = content_id(point.canonical);
  return point;
}

std::vector<std::uint8_t> to_blob(std::span<const double> values) {
  std::vector<std::uint8_t> bytes(values.size() * sizeof(double));
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

std::vector<double> from_blob(const std::vector<std::uint8_t>& bytes) {
  if (bytes.size() % sizeof(double) != 0) {
    throw std::runtime_error("aggregates: a BLOB of " + std::to_string(bytes.size()) +
                             " bytes is not a vector of doubles");
  }
  std::vector<double> values(bytes.size() / sizeof(double));
  if (!values.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

const std::vector<std::string>& AggregateProjection::tables() {
  static const std::vector<std::string> tables = {
      "aggregate_points",    "point_jobs",      "aggregate_seed_samples", "aggregate_samples",
      "aggregate_vx_groups", "job_steady_sums", "job_currents",           "job_strains"};
  return tables;
}

const std::vector<std::pair<std::string, std::string>>& AggregateProjection::dump_order() {
  static const std::vector<std::pair<std::string, std::string>> order = {
      {"aggregate_points", "point_key"},
      {"point_jobs", "job_id"},
      {"aggregate_seed_samples", "point_key, seed, sample_index"},
      {"aggregate_samples", "point_key, sample_index"},
      {"aggregate_vx_groups", "point_key, sample_index"},
      {"job_steady_sums", "job_id"},
      {"job_currents", "job_id, sample_index"},
      {"job_strains", "job_id"}};
  return order;
}

void AggregateProjection::apply_job_created(SqliteDatabase& db, const std::string& job_id,
                                            const JobCreated& event) {
  const ExperimentSpec spec = spec_from_json(event.spec);
  const ParameterPoint point = parameter_point(spec);
  db.prepare("INSERT OR IGNORE INTO aggregate_points (point_key, spec, canonical) VALUES (?, ?, ?)")
      .bind_all(point.key, point.spec.dump(), point.canonical)
      .run();
  db.prepare(
        "INSERT INTO point_jobs (job_id, point_key, seed, seed_group, t_end) VALUES (?, ?, ?, ?, "
        "?)")
      .bind_all(job_id, point.key, spec.seed, spec.seed % kSeedGroups, spec.t_end)
      .run();
}

// Adds samples of seeds not yet counted at their index to the point's sums and their
// seed group's v_x sums (the statements prepared once per batch).
class PointSumsWriter {
 public:
  explicit PointSumsWriter(SqliteDatabase& db)
      : read_total(db.prepare("SELECT seeds, bins, sums, squares FROM aggregate_samples "
                              "WHERE point_key = ? AND sample_index = ?")),
        write_total(db.prepare(
            "INSERT INTO aggregate_samples "
            "(point_key, sample_index, time, seeds, bins, sums, squares) VALUES (?, ?, ?, ?, ?, ?, "
            "?) "
            "ON CONFLICT (point_key, sample_index) DO UPDATE SET seeds = excluded.seeds, "
            "sums = excluded.sums, squares = excluded.squares")),
        read_group(db.prepare("SELECT counts, sums FROM aggregate_vx_groups WHERE point_key = ? "
                              "AND sample_index = ?")),
        write_group(db.prepare(
            "INSERT INTO aggregate_vx_groups (point_key, sample_index, time, counts, sums) "
            "VALUES (?, ?, ?, ?, ?) ON CONFLICT (point_key, sample_index) DO UPDATE SET "
            "counts = excluded.counts, sums = excluded.sums")) {}

  void add(const PointJob& job, const Sample& sample, const std::vector<double>& values);

 private:
  SqliteStatement read_total, write_total, read_group, write_group;
};

void PointSumsWriter::add(const PointJob& job, const Sample& sample,
                          const std::vector<double>& values) {
  const std::size_t bins = sample.v_x.size();
  const auto index = static_cast<std::int64_t>(sample.index);
  std::vector<double> sums(values.size(), 0.0), squares(values.size(), 0.0);
  std::int64_t seeds = 0;
  read_total.bind_all(job.point_key, index);
  if (read_total.step()) {
    seeds = read_total.column_int(0);
    const auto stored_bins = static_cast<std::size_t>(read_total.column_int(1));
    sums = padded_to_layout(from_blob(read_total.column_blob(2)), stored_bins);
    squares = padded_to_layout(from_blob(read_total.column_blob(3)), stored_bins);
  }
  read_total.reset();
  add_into(sums, values, "aggregate_samples.sums");
  for (std::size_t i = 0; i < values.size(); ++i) squares[i] += values[i] * values[i];
  write_total.bind_all(job.point_key, index, sample.time, seeds + 1,
                       static_cast<std::int64_t>(bins));
  write_total.bind_blob(6, to_blob(sums)).bind_blob(7, to_blob(squares)).run();
  write_total.reset();

  std::vector<double> counts(kSeedGroups, 0.0), group_sums(kSeedGroups * bins, 0.0);
  read_group.bind_all(job.point_key, index);
  if (read_group.step()) {
    counts = from_blob(read_group.column_blob(0));
    group_sums = from_blob(read_group.column_blob(1));
  }
  read_group.reset();
  if (group_sums.size() != kSeedGroups * bins) {
    throw std::runtime_error("aggregates: v_x group sums of point " + job.point_key +
                             " do not hold " + std::to_string(bins) + " bins");
  }
  counts[job.seed_group] += 1.0;
  for (std::size_t b = 0; b < bins; ++b) group_sums[job.seed_group * bins + b] += sample.v_x[b];
  write_group.bind_all(job.point_key, index, sample.time);
  write_group.bind_blob(4, to_blob(counts)).bind_blob(5, to_blob(group_sums)).run();
  write_group.reset();
}

// Folds the new samples of one job into the sums of its point (every index, once per
// seed: see schema/0003), of its seed group (v_x), of its steady state (time >= t_end / 2)
// and, for shear-wave jobs, keeps their transverse currents; for yield runs, their strain.
void AggregateProjection::apply_samples_stored(SqliteDatabase& db, const std::string& job_id,
                                               std::span<const Sample> samples) {
  if (samples.empty()) return;
  const PointJob job = point_job(db, job_id);
  if (job.couette) return;  // the planar sums have no Couette profiles to fold

  PointSumsWriter point_sums(db);
  auto claim_seed_sample = db.prepare(
      "INSERT OR IGNORE INTO aggregate_seed_samples (point_key, seed, sample_index) VALUES (?, ?, "
      "?)");
  auto write_current = db.prepare(
      "INSERT INTO job_currents (job_id, sample_index, time, current, shear_modulus) "
      "VALUES (?, ?, ?, ?, ?)");

  JobSteadySums steady;
  {
    auto row = db.prepare("SELECT samples, bins, sums FROM job_steady_sums WHERE job_id = ?");
    row.bind_all(job_id);
    if (row.step()) {
      steady.samples = row.column_int(0);
      steady.bins = static_cast<std::size_t>(row.column_int(1));
      steady.sums = padded_to_layout(from_blob(row.column_blob(2)), steady.bins);
    }
  }

  std::optional<analysis::YieldRun> strain;
  if (job.stress_mode) strain = read_job_strain(db, job_id, job.t_end);

  for (const Sample& sample : samples) {
    if (strain) strain->add(sample.time, sample.strain);
    const std::vector<double> values = aggregate_values(sample);
    const auto index = static_cast<std::int64_t>(sample.index);

    claim_seed_sample.bind_all(job.point_key, job.seed, index).run();
    claim_seed_sample.reset();
    if (db.changes() > 0)
      point_sums.add(job, sample, values);  // else another job of the seed has it
    if (sample.time >= 0.5 * job.t_end) steady.add(sample, values);

    if (job.shear_wave) {
      write_current.bind_all(job_id, index, sample.time);
      write_current.bind_blob(4, to_blob(sample.transverse_current));
      write_current.bind(5, sample.shear_modulus).run();
      write_current.reset();
    }
  }

  if (strain) write_job_strain(db, job_id, job, *strain);
  steady.write(db, job_id, job.point_key);
}

void AggregateProjection::apply_job_extended(SqliteDatabase& db, const std::string& job_id,
                                             const JobExtended& event) {
  const double t_end = event.t_end;
  db.prepare("UPDATE point_jobs SET t_end = ? WHERE job_id = ?").bind_all(t_end, job_id).run();
  const PointJob job = point_job(db, job_id);
  if (job.couette) return;
  db.prepare("DELETE FROM job_steady_sums WHERE job_id = ?").bind_all(job_id).run();
  // A yield run's late window (the last quarter of the run) moves too.
  db.prepare("DELETE FROM job_strains WHERE job_id = ?").bind_all(job_id).run();
  std::optional<analysis::YieldRun> strain;
  if (job.stress_mode) strain = read_job_strain(db, job_id, t_end);

  // The samples stored before this event (a replay finds the later ones' rows too).
  auto count = db.prepare("SELECT samples_stored FROM jobs WHERE job_id = ?");
  count.bind_all(job_id);
  const auto stored = count.step() ? static_cast<std::uint64_t>(count.column_int(0)) : 0;
  JobSteadySums steady;
  for (const Sample& sample : stored_samples(db, job_id, 0, stored)) {
    if (strain) strain->add(sample.time, sample.strain);
    if (sample.time >= 0.5 * t_end) steady.add(sample, aggregate_values(sample));
  }
  if (strain && strain->samples > 0) write_job_strain(db, job_id, job, *strain);
  steady.write(db, job_id, job.point_key);
}

}  // namespace shearflow
