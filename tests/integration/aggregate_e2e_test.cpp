// End to end: a small real sweep through shearflow-server and shearflow-worker
// processes; the t_l table, the Delta(t) curves and the steady stress the server serves
// equal those computed offline with core/analysis from the job samples it serves.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/ensemble.hpp"
#include "analysis/nonlinearity.hpp"
#include "analysis/power_law_fit.hpp"
#include "cluster.hpp"
#include "json/spec_json.hpp"
#include "sample.hpp"

namespace shearflow::testing {
namespace {

using nlohmann::json;

const std::vector<double> kU = {0.182, 0.364, 0.727, 1.0};
constexpr int kSeeds = 3;
constexpr double kSmoothing = 0.3;  // the server's default smoothing of the profiles before t_l
constexpr double kThreshold = 0.3;  // the tiny cell's profiles are noisy: a reachable threshold
const std::string kPoint = "phi=0.9&L_y=12&aspect=1";

bool all_completed(const Cluster& cluster) {
  const auto jobs = cluster.jobs();
  return !jobs.empty() && std::all_of(jobs.begin(), jobs.end(), [](const json& job) {
    return job.at("state") == "completed";
  });
}

// The ensemble v_x profile averaged over the samples with time in t (1 +- width / 2).
std::vector<double> window_mean(const std::vector<analysis::EnsembleSample>& ensemble, double t,
                                double width) {
  std::vector<double> mean;
  int count = 0;
  for (const auto& e : ensemble) {
    if (e.time < t - 0.5 * width * t || e.time > t + 0.5 * width * t) continue;
    if (mean.empty()) mean.assign(e.v_x.mean.size(), 0.0);
    for (std::size_t b = 0; b < mean.size(); ++b) mean[b] += e.v_x.mean[b];
    ++count;
  }
  for (double& v : mean) v /= count;
  return mean;
}

double jackknife_error(const std::vector<double>& x) {
  if (x.size() < 2) return NAN;
  double mean = 0.0, squares = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  for (double v : x) squares += (v - mean) * (v - mean);
  const double g = static_cast<double>(x.size());
  return std::sqrt((g - 1.0) / g * squares);
}

void expect_same(const json& served, std::optional<double> offline, double relative,
                 const std::string& what) {
  if (!offline || !std::isfinite(*offline)) {
    EXPECT_TRUE(served.is_null()) << what << ": served " << served << ", offline none";
    return;
  }
  ASSERT_FALSE(served.is_null()) << what << ": served null, offline " << *offline;
  EXPECT_NEAR(served.get<double>(), *offline, relative * std::abs(*offline) + 1e-12) << what;
}

TEST(Aggregates, TlTableOfARealSweepEqualsTheOfflineComputationFromItsSamples) {
  Cluster cluster("Aggregates.TlTable");
  cluster.start_server();
  cluster.submit(tiny_sweep("aggregates", kU, kSeeds, 300.0));

  // Before any worker runs: every point is listed, in progress, with no samples.
  const json before = cluster.get("/api/v1/points");
  ASSERT_EQ(before.at("points").size(), kU.size());
  for (const json& point : before.at("points")) {
    EXPECT_EQ(point.at("seeds"), kSeeds);
    EXPECT_EQ(point.at("completed"), 0);
    EXPECT_TRUE(point.at("in_progress").get<bool>());
  }
  const json empty = cluster.get("/api/v1/tables/tl?" + kPoint);
  EXPECT_TRUE(empty.at("in_progress").get<bool>());
  EXPECT_EQ(empty.at("seeds"), 0);

  const std::vector<std::string> fast = {"--upload-interval", "0.2"};
  ChildProcess& a = cluster.start_worker("a", fast);
  ChildProcess& b = cluster.start_worker("b", fast);
  ASSERT_TRUE(wait_until([&] { return all_completed(cluster); }, 240.0))
      << cluster.log_tail(a) << cluster.log_tail(b);

  // Offline: every job's samples over HTTP, grouped by u, in seed order.
  std::map<double, std::vector<std::vector<Sample>>> seeds_of, midpoint_seeds_of;
  std::map<double, std::vector<std::uint64_t>> seed_numbers;
  for (const json& job : cluster.jobs()) {
    const ExperimentSpec spec = spec_from_json(job.at("spec"));
    std::vector<Sample> samples;
    for (const json& sample : cluster.samples(job.at("id")))
      samples.push_back(sample_from_json(sample));
    // Delta(t) and t_l are served at the middle of each sample's averaging interval.
    std::vector<Sample> centred = samples;
    for (Sample& sample : centred)
      sample.time = averaging_midpoint(sample.time, spec.sample_interval);
    midpoint_seeds_of[spec.u].push_back(std::move(centred));
    seeds_of[spec.u].push_back(std::move(samples));
    seed_numbers[spec.u].push_back(spec.seed);
  }
  ASSERT_EQ(seeds_of.size(), kU.size());

  const std::string query = kPoint + "&threshold=" + std::to_string(kThreshold);
  const json table = cluster.get("/api/v1/tables/tl?" + query);
  const json curves = cluster.get("/api/v1/curves/nonlinearity?" + query);
  EXPECT_FALSE(table.at("in_progress").get<bool>());
  EXPECT_EQ(table.at("seeds"), kSeeds);
  EXPECT_TRUE(table.at("t_s").is_null());
  ASSERT_EQ(table.at("rows").size(), kU.size());
  ASSERT_EQ(curves.at("series").size(), kU.size());

  analysis::NonlinearityOptions options;  // the documented defaults
  options.smoothing = kSmoothing;
  std::vector<double> fit_u, fit_t_l;
  std::size_t reached = 0;
  for (std::size_t i = 0; i < kU.size(); ++i) {
    const double u = kU[i];
    const json& row = table.at("rows").at(i);
    EXPECT_NEAR(row.at("u").get<double>(), u, 1e-12);
    EXPECT_EQ(row.at("seeds"), kSeeds);
    const auto& seeds = midpoint_seeds_of.at(u);
    const auto curve = analysis::degree_of_nonlinearity(analysis::ensemble_average(seeds), options);
    const auto t_l = analysis::linearization_time(curve, kThreshold);
    expect_same(row.at("t_l"), t_l, 1e-9, "t_l at u = " + std::to_string(u));

    const json& series = curves.at("series").at(i);
    ASSERT_EQ(series.at("delta").size(), curve.delta.size());
    for (std::size_t k = 0; k < curve.delta.size(); ++k) {
      EXPECT_NEAR(series.at("delta").at(k).get<double>(), curve.delta[k], 1e-9 * curve.delta[k])
          << "Delta at u = " << u << ", t = " << curve.time[k];
      EXPECT_NEAR(series.at("smoothed_delta").at(k).get<double>(), curve.smoothed_delta[k],
                  1e-9 * curve.smoothed_delta[k] + 1e-12)
          << "smoothed Delta at u = " << u << ", t = " << curve.time[k];
    }
    expect_same(series.at("t_l"), t_l, 1e-9, "curve t_l at u = " + std::to_string(u));

    // Delete-one-group jackknife: seeds 1..3 are groups 1..3. The noise floor: the
    // jackknife error of the profile averaged over the window at t_l (or the last time).
    const double t_floor = t_l.value_or(curve.time.back());
    std::vector<double> replicates;
    std::vector<std::vector<double>> windows;
    for (std::size_t left_out = 0; left_out < seeds.size(); ++left_out) {
      std::vector<std::vector<Sample>> rest;
      for (std::size_t s = 0; s < seeds.size(); ++s) {
        if (s != left_out) rest.push_back(seeds[s]);
      }
      const auto ensemble = analysis::ensemble_average(rest);
      const auto replicate = analysis::linearization_time(
          analysis::degree_of_nonlinearity(ensemble, options), kThreshold);
      if (replicate) replicates.push_back(*replicate);
      windows.push_back(window_mean(ensemble, t_floor, kSmoothing));
    }
    std::vector<double> error;
    for (std::size_t b = 0; b < windows.front().size(); ++b) {
      std::vector<double> values;
      for (const auto& window : windows) values.push_back(window[b]);
      error.push_back(jackknife_error(values));
    }
    const double floor = analysis::nonlinearity_noise_floor(curve.reference_v_x, error, 1);
    expect_same(row.at("noise_floor"), floor, 1e-6, "noise floor at u = " + std::to_string(u));
    const bool resolved =
        analysis::linearization_checks(t_l, floor, curve.reference_drift, curve.reference_window,
                                       kThreshold, jackknife_error(replicates))
            .empty();
    EXPECT_EQ(row.at("resolved").get<bool>(), resolved) << "u = " << u;
    expect_same(row.at("t_l_error"), jackknife_error(replicates), 1e-6,
                "t_l_error at u = " + std::to_string(u));
    EXPECT_NEAR(row.at("reached_fraction").get<double>(),
                static_cast<double>(replicates.size()) / static_cast<double>(seeds.size()), 1e-12);
    if (t_l) {
      ++reached;
      if (*t_l > 0.0 && resolved) {
        fit_u.push_back(u);
        fit_t_l.push_back(*t_l);
      }
    }
  }
  EXPECT_GE(reached, 1u) << "no t_l reached: the comparison would be empty";
  if (fit_u.size() >= 3) {
    const auto fit = analysis::fit_linearization_power_law(fit_u, fit_t_l, 0.0);
    ASSERT_FALSE(table.at("fit").is_null());
    EXPECT_NEAR(table.at("fit").at("beta").get<double>(), fit.beta,
                1e-5 * std::abs(fit.beta) + 1e-9);
    EXPECT_NEAR(table.at("fit").at("u_l").get<double>(), fit.u_l, 1e-5 * fit_u.front());
    EXPECT_EQ(table.at("fit").at("points"), fit.points);
  } else {
    EXPECT_TRUE(table.at("fit").is_null());
  }

  // Steady <sigma_xy>_t: each seed's second half, then over seeds.
  const json stress = cluster.get("/api/v1/tables/stress?" + kPoint);
  ASSERT_EQ(stress.at("rows").size(), kU.size());
  for (std::size_t i = 0; i < kU.size(); ++i) {
    const auto offline =
        analysis::time_average_scalar(seeds_of.at(kU[i]), analysis::ScalarQuantity::ShearStress,
                                      analysis::TimeWindow{150.0, 300.0});
    expect_same(stress.at("rows").at(i).at("stress"), offline.mean, 1e-9, "stress");
  }

  // The same table through the CLI, as CSV: a header row and one row per u.
  const auto log = cluster.work() / "table.log";
  ChildProcess cli(
      {binary("shearflow"), "table", "tl", "--server", cluster.url(), "--phi", "0.9", "--L_y", "12",
       "--aspect", "1", "--threshold", std::to_string(kThreshold), "--csv"},
      {}, log);
  ASSERT_EQ(cli.wait(30.0), 0) << cli.log();
  std::istringstream lines(cli.log());
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("u,seeds,in_progress,t_l,t_l_error", 0), 0u) << cli.log();
  std::size_t rows = 0;
  for (std::string line; std::getline(lines, line);) rows += line.empty() ? 0 : 1;
  EXPECT_EQ(rows, kU.size()) << cli.log();

  // A point that does not exist and a bad key.
  EXPECT_EQ(cluster.anonymous().get("/api/v1/tables/tl?phi=0.5").status, 404);
  EXPECT_EQ(cluster.anonymous().get("/api/v1/tables/tl?phi=0.9&colour=red").status, 400);
}

}  // namespace
}  // namespace shearflow::testing
