#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "analysis/couette_profiles.hpp"
#include "configuration_route.hpp"
#include "routes/routes.hpp"
#include "sqlite_db.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;
namespace an = analysis;

// The comma-separated numbers of option `key` (e.g. rotations=2,6,19).
std::vector<double> option_list(const PointQuery& query, const std::string& key,
                                const std::vector<double>& fallback) {
  const auto it = query.options.find(key);
  if (it == query.options.end()) return fallback;
  std::vector<double> values;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = it->second.find(',', start);
    values.push_back(parse_query_number(key, it->second.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return values;
}

// The rotation windows of a query: `windows=20-80,60-80` (the default, the paper's), or
// one window from `from_rotation` (default 0) to `to_rotation` (default: every sample).
std::vector<an::RotationWindow> rotation_windows(const PointQuery& query) {
  const bool one = query.options.contains("from_rotation") || query.options.contains("to_rotation");
  if (one && query.options.contains("windows")) {
    throw std::invalid_argument(
        "query 'windows' cannot be given with 'from_rotation' or 'to_rotation'");
  }
  std::vector<an::RotationWindow> windows;
  if (one) {
    windows.push_back({option_number(query, "from_rotation", 0.0),
                       option_number(query, "to_rotation", std::numeric_limits<double>::max())});
  } else if (query.options.contains("windows")) {
    const std::string& text = query.options.at("windows");
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = text.find(',', start);
      const std::string item = text.substr(start, comma - start);
      const std::size_t dash = item.find('-', 1);
      if (dash == std::string::npos) {
        throw std::invalid_argument("query 'windows' = \"" + text.substr(0, 60) +
                                    "\" must be FROM-TO rotation pairs, e.g. 20-80,60-80");
      }
      windows.push_back({parse_query_number("windows", item.substr(0, dash)),
                         parse_query_number("windows", item.substr(dash + 1))});
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } else {
    windows = an::default_rotation_windows();
  }
  for (const auto& window : windows) {
    if (!(window.to_rotation >= window.from_rotation) || window.from_rotation < 0.0) {
      throw std::invalid_argument("query rotation window " + std::to_string(window.from_rotation) +
                                  "-" + std::to_string(window.to_rotation) +
                                  " must have 0 <= from <= to");
    }
  }
  return windows;
}

an::BandOptions band_options(const PointQuery& query) {
  an::BandOptions options;
  options.fraction = option_number(query, "band_fraction", options.fraction);
  options.fit_floor = option_number(query, "fit_floor", options.fit_floor);
  for (const auto& [key, value] :
       {std::pair{"band_fraction", options.fraction}, std::pair{"fit_floor", options.fit_floor}}) {
    if (!(value > 0.0 && value < 1.0)) {
      throw std::invalid_argument(std::string("query '") + key + "' = " + std::to_string(value) +
                                  " must be in (0, 1)");
    }
  }
  return options;
}

// phi and Omega select a Couette point; neither has a default worth matching.
void require_keys(const PointQuery& query, const std::string& varied) {
  for (const char* key : {"phi", "Omega"}) {
    if (key != varied && !query.has(key)) {
      throw std::invalid_argument(std::string("query '") + key + "' is required");
    }
  }
}

// ---------------------------------------------------------------------------------
// Points and their samples

// The Couette points matching the query outside `varied`, ordered by `order_key`.
std::vector<PointSummary> couette_points(Store& store, const PointQuery& query,
                                         const std::set<std::string>& varied,
                                         const std::string& order_key) {
  const json& wanted = query.values;  // geometry couette among the defaults
  std::vector<PointSummary> chosen;
  for (auto& point : store.read([](SqliteDatabase& db) { return read_points(db, std::nullopt); })) {
    if (point_matches(point.spec, wanted, varied)) chosen.push_back(std::move(point));
  }
  if (chosen.empty()) {
    json asked = wanted;
    std::string any;
    for (const auto& key : varied) {
      asked.erase(key);
      any += (any.empty() ? "" : ", ") + key;
    }
    throw NotFoundError("no Couette point matches " + asked.dump() +
                        (any.empty() ? "" : " (any " + any + ")") +
                        "; GET /api/v1/points lists the points");
  }
  if (!order_key.empty()) {
    std::stable_sort(chosen.begin(), chosen.end(), [&](const auto& a, const auto& b) {
      return a.spec.at(order_key).template get<double>() <
             b.spec.at(order_key).template get<double>();
    });
  }
  return chosen;
}

// What the Couette routes read of one stored sample (docs/API.md, "Couette samples").
struct CouetteSample {
  an::CouetteProfileSample profiles;
  double bin_width = 0.0;
  std::vector<double> tracers;  // x0, y0, x1, y1, ... about the centre
};

// One seed of a point: its longest job's samples (a seed run twice, e.g. extended, is
// one trajectory).
struct CouetteSeed {
  std::string job_id;
  std::int64_t seed = 0;
  std::vector<CouetteSample> samples;
};

// The job of each seed of the point (its longest), by seed.
std::vector<std::pair<std::string, std::int64_t>> couette_seed_jobs(Store& store,
                                                                    const PointSummary& point) {
  return store.read([&](SqliteDatabase& db) {
    auto rows = db.prepare(
        "SELECT pj.job_id, j.seed, j.samples_stored FROM point_jobs pj "
        "JOIN jobs j ON j.job_id = pj.job_id WHERE pj.point_key = ? "
        "ORDER BY j.seed, j.samples_stored DESC, pj.job_id");
    rows.bind_all(point.key);
    std::vector<std::pair<std::string, std::int64_t>> ids;
    std::set<std::int64_t> seen;
    while (rows.step()) {
      const std::int64_t seed = rows.column_int(1);
      if (seen.insert(seed).second) ids.emplace_back(rows.column_text(0), seed);
    }
    return ids;
  });
}

// Every seed of the point, by seed. Reads and decodes every stored sample of the point's
// jobs: O(samples x bins) per request.
std::vector<CouetteSeed> couette_seeds(Store& store, const PointSummary& point) {
  std::vector<CouetteSeed> seeds;
  for (const auto& [job_id, seed] : couette_seed_jobs(store, point)) {
    CouetteSeed entry{job_id, seed, {}};
    for (const auto& text :
         store.job_samples(job_id, 0, std::numeric_limits<std::uint64_t>::max())) {
      const json o = json::parse(text);
      CouetteSample sample;
      sample.profiles.rotations = o.at("rotations").get<double>();
      sample.profiles.v_theta = o.at("v_theta").get<std::vector<double>>();
      sample.profiles.dv_theta2 = o.at("dv_theta2").get<std::vector<double>>();
      sample.profiles.phi = o.at("phi").get<std::vector<double>>();
      sample.bin_width = o.at("bin_height").get<double>();
      if (o.contains("tracers")) sample.tracers = o.at("tracers").get<std::vector<double>>();
      entry.samples.push_back(std::move(sample));
    }
    if (!entry.samples.empty()) seeds.push_back(std::move(entry));
  }
  return seeds;
}

// The profiles of one point over each window.
struct CouettePoint {
  double omega = 0.0, r_1 = 0.0, r_2 = 0.0, ring_speed = 0.0, bin_width = 0.0;
  std::vector<double> radius, distance;  // bin centres, and their distance from R_1
  std::size_t seeds = 0;
  double rotations_reached = 0.0;  // the smallest over seeds of the last sample's
  std::vector<an::CouetteWindowProfiles> windows;
};

CouettePoint couette_point(Store& store, const PointSummary& point,
                           const std::vector<an::RotationWindow>& windows,
                           const an::BandOptions& options) {
  CouettePoint result;
  result.omega = point.spec.at("Omega").get<double>();
  result.r_1 = point.spec.at("R_1").get<double>();
  result.r_2 = point.spec.at("R_2").get<double>();
  result.ring_speed = result.omega * result.r_1;
  const std::vector<CouetteSeed> seeds = couette_seeds(store, point);
  result.seeds = seeds.size();
  if (seeds.empty()) return result;
  const CouetteSample& first = seeds.front().samples.front();
  result.bin_width = first.bin_width;
  for (std::size_t b = 0; b < first.profiles.v_theta.size(); ++b) {
    result.distance.push_back((static_cast<double>(b) + 0.5) * result.bin_width);
    result.radius.push_back(result.r_1 + result.distance.back());
  }
  std::vector<std::vector<an::CouetteProfileSample>> profiles;
  result.rotations_reached = std::numeric_limits<double>::max();
  for (const auto& seed : seeds) {
    std::vector<an::CouetteProfileSample> samples;
    for (const auto& sample : seed.samples) samples.push_back(sample.profiles);
    result.rotations_reached = std::min(result.rotations_reached, samples.back().rotations);
    profiles.push_back(std::move(samples));
  }
  for (const auto& window : windows) {
    an::RotationWindow used = window;
    if (used.to_rotation == std::numeric_limits<double>::max()) {
      used.to_rotation = 0.0;
      for (const auto& seed : profiles)
        used.to_rotation = std::max(used.to_rotation, seed.back().rotations);
    }
    result.windows.push_back(
        an::couette_window_profiles(profiles, used, result.distance, result.ring_speed, options));
  }
  return result;
}

json profile_json(const std::vector<double>& values) {
  json list = json::array();
  for (double v : values) list.push_back(number(v));
  return list;
}

json window_json(const an::CouetteWindowProfiles& w, std::size_t bins) {
  auto profile = [bins](const an::ProfileEstimate& p, bool error) {
    if (p.mean.size() != bins) return json(std::vector<json>(bins, nullptr));
    return profile_json(error ? p.standard_error : p.mean);
  };
  return json{{"from_rotation", w.window.from_rotation},
              {"to_rotation", w.window.to_rotation},
              {"seeds", w.seeds},
              {"v_theta_over_ring", profile(w.v_theta_over_ring, false)},
              {"v_theta_over_ring_error", profile(w.v_theta_over_ring, true)},
              {"dv_theta2", profile(w.dv_theta2, false)},
              {"dv_theta2_error", profile(w.dv_theta2, true)},
              {"phi", profile(w.phi, false)},
              {"phi_error", profile(w.phi, true)},
              {"band_width", number(w.band_width.mean)},
              {"band_width_error", number(w.band_width.standard_error)},
              {"band_seeds", w.band_width.count},
              {"decay_length", number(w.decay_length.mean)},
              {"decay_length_error", number(w.decay_length.standard_error)},
              {"decay_seeds", w.decay_length.count}};
}

// ---------------------------------------------------------------------------------
// Routes

}  // namespace

const std::set<std::string> kCouetteProfileOptions = {
    "format", "windows", "from_rotation", "to_rotation", "band_fraction", "fit_floor"};

Answer couette_route(Store& store, const PointQuery& query) {
  require_keys(query, "");
  const auto windows = rotation_windows(query);
  const an::BandOptions options = band_options(query);
  auto points = couette_points(store, query, {}, "");
  // Points that differ only in sample_interval: the one with most seeds.
  std::stable_sort(points.begin(), points.end(),
                   [](const auto& a, const auto& b) { return a.with_samples > b.with_samples; });
  const PointSummary& point = points.front();
  const CouettePoint c = couette_point(store, point, windows, options);

  Answer answer;
  answer.body = {{"point", point.spec},
                 {"key", point.key},
                 {"seeds", c.seeds},
                 {"in_progress", point.in_progress},
                 {"Omega", c.omega},
                 {"R_1", c.r_1},
                 {"R_2", c.r_2},
                 {"ring_speed", c.ring_speed},
                 {"bin_width", c.bin_width},
                 {"rotations_reached", c.seeds ? number(c.rotations_reached) : json(nullptr)},
                 {"band_fraction", options.fraction},
                 {"fit_floor", options.fit_floor},
                 {"r", c.radius},
                 {"distance", c.distance},
                 {"windows", json::array()}};
  answer.table =
      Table({"from_rotation", "to_rotation", "seeds", "r", "distance", "v_theta_over_ring",
             "v_theta_over_ring_error", "dv_theta2", "dv_theta2_error", "phi", "phi_error"});
  for (const auto& w : c.windows) {
    json entry = window_json(w, c.radius.size());
    json rows = entry;
    rows["r"] = c.radius;
    rows["distance"] = c.distance;
    answer.table.add_rows(rows, c.radius.size());
    answer.body["windows"].push_back(std::move(entry));
  }
  return answer;
}

Answer couette_band_route(Store& store, const PointQuery& query) {
  const auto windows = rotation_windows(query);
  const an::BandOptions band = band_options(query);
  const auto vary_it = query.options.find("vary");
  const std::string vary = vary_it == query.options.end() ? "Omega" : vary_it->second;
  if (vary != "Omega" && vary != "phi" && vary != "b_n" && vary != "R_1" && vary != "R_2") {
    throw std::invalid_argument("query 'vary' = \"" + vary.substr(0, 60) +
                                "\" must be one of Omega|phi|b_n|R_1|R_2");
  }
  require_keys(query, vary);
  const auto points = couette_points(store, query, {vary}, vary);

  Answer answer;
  answer.body = {{"vary", vary},
                 {"band_fraction", band.fraction},
                 {"fit_floor", band.fit_floor},
                 {"rows", json::array()}};
  answer.table = Table({vary, "from_rotation", "to_rotation", "seeds", "band_width",
                        "band_width_error", "band_seeds", "decay_length", "decay_length_error",
                        "decay_seeds", "ring_speed", "rotations_reached", "in_progress"});
  std::size_t fewest = std::numeric_limits<std::size_t>::max();
  bool in_progress = false;
  for (const auto& point : points) {
    const CouettePoint c = couette_point(store, point, windows, band);
    for (const auto& w : c.windows) {
      json entry = window_json(w, c.radius.size());
      json row_json = {{vary, point.spec.at(vary)},
                       {"key", point.key},
                       {"from_rotation", w.window.from_rotation},
                       {"to_rotation", w.window.to_rotation},
                       {"seeds", w.seeds},
                       {"band_width", entry["band_width"]},
                       {"band_width_error", entry["band_width_error"]},
                       {"band_seeds", entry["band_seeds"]},
                       {"decay_length", entry["decay_length"]},
                       {"decay_length_error", entry["decay_length_error"]},
                       {"decay_seeds", entry["decay_seeds"]},
                       {"ring_speed", c.ring_speed},
                       {"rotations_reached", c.seeds ? number(c.rotations_reached) : json(nullptr)},
                       {"in_progress", point.in_progress}};
      answer.table.add_row(row_json);
      answer.body["rows"].push_back(std::move(row_json));
      fewest = std::min(fewest, w.seeds);
    }
    in_progress = in_progress || point.in_progress;
  }
  answer.body["seeds"] = fewest == std::numeric_limits<std::size_t>::max() ? 0 : fewest;
  answer.body["in_progress"] = in_progress;
  return answer;
}

namespace {

// The sample of `samples` whose rotations are nearest `rotations`.
const CouetteSample& nearest(const std::vector<CouetteSample>& samples, double rotations) {
  return *std::min_element(samples.begin(), samples.end(), [&](const auto& a, const auto& b) {
    return std::abs(a.profiles.rotations - rotations) < std::abs(b.profiles.rotations - rotations);
  });
}

// The tracers' paths: at most this many points each (every k-th sample, the last kept).
constexpr std::size_t kPathPoints = 2000;

}  // namespace

Answer couette_tracers_route(Store& store, const PointQuery& query) {
  require_keys(query, "");
  const std::vector<double> asked = option_list(query, "rotations", {2.0, 6.0, 19.0});
  auto points = couette_points(store, query, {}, "");
  std::stable_sort(points.begin(), points.end(),
                   [](const auto& a, const auto& b) { return a.with_samples > b.with_samples; });
  const PointSummary& point = points.front();
  std::vector<CouetteSeed> seeds = couette_seeds(store, point);
  if (query.options.contains("job")) {
    const std::string& job = query.options.at("job");
    std::erase_if(seeds, [&](const auto& s) { return s.job_id != job; });
    if (seeds.empty()) {
      throw NotFoundError("job '" + job.substr(0, 40) + "' is no seed with samples of point " +
                          point.spec.dump());
    }
  }
  Answer answer;
  answer.body = {{"point", point.spec},
                 {"key", point.key},
                 {"seeds", seeds.size()},
                 {"in_progress", point.in_progress},
                 {"R_1", point.spec.at("R_1")},
                 {"R_2", point.spec.at("R_2")},
                 {"Omega", point.spec.at("Omega")},
                 {"rotations", asked},
                 {"series", json::array()}};
  answer.table =
      Table({"kind", "seed", "job_id", "tracer", "asked_rotations", "rotations", "x", "y"});
  for (const auto& seed : seeds) {
    const std::size_t tracers = seed.samples.back().tracers.size() / 2;
    json series = {
        {"job_id", seed.job_id},      {"seed", seed.seed},
        {"tracers", tracers},         {"rotations_reached", seed.samples.back().profiles.rotations},
        {"snapshots", json::array()}, {"paths", json::array()}};
    for (double rotations : asked) {
      // A snapshot the run has not reached yet is left out.
      if (rotations > seed.samples.back().profiles.rotations) continue;
      const CouetteSample& s = nearest(seed.samples, rotations);
      series["snapshots"].push_back({{"asked_rotations", rotations},
                                     {"rotations", s.profiles.rotations},
                                     {"tracers", s.tracers}});
      for (std::size_t k = 0; 2 * k + 1 < s.tracers.size(); ++k) {
        answer.table.add_row({{"kind", "snapshot"},
                              {"seed", seed.seed},
                              {"job_id", seed.job_id},
                              {"tracer", k},
                              {"asked_rotations", rotations},
                              {"rotations", s.profiles.rotations},
                              {"x", s.tracers[2 * k]},
                              {"y", s.tracers[2 * k + 1]}});
      }
    }
    const std::size_t stride =
        std::max<std::size_t>(1, (seed.samples.size() + kPathPoints - 1) / kPathPoints);
    for (std::size_t k = 0; k < tracers; ++k) {
      json rotations = json::array(), x = json::array(), y = json::array();
      for (std::size_t i = 0; i < seed.samples.size(); ++i) {
        if (i % stride != 0 && i + 1 != seed.samples.size()) continue;
        const CouetteSample& s = seed.samples[i];
        if (s.tracers.size() < 2 * k + 2) continue;
        rotations.push_back(s.profiles.rotations);
        x.push_back(s.tracers[2 * k]);
        y.push_back(s.tracers[2 * k + 1]);
        answer.table.add_row({{"kind", "path"},
                              {"seed", seed.seed},
                              {"job_id", seed.job_id},
                              {"tracer", k},
                              {"asked_rotations", nullptr},
                              {"rotations", s.profiles.rotations},
                              {"x", s.tracers[2 * k]},
                              {"y", s.tracers[2 * k + 1]}});
      }
      series["paths"].push_back({{"tracer", k}, {"rotations", rotations}, {"x", x}, {"y", y}});
    }
    answer.body["series"].push_back(std::move(series));
  }
  return answer;
}

Answer couette_configuration_route(Store& store, const PointQuery& query) {
  require_keys(query, "");
  auto points = couette_points(store, query, {}, "");
  std::stable_sort(points.begin(), points.end(),
                   [](const auto& a, const auto& b) { return a.with_samples > b.with_samples; });
  const PointSummary& point = points.front();
  const auto jobs = couette_seed_jobs(store, point);
  const auto job_it = query.options.find("job");
  // The asked job, else the first seed's job with a checkpoint.
  std::optional<std::vector<std::uint8_t>> bytes;
  std::string job_id;
  std::int64_t seed = 0;
  for (const auto& [id, id_seed] : jobs) {
    if (job_it != query.options.end() && id != job_it->second) continue;
    bytes = store.latest_checkpoint(id);
    job_id = id;
    seed = id_seed;
    if (bytes) break;
  }
  if (job_it != query.options.end() && job_id.empty()) {
    throw NotFoundError("job '" + job_it->second.substr(0, 40) + "' is no seed of Couette point " +
                        point.spec.dump());
  }
  if (!bytes && job_it != query.options.end()) {
    throw NotFoundError("job '" + job_id + "' of Couette point " + point.spec.dump() +
                        " has no checkpoint yet");
  }
  if (!bytes) {
    throw NotFoundError("no job of Couette point " + point.spec.dump() + " has a checkpoint yet");
  }
  const json configuration = configuration_json(job_id, std::span<const std::uint8_t>(*bytes));

  Answer answer;
  answer.body = {{"point", point.spec},
                 {"key", point.key},
                 {"seeds", jobs.size()},
                 {"in_progress", point.in_progress},
                 {"seed", seed}};
  answer.body.update(configuration);
  const json& particles = configuration.at("particles");
  const std::size_t count = particles.at("x").size();
  // Each particle's tracer number (its place in `tracers`), null if it is none.
  std::vector<json> tracer(count, nullptr), id(count);
  for (std::size_t i = 0; i < count; ++i) id[i] = i;
  const auto tracer_ids = configuration.at("tracers").get<std::vector<std::int64_t>>();
  for (std::size_t k = 0; k < tracer_ids.size(); ++k)
    tracer.at(static_cast<std::size_t>(tracer_ids[k])) = k;
  json rows = particles;
  rows["id"] = id;
  rows["tracer"] = tracer;
  rows["job_id"] = job_id;
  rows["seed"] = seed;
  rows["step"] = configuration.at("step");
  rows["rotations"] = configuration.at("rotations");
  answer.table = Table(
      {"job_id", "seed", "step", "rotations", "id", "role", "tracer", "x", "y", "d", "v_x", "v_y"});
  answer.table.add_rows(rows, count);
  return answer;
}

}  // namespace shearflow
