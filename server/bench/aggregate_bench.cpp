// shearflow-aggregate-bench: fills a database with a sweep the paper's size (7 u x 50
// seeds x 1000 samples, synthetic relaxing profiles, through the store's real ingest
// path: lease, sample uploads, complete) and reports the latency of each aggregate
// route (median and 95th percentile over --repeats calls, in process: query, numerics
// and JSON, without the HTTP transport). Then, with --extra-seeds N, it ingests N more
// seeds of each point in a second thread while the first times tables/tl on the same
// points: the t_l table while ingest runs.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "aggregate_routes.hpp"
#include "json/spec_json.hpp"
#include "sample_upload.hpp"
#include "store.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string db;
  int seeds = 50;
  int samples = 1000;
  int repeats = 20;
  int extra_seeds = 0;
  bool keep = false;
};

Options parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("flag " + flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--db")
      options.db = value();
    else if (flag == "--seeds")
      options.seeds = std::stoi(value());
    else if (flag == "--samples")
      options.samples = std::stoi(value());
    else if (flag == "--repeats")
      options.repeats = std::stoi(value());
    else if (flag == "--extra-seeds")
      options.extra_seeds = std::stoi(value());
    else if (flag == "--keep")
      options.keep = true;
    else
      throw std::invalid_argument("unknown argument '" + flag +
                                  "' (flags: --db PATH --seeds N "
                                  "--samples N --repeats N --extra-seeds N --keep)");
  }
  if (options.db.empty()) {
    options.db = (std::filesystem::temp_directory_path() / "shearflow_aggregate_bench.db").string();
  }
  return options;
}

// Deterministic scatter in [-1, 1].
double scatter(std::uint64_t seed, std::uint64_t index, std::uint64_t slot) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull ^ (index + 1) * 0xBF58476D1CE4E5B9ull ^
                    (slot + 7) * 0x94D049BB133111EBull;
  h ^= h >> 31;
  h *= 0xD6E8FEB86653D4A1ull;
  h ^= h >> 29;
  return static_cast<double>(h % 2000001) / 1000000.0 - 1.0;
}

// A v_x profile relaxing to the linear one with tau = 20 / sqrt(u) + 50, plus scatter.
shearflow::Sample synthetic_sample(const shearflow::ExperimentSpec& spec, std::uint64_t index) {
  shearflow::Sample s;
  s.index = index;
  s.step = spec.steps_per_sample() * (index + 1);
  s.time = spec.sample_interval * static_cast<double>(index + 1);
  const int bins = spec.bin_count();
  s.bin_height = spec.L_y / bins;
  const double tau = 20.0 / std::sqrt(spec.u) + 50.0;
  for (int b = 0; b < bins; ++b) {
    const double y = (b + 0.5) / bins;
    const double bump = 0.8 * std::exp(-s.time / tau) * std::sin(3.14159 * y);
    s.v_x.push_back(spec.u * y * (1.0 - bump) * (1.0 + 0.01 * scatter(spec.seed, index, b)));
    s.v_y.push_back(1e-4 * scatter(spec.seed, index, 100 + b));
    s.dvy2.push_back(1e-4 * (1.0 + y) * (1.0 + 0.1 * scatter(spec.seed, index, 200 + b)));
    s.phi.push_back(0.9 + 0.01 * scatter(spec.seed, index, 300 + b));
  }
  s.shear_stress = 1e-3 * std::sqrt(spec.u) * (1.0 + 0.05 * scatter(spec.seed, index, 400));
  s.strain = spec.u * s.time / spec.L_y;
  s.top_wall_displacement = spec.u * s.time;
  return s;
}

// Submits the paper's sweep with `seeds` seeds (those already there are kept) and ingests
// every queued job; returns the samples per second of the ingest.
double fill(shearflow::Store& store, const Options& options, int seeds) {
  const double L_y = 72.7;
  json u = json::array();
  for (double gamma_dot : {1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2}) u.push_back(gamma_dot * L_y);
  const json sweep = {{"name", "aggregate-bench"},
                      {"base", {{"phi", 0.9}, {"t_end", 10.0 * options.samples}}},
                      {"grid", {{"u", u}}},
                      {"seeds", seeds}};
  const auto submitted = store.submit_sweep(sweep);
  std::printf("sweep %s: %lld jobs, %d samples each\n", submitted.sweep_id.c_str(),
              static_cast<long long>(submitted.created + submitted.existing), options.samples);
  // The clock runs only while the store works: the lease, the parse of each upload's
  // body (the text a worker sends) and its storage, the completion. Making up the
  // synthetic samples and writing them as text is the workers' part, timed apart.
  double store_seconds = 0.0, worker_seconds = 0.0;
  auto timed = [](double& seconds, auto&& work) {
    const auto start = Clock::now();
    auto result = work();
    seconds += std::chrono::duration<double>(Clock::now() - start).count();
    return result;
  };
  std::size_t stored = 0, jobs = 0;
  while (const auto lease = timed(store_seconds, [&] { return store.lease("bench:1"); })) {
    const shearflow::ExperimentSpec spec = shearflow::spec_from_json(lease->spec);
    const auto total = static_cast<std::uint64_t>(options.samples);
    for (std::uint64_t first = lease->samples_stored; first < total; first += 250) {
      const std::string body = timed(worker_seconds, [&] {
        json batch = json::array();
        for (std::uint64_t i = first; i < std::min(total, first + 250); ++i) {
          batch.push_back(shearflow::sample_to_json(synthetic_sample(spec, i)));
        }
        return json{{"attempt", lease->attempt}, {"samples", batch}}.dump();
      });
      // As the samples route reads a worker's upload.
      stored += static_cast<std::size_t>(timed(store_seconds, [&] {
        const auto upload = shearflow::read_sample_upload(body, 250);
        if (!upload) throw std::logic_error("the bench's upload did not take the fast path");
        return store.store_samples(lease->job_id, upload->attempt, upload->samples, upload->texts)
            .stored;
      }));
    }
    timed(store_seconds, [&] {
      store.complete(lease->job_id, lease->attempt);
      return 0;
    });
    if (++jobs % 50 == 0) {
      std::printf("  %zu jobs, %zu samples stored (%.0f samples/s)\n", jobs, stored,
                  stored / store_seconds);
      std::fflush(stdout);
    }
  }
  std::printf(
      "ingest: %zu samples in %.1f s of the store's time (%.0f samples/s, aggregates and the "
      "parse of the uploads included; making them up took the workers' part %.1f s more)\n",
      stored, store_seconds, stored / store_seconds, worker_seconds);
  return stored / store_seconds;
}

struct Timing {
  double median_ms = 0.0, p95_ms = 0.0;
  std::size_t bytes = 0;
};

Timing time_route(shearflow::Store& store, const std::string& route,
                  const shearflow::QueryParams& params, int repeats) {
  std::vector<double> ms;
  Timing timing;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    const auto answer = shearflow::answer_aggregate(store, route, params);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    timing.bytes = answer.body.size();
  }
  std::sort(ms.begin(), ms.end());
  timing.median_ms = ms[ms.size() / 2];
  timing.p95_ms =
      ms[std::min(ms.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * ms.size())) - 1)];
  return timing;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options options = parse(argc, argv);
    const bool fresh = !std::filesystem::exists(options.db);
    {
      shearflow::Store store(options.db);
      if (fresh) {
        fill(store, options, options.seeds);
      } else {
        std::printf("reusing %s (delete it to refill)\n", options.db.c_str());
      }
      const shearflow::QueryParams point = {{"phi", "0.9"}, {"b_n", "0.0375"}, {"omega", "0"}};
      auto with = [&](shearflow::QueryParams params, shearflow::QueryParams more) {
        params.insert(more.begin(), more.end());
        return params;
      };
      const std::vector<std::pair<std::string, shearflow::QueryParams>> routes = {
          {"points", {}},
          {"curves/profiles", with(point, {{"u", "0.0727"}, {"times", "520,1000,2000,10000"}})},
          {"curves/nonlinearity", point},
          {"tables/tl", point},
          {"tables/tl", with(point, {{"format", "csv"}})},
          {"tables/tl_phi", {{"u", "0.0727"}, {"b_n", "0.0375"}}},
          {"tables/tl_bn", {{"u", "0.0727"}, {"phi", "0.9"}}},
          {"tables/stress", with(point, {{"vary", "u"}})},
          {"tables/delta_t", {{"phi", "0.9"}, {"u", "0.0727"}}},
      };
      std::printf("\n%-22s %-26s %10s %10s %10s\n", "route", "query", "median ms", "p95 ms",
                  "bytes");
      for (const auto& [route, params] : routes) {
        const Timing timing = time_route(store, route, params, options.repeats);
        std::string query;
        for (const auto& [key, value] : params)
          query += (query.empty() ? "" : "&") + key + "=" + value;
        if (query.size() > 26) query = query.substr(0, 23) + "...";
        std::printf("%-22s %-26s %10.2f %10.2f %10zu\n", route.c_str(), query.c_str(),
                    timing.median_ms, timing.p95_ms, timing.bytes);
      }
      if (options.extra_seeds > 0) {
        std::printf("\ningesting %d more seeds per point while timing tables/tl:\n",
                    options.extra_seeds);
        std::atomic<bool> ingesting{true};
        std::thread ingest([&] {
          fill(store, options, options.seeds + options.extra_seeds);
          ingesting = false;
        });
        std::vector<double> ms;
        while (ingesting) {
          const auto start = Clock::now();
          shearflow::answer_aggregate(store, "tables/tl", point);
          ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        }
        ingest.join();
        std::sort(ms.begin(), ms.end());
        if (!ms.empty()) {
          const std::size_t p95 =
              std::min(ms.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * ms.size())) - 1);
          std::printf(
              "tables/tl during ingest: %zu calls, median %.2f ms, p95 %.2f ms, max %.2f ms\n",
              ms.size(), ms[ms.size() / 2], ms[p95], ms.back());
        }
      }
    }
    if (!options.keep) {
      for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(options.db + suffix);
    }
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "shearflow-aggregate-bench: %s\n", error.what());
    return 1;
  }
}
