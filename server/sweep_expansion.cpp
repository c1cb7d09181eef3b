#include "sweep_expansion.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

#include "json/spec_json.hpp"
#include "sha256.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxSeeds = 100000;
constexpr std::size_t kMaxNameLength = 200;

// The spec keys a grid may vary: every key of the spec except the seed.
const std::set<std::string>& grid_keys() {
  static const std::set<std::string> keys = [] {
    std::set<std::string> names;
    const json defaults = spec_defaults_json();  // named: items() must not outlive it
    for (const auto& item : defaults.items()) names.insert(item.key());
    // The Couette cell's keys too; spec_from_json refuses a key the point's geometry lacks.
    ExperimentSpec couette;
    couette.geometry = Geometry::Couette;
    const json couette_keys = spec_to_json(couette);
    for (const auto& item : couette_keys.items()) names.insert(item.key());
    names.erase("seed");
    return names;
  }();
  return keys;
}

std::string read_name(const json& request) {
  if (!request.contains("name")) throw std::invalid_argument("sweep: 'name' is required");
  const json& name = request.at("name");
  if (!name.is_string() || name.get<std::string>().empty() ||
      name.get<std::string>().size() > kMaxNameLength) {
    throw std::invalid_argument("sweep: 'name' = " + name.dump() +
                                " must be a non-empty string of at most 200 characters");
  }
  return name.get<std::string>();
}

std::uint64_t read_seed_value(const json& value, const std::string& field) {
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_integer() && value.get<std::int64_t>() >= 0) {
    return static_cast<std::uint64_t>(value.get<std::int64_t>());
  }
  throw std::invalid_argument("sweep: '" + field + "' = " + value.dump() +
                              " must be a non-negative integer");
}

std::vector<std::uint64_t> read_seeds(const json& request, const json& base) {
  if (!request.contains("seeds")) {
    if (!base.contains("seed")) {
      throw std::invalid_argument(
          "sweep: 'seeds' is required (an integer N for seeds 1..N, or "
          "a list), unless 'base' has a 'seed'");
    }
    return {read_seed_value(base.at("seed"), "base.seed")};
  }
  if (base.contains("seed")) {
    throw std::invalid_argument(
        "sweep: give either 'seeds' or 'base.seed', not both (base.seed = " +
        base.at("seed").dump() + ")");
  }
  const json& seeds = request.at("seeds");
  std::vector<std::uint64_t> list;
  if (seeds.is_number()) {
    if (!seeds.is_number_integer() || seeds.get<std::int64_t>() < 1 ||
        seeds.get<std::int64_t>() > static_cast<std::int64_t>(kMaxSeeds)) {
      throw std::invalid_argument("sweep: 'seeds' = " + seeds.dump() +
                                  " must be an integer in [1, 100000] or a list of seeds");
    }
    for (std::int64_t seed = 1; seed <= seeds.get<std::int64_t>(); ++seed) {
      list.push_back(static_cast<std::uint64_t>(seed));
    }
    return list;
  }
  if (!seeds.is_array() || seeds.empty() || seeds.size() > kMaxSeeds) {
    throw std::invalid_argument("sweep: 'seeds' = " + seeds.dump().substr(0, 200) +
                                " must be an integer N >= 1 or a non-empty list of seeds");
  }
  std::set<std::uint64_t> seen;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const std::uint64_t seed = read_seed_value(seeds[i], "seeds[" + std::to_string(i) + "]");
    if (!seen.insert(seed).second) {
      throw std::invalid_argument("sweep: 'seeds[" + std::to_string(i) +
                                  "]' = " + std::to_string(seed) + " appears twice");
    }
    list.push_back(seed);
  }
  return list;
}

// One grid object, validated; `where` names it in errors ("grid" or "grid[k]").
void check_grid(const json& grid, const std::string& where) {
  if (!grid.is_object()) {
    throw std::invalid_argument("sweep: '" + where + "' = " + grid.dump().substr(0, 200) +
                                " must be an object of spec key -> list of values");
  }
  for (const auto& item : grid.items()) {
    if (item.key() == "seed") {
      throw std::invalid_argument("sweep: '" + where + ".seed' is not allowed; use 'seeds'");
    }
    if (!grid_keys().count(item.key())) {
      throw std::invalid_argument("sweep: '" + where + "." + item.key() +
                                  "' is not a spec key (value " +
                                  item.value().dump().substr(0, 200) + ")");
    }
    if (!item.value().is_array() || item.value().empty()) {
      throw std::invalid_argument("sweep: '" + where + "." + item.key() +
                                  "' = " + item.value().dump().substr(0, 200) +
                                  " must be a non-empty list of values");
    }
  }
}

// The request's grids: one object, or a non-empty list of them (a union of grids,
// e.g. each with the t_end its points need).
std::vector<json> read_grids(const json& request) {
  if (!request.contains("grid")) return {json::object()};
  const json& grid = request.at("grid");
  if (!grid.is_array()) {
    check_grid(grid, "grid");
    return {grid};
  }
  if (grid.empty()) {
    throw std::invalid_argument("sweep: 'grid' = [] must be an object or a non-empty list");
  }
  std::vector<json> grids;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    check_grid(grid[k], "grid[" + std::to_string(k) + "]");
    grids.push_back(grid[k]);
  }
  return grids;
}

// The points of one grid object (its cartesian product; every list is non-empty),
// saturated past the job limit instead of overflowing.
std::size_t point_count(const json& grid) {
  std::size_t points = 1;
  for (const auto& item : grid.items()) {
    const std::size_t values = item.value().size();
    if (points > (kMaxJobsPerSweep + 1) / values) return kMaxJobsPerSweep + 1;
    points *= values;
  }
  return points;
}

}  // namespace

std::size_t requested_job_count(const json& request) {
  if (!request.is_object()) return 0;
  std::size_t seeds = 1;
  if (request.contains("seeds")) {
    const json& value = request.at("seeds");
    if (value.is_number_unsigned()) {
      seeds = value.get<std::uint64_t>() > kMaxSeeds ? kMaxSeeds + 1 : value.get<std::size_t>();
    } else if (value.is_array()) {
      seeds = value.size();
    } else {
      return 0;
    }
  }
  if (!request.contains("grid")) return seeds;
  const json& grid = request.at("grid");
  if (!grid.is_object() && !grid.is_array()) return 0;
  // One grid object, or each of a list (their union).
  const json grids = grid.is_object() ? json::array({grid}) : grid;
  std::size_t jobs = 0;
  for (const json& one : grids) {
    if (!one.is_object()) return 0;
    for (const auto& item : one.items()) {
      if (!item.value().is_array() || item.value().empty()) return 0;
    }
    // point_count saturates past the limit, and seeds <= kMaxSeeds + 1: no overflow.
    jobs = std::min(jobs + seeds * point_count(one), kMaxJobsPerSweep + 1);
  }
  return jobs;
}

std::string job_id_for(const std::string& trajectory) {
  return content_id(trajectory);
}

ExpandedSweep expand_sweep(const json& request) {
  if (!request.is_object()) {
    throw std::invalid_argument("sweep: body must be a JSON object, got " +
                                request.dump().substr(0, 200));
  }
  for (const auto& item : request.items()) {
    static const std::set<std::string> allowed = {"name", "base", "grid", "seeds"};
    if (!allowed.count(item.key())) {
      throw std::invalid_argument("sweep: unknown key '" + item.key() + "' (value " +
                                  item.value().dump().substr(0, 200) + ")");
    }
  }
  ExpandedSweep sweep;
  sweep.name = read_name(request);
  if (!request.contains("base")) throw std::invalid_argument("sweep: 'base' (a spec) is required");
  const json& base = request.at("base");
  if (!base.is_object()) {
    throw std::invalid_argument("sweep: 'base' = " + base.dump().substr(0, 200) +
                                " must be a spec object");
  }
  const std::vector<json> grids = read_grids(request);
  const std::vector<std::uint64_t> seeds = read_seeds(request, base);

  std::size_t points = 0;
  for (const json& grid : grids)
    points = std::min(points + point_count(grid), kMaxJobsPerSweep + 1);
  if (points * seeds.size() > kMaxJobsPerSweep) {
    throw LimitExceededError("sweep: grid times seeds exceeds the limit of " +
                             std::to_string(kMaxJobsPerSweep) + " jobs");
  }

  json base_without_seed = base;
  base_without_seed.erase("seed");
  // A single grid is stored as the object it is, so that its sweep keeps its id.
  const json stored_grid = request.contains("grid") ? request.at("grid") : json::object();
  sweep.request = json{{"base", base_without_seed}, {"grid", stored_grid}, {"seeds", seeds}};
  sweep.id = content_id(json{{"name", sweep.name}, {"request", sweep.request}}.dump());

  // Every grid's points, in order (the last key of each varies fastest).
  std::vector<json> point_values;
  for (const json& grid : grids) {
    std::vector<std::string> keys;
    for (const auto& item : grid.items()) keys.push_back(item.key());
    for (std::size_t point = 0; point < point_count(grid); ++point) {
      json values = json::object();
      std::size_t rest = point;
      for (std::size_t k = keys.size(); k-- > 0;) {
        const json& list = grid.at(keys[k]);
        values[keys[k]] = list[rest % list.size()];
        rest /= list.size();
      }
      point_values.push_back(std::move(values));
    }
  }
  std::map<std::string, std::size_t> position_of_id;
  for (std::uint64_t seed : seeds) {
    for (const json& values : point_values) {
      json spec_json = base_without_seed;
      for (const auto& item : values.items()) spec_json[item.key()] = item.value();
      spec_json["seed"] = seed;
      SweepJob job;
      try {
        job.spec = spec_from_json(spec_json);
      } catch (const std::invalid_argument& error) {
        throw std::invalid_argument("sweep: grid point " + values.dump() + " seed " +
                                    std::to_string(seed) + ": " + error.what());
      } catch (const nlohmann::json::exception& error) {
        throw std::invalid_argument("sweep: grid point " + values.dump() + " seed " +
                                    std::to_string(seed) + ": " + error.what());
      }
      job.canonical = canonical_spec(job.spec);
      job.trajectory = canonical_trajectory(job.spec);
      job.id = job_id_for(job.trajectory);
      const auto [seen, is_new] = position_of_id.try_emplace(job.id, sweep.jobs.size());
      if (is_new) {
        sweep.jobs.push_back(std::move(job));
      } else if (job.spec.t_end > sweep.jobs[seen->second].spec.t_end) {
        sweep.jobs[seen->second] = std::move(job);
      }
    }
  }
  return sweep;
}

}  // namespace shearflow
