#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/glass_table.hpp"
#include "json/spec_json.hpp"
#include "routes/routes.hpp"
#include "sqlite_db.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;
namespace an = analysis;

// A job's glass samples as parsed, kept while its stored sample count is unchanged:
// parsing is most of a request's cost (about 5 kB of JSON per sample), and a completed
// job's samples never change.
struct CachedRun {
  std::uint64_t samples = 0;
  an::GlassRun run;
};

an::GlassRun parsed_run(Store& store, const std::string& job_id, std::int64_t seed) {
  static std::mutex mutex;
  static std::map<std::string, CachedRun> cache;
  const std::uint64_t stored = store.job(job_id).samples_stored;
  {
    std::lock_guard lock(mutex);
    const auto it = cache.find(job_id);
    if (it != cache.end() && it->second.samples == stored) return it->second.run;
  }
  const std::vector<std::string> texts = store.job_samples(job_id, 0, stored);
  an::GlassRun run;
  run.seed = seed;
  for (const std::string& text : texts) {
    Sample sample = sample_from_json(json::parse(text));
    if (!sample.glass) continue;
    run.time.push_back(sample.time);
    run.glass.push_back(std::move(*sample.glass));
  }
  std::lock_guard lock(mutex);
  cache[job_id] = {stored, run};
  return run;
}

// One seed's run of the point: the longest job of each seed (read_job_strains' order).
std::vector<an::GlassRun> runs_of(Store& store, const std::string& point_key,
                                  const std::optional<std::string>& sweep) {
  const auto jobs = store.read([&](SqliteDatabase& db) { return read_job_strains(db, point_key); });
  std::set<std::string> in_sweep;
  if (sweep) {
    in_sweep = store.read([&](SqliteDatabase& db) { return read_sweep_jobs(db, *sweep); });
  }
  std::vector<an::GlassRun> runs;
  std::set<std::int64_t> seen;
  for (const auto& job : jobs) {
    if (sweep && !in_sweep.contains(job.job_id)) continue;
    if (!seen.insert(job.seed).second) continue;
    an::GlassRun run = parsed_run(store, job.job_id, job.seed);
    if (!run.glass.empty()) runs.push_back(std::move(run));
  }
  return runs;
}

}  // namespace

// tau(T) of the glass points matching the query, each with its Vogel-Fulcher fit and T_g.
Answer tg_route(Store& store, const PointQuery& query) {
  std::optional<std::string> sweep;
  if (query.options.contains("sweep")) sweep = query.options.at("sweep");
  json wanted = query.given;
  wanted["protocol"] = "glass";
  std::vector<PointSummary> points;
  for (auto& point : store.read([&](SqliteDatabase& db) { return read_points(db, sweep); })) {
    if (point_matches(point.spec, wanted, {})) points.push_back(std::move(point));
  }
  if (points.empty()) {
    throw NotFoundError("no glass point matches " + wanted.dump() +
                        "; GET /api/v1/points lists the points");
  }

  Answer answer;
  answer.table = Table({"T",
                        "tau",
                        "tau_error",
                        "seeds",
                        "samples",
                        "k_0",
                        "S_k0",
                        "k_shell",
                        "tau_self",
                        "tau_self_error",
                        "tau_self_plain",
                        "equilibrated",
                        "tau_0",
                        "tau_0_error",
                        "A",
                        "A_error",
                        "T_0",
                        "T_0_error",
                        "T_g",
                        "T_g_error",
                        "phi",
                        "key"});
  json& body = answer.body;
  body = {{"rows", json::array()},
          {"fits", json::array()},
          {"T_g_convention",
           "T_g: the T where the Vogel-Fulcher fit of tau(T) reaches 100 tau of the "
           "hottest equilibrated temperature"}};
  std::size_t fewest_seeds = SIZE_MAX;
  bool in_progress = false;
  for (const auto& point : points) {
    const double sample_interval = point.spec.at("sample_interval").get<double>();
    const double equilibration_time = point.spec.at("equilibration_time").get<double>();
    const auto runs = runs_of(store, point.key, sweep);
    const auto rows = an::glass_relaxation_table(runs, sample_interval, equilibration_time);
    const an::VogelFulcherFit fit = an::fit_glass_table(rows);
    const an::FitTemperature tau_multiple = an::glass_tau_multiple_temperature(rows, fit);
    const json fit_json = {{"key", point.key},
                           {"phi", point.spec.at("phi")},
                           {"L_y", point.spec.at("L_y")},
                           {"aspect", point.spec.at("aspect")},
                           {"tau_0", number(fit.tau_0)},
                           {"tau_0_error", number(fit.tau_0_error)},
                           {"A", number(fit.A)},
                           {"A_error", number(fit.A_error)},
                           {"T_0", number(fit.T_0)},
                           {"T_0_error", number(fit.T_0_error)},
                           {"T_g", number(tau_multiple.T)},
                           {"T_g_error", number(tau_multiple.T_error)},
                           {"chi_square", number(fit.chi_square)},
                           {"points", fit.points},
                           {"seeds", runs.size()},
                           {"in_progress", point.in_progress}};
    body["fits"].push_back(fit_json);
    fewest_seeds = std::min(fewest_seeds, runs.size());
    in_progress = in_progress || point.in_progress;
    for (const auto& row : rows) {
      json correlation = json::array();
      for (double c : row.correlation) correlation.push_back(number(c));
      json entry = {{"T", row.T},
                    {"tau", number(row.tau)},
                    {"tau_error", number(row.tau_error)},
                    {"seeds", row.seeds},
                    {"samples", row.samples},
                    {"k_0", number(row.k_0)},
                    {"S_k0", number(row.S_k0)},
                    {"k_shell", number(row.k_shell)},
                    {"tau_self", number(row.tau_self)},
                    {"tau_self_error", number(row.tau_self_error)},
                    {"tau_self_plain", number(row.tau_self_plain)},
                    {"equilibrated", row.equilibrated},
                    {"tau_0", fit_json.at("tau_0")},
                    {"tau_0_error", fit_json.at("tau_0_error")},
                    {"A", fit_json.at("A")},
                    {"A_error", fit_json.at("A_error")},
                    {"T_0", fit_json.at("T_0")},
                    {"T_0_error", fit_json.at("T_0_error")},
                    {"T_g", fit_json.at("T_g")},
                    {"T_g_error", fit_json.at("T_g_error")},
                    {"phi", point.spec.at("phi")},
                    {"key", point.key}};
      answer.table.add_row(entry);
      entry["lag_time"] = sample_interval;
      entry["C"] = std::move(correlation);
      body["rows"].push_back(std::move(entry));
    }
  }
  body["seeds"] = fewest_seeds;
  body["in_progress"] = in_progress;
  body["T_g"] = body["fits"][0].at("T_g");
  body["T_g_error"] = body["fits"][0].at("T_g_error");
  return answer;
}

}  // namespace shearflow
