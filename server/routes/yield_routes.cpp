#include <algorithm>
#include <limits>
#include <utility>

#include "aggregate_projection.hpp"
#include "analysis/seed_groups.hpp"
#include "analysis/yield_stress.hpp"
#include "job_records.hpp"
#include "routes/routes.hpp"
#include "store.hpp"

namespace shearflow {

using nlohmann::json;
namespace an = analysis;

namespace {

struct YieldSeries {
  PointSummary point;
  double stress = 0.0;
  std::vector<double> time, strain;  // ensemble mean strain against time
  std::int64_t seeds = 0;
  an::StressOutcome outcome;  // from each seed's own strain
};

struct YieldData {
  std::vector<YieldSeries> series;
  an::YieldStressEstimate estimate;
};

// The yield runs of a query: the static system at the same phi, damping and geometry,
// unvibrated (Fig. 11 compares vibrated systems with the static system's sigma_0).
json yield_wanted(const PointQuery& query) {
  json wanted = query.values;
  static const json unvibrated = parameter_point(ExperimentSpec{}).spec;
  for (const char* key : {"vibrated_wall", "omega", "amplitude"}) wanted[key] = unvibrated.at(key);
  wanted["mode"] = "stress";
  wanted["u"] = 0.0;
  return wanted;
}

// One run per seed of the point: its longest job (finished when that job completed),
// and the largest |strain| over all its jobs (they share one trajectory).
std::vector<an::YieldRun> seed_runs(const std::vector<JobStrain>& jobs, double stress) {
  std::vector<an::YieldRun> runs;
  for (const auto& job : jobs) {  // by seed, the longest first
    if (!runs.empty() && runs.back().seed == job.seed) {
      runs.back().max_abs_strain = std::max(runs.back().max_abs_strain, job.run.max_abs_strain);
      continue;
    }
    an::YieldRun run = job.run;
    run.stress = stress;
    run.finished = job.state == to_string(JobState::Completed);
    run.ended_early = job.ended_early;
    runs.push_back(std::move(run));
  }
  return runs;
}

// The seeds whose runs ended once decided (spec end_at decided), as the classifier read
// them: one that stopped holds its final strain after its end (its strain stayed within
// 5e-3 over the last 2000 time units, RunEndRule); the mean of the others alone would
// jump there. One that flowed ends the curve: past its end the mean would lose it.
struct EndedSeeds {
  double first_flowed = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, double>> rested;  // (end time, final strain)
};

EndedSeeds ended_seeds(const std::vector<an::YieldRun>& runs, const an::StressOutcome& outcome) {
  EndedSeeds ended;
  for (std::size_t i = 0; i < runs.size(); ++i) {  // outcome.seeds follows runs
    const an::YieldRun& run = runs[i];
    if (!run.finished || !run.ended_early) continue;
    if (outcome.seeds[i].outcome == an::YieldOutcome::Stopped) {
      ended.rested.emplace_back(run.last_time, run.last_strain);
    } else if (outcome.seeds[i].outcome == an::YieldOutcome::Flows) {
      ended.first_flowed = std::min(ended.first_flowed, run.last_time);
    }
  }
  return ended;
}

YieldData yield_data(Store& store, const std::vector<PointSummary>& all, const json& wanted) {
  YieldData data;
  std::vector<an::StressOutcome> outcomes;
  for (const auto& point : select_points(all, wanted, {"stress"}, "stress")) {
    YieldSeries series;
    series.point = point;
    series.stress = point.spec.at("stress").get<double>();
    const auto rows = store.read([&](SqliteDatabase& db) { return read_ensemble(db, point.key); });
    // A stress nobody runs or ran (its jobs cancelled before a sample) is not an open one.
    if (rows.empty() && !point.in_progress) continue;
    const auto jobs =
        store.read([&](SqliteDatabase& db) { return read_job_strains(db, point.key); });
    const std::vector<an::YieldRun> runs = seed_runs(jobs, series.stress);
    series.outcome = an::classify_stress(series.stress, runs);
    const EndedSeeds ended = ended_seeds(runs, series.outcome);
    for (const auto& row : rows) {
      if (row.time > ended.first_flowed) continue;
      const AggregateLayout layout{row.bins};
      double sum = row.sums[layout.scalar(AggregateScalar::Strain)];
      auto seeds = row.seeds;
      for (const auto& [time, strain] : ended.rested) {
        if (row.time <= time) continue;
        sum += strain;
        ++seeds;
      }
      series.time.push_back(row.time);
      series.strain.push_back(an::mean_from_sums(sum, static_cast<double>(seeds)));
      series.seeds = std::max(series.seeds, seeds);
    }
    outcomes.push_back(series.outcome);
    data.series.push_back(std::move(series));
  }
  data.estimate = an::yield_stress(outcomes);
  return data;
}

// sigma_0, its bracket and the stresses left open, as every route that serves sigma_0 shows them.
void put_yield_estimate(json& body, const an::YieldStressEstimate& estimate) {
  body["sigma_0"] = number(estimate.sigma_0);
  body["largest_stopped"] = number(estimate.largest_stopped);
  body["smallest_flowed"] = number(estimate.smallest_flowed);
  body["open_stresses"] = estimate.open_stresses;
  body["consistent"] = estimate.consistent;
}

}  // namespace

// Steady shear stress (virial and at the walls) along u or omega, with the static
// system's sigma_0 (Figs. 10, 11).
Answer stress_route(Store& store, const PointQuery& query) {
  require_key(query, "phi");
  const std::string vary = option_word(query, "vary", "u", {"u", "omega"});
  const std::set<std::string> varied = varied_keys(query, vary);
  const auto all = all_points(store);
  const auto points = select_points(all, query.values, varied, vary);
  if (points.empty()) no_match(query.values, varied);
  const bool with_wall = varied.contains("vibrated_wall");
  const YieldData yield = yield_data(store, all, yield_wanted(query));

  Answer answer;
  answer.body["vary"] = vary;
  put_yield_estimate(answer.body, yield.estimate);
  answer.body["rows"] = json::array();
  answer.table = Table({vary});
  if (with_wall) answer.table.add_column("vibrated_wall");
  for (const char* column : {"stress", "stress_error", "seeds", "in_progress", "sigma_0",
                             "wall_stress", "wall_stress_error"}) {
    answer.table.add_column(column);
  }
  Summary summary;
  for (const auto& point : points) {
    const SteadyEstimate steady = steady_of(store, point);
    json entry = {{vary, point.spec.at(vary)}};
    if (with_wall) entry["vibrated_wall"] = point.spec.at("vibrated_wall");
    entry["stress"] = number(steady.stress.mean);
    entry["stress_error"] = number(steady.stress.standard_error);
    entry["wall_stress"] = number(steady.wall_stress.mean);
    entry["wall_stress_error"] = number(steady.wall_stress.standard_error);
    entry["seeds"] = steady.seeds;
    entry["in_progress"] = point.in_progress;
    json row = entry;
    row["sigma_0"] = answer.body["sigma_0"];  // the CSV repeats the body's sigma_0
    answer.table.add_row(row);
    answer.body["rows"].push_back(std::move(entry));
    summary.add(static_cast<std::int64_t>(steady.seeds), point.in_progress);
  }
  summary.put(answer.body);
  return answer;
}

// Ensemble strain against time per applied stress, each stress's outcome and sigma_0.
Answer strain_route(Store& store, const PointQuery& query) {
  require_key(query, "phi");
  json wanted = query.values;
  if (!query.has("mode")) wanted["mode"] = "stress";
  const YieldData yield = yield_data(store, all_points(store), wanted);
  if (yield.series.empty()) no_match(wanted, {"stress"});
  Answer answer;
  put_yield_estimate(answer.body, yield.estimate);
  const an::YieldCriterion criterion;
  answer.body["criterion"] = {{"strain_threshold", criterion.strain_threshold},
                              {"late_fraction", an::kYieldLateFraction},
                              {"horizon", criterion.horizon},
                              {"min_late_samples", criterion.min_late_samples}};
  const RunEndRule run_end;
  answer.body["run_end"] = {{"flow_strain", run_end.flow_strain},
                            {"rest_window", run_end.rest_window},
                            {"rest_strain", run_end.rest_strain}};
  answer.body["series"] = json::array();
  answer.table = Table({"stress", "seeds", "outcome", "time", "strain", "flows_seeds",
                        "stopped_seeds", "undecided_seeds"});
  Summary summary;
  for (const auto& series : yield.series) {
    const an::StressOutcome& outcome = series.outcome;
    json seed_outcomes = json::array();
    for (const auto& seed : outcome.seeds) {
      seed_outcomes.push_back({{"seed", seed.seed},
                               {"outcome", an::to_string(seed.outcome)},
                               {"final_strain", number(seed.final_strain)},
                               {"late_strain_rate", number(seed.late_strain_rate)},
                               {"rate_bound", number(seed.rate_bound)},
                               {"flow_rate_bound", number(seed.flow_rate_bound)},
                               {"ended_early", seed.ended_early}});
    }
    const json entry = {{"stress", series.stress},
                        {"key", series.point.key},
                        {"seeds", series.seeds},
                        {"in_progress", series.point.in_progress},
                        {"time", series.time},
                        {"strain", numbers(series.strain)},
                        {"outcome", an::to_string(outcome.outcome)},
                        {"flows_seeds", outcome.flows},
                        {"stopped_seeds", outcome.stopped},
                        {"undecided_seeds", outcome.undecided},
                        {"seed_outcomes", std::move(seed_outcomes)}};
    answer.table.add_rows(entry, series.time.size());
    answer.body["series"].push_back(entry);
    summary.add(series.seeds, series.point.in_progress);
  }
  summary.put(answer.body);
  return answer;
}

}  // namespace shearflow
