#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "aggregate_projection.hpp"
#include "aggregate_queries.hpp"
#include "aggregate_routes.hpp"
#include "analysis/ensemble.hpp"
#include "analysis/nonlinearity.hpp"
#include "analysis/power_law_fit.hpp"
#include "analysis/shear_wave.hpp"
#include "json/spec_json.hpp"
#include "packing.hpp"
#include "sample.hpp"
#include "server_test_support.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

// A small cell (4 bins) sampled every 1 time unit up to t_end = 100.
json relaxation_sweep(const std::vector<double>& u, int seeds) {
  return json{{"name", "relaxation"},
              {"base",
               {{"phi", 0.85},
                {"L_y", 8.0},
                {"aspect", 1.0},
                {"bin_height", 2.0},
                {"t_end", 100.0},
                {"sample_interval", 1.0}}},
              {"grid", {{"u", u}}},
              {"seeds", seeds}};
}

// Deterministic scatter in [-1, 1] for (seed, index, slot).
double scatter(std::uint64_t seed, std::uint64_t index, std::uint64_t slot) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull ^ (index + 1) * 0xBF58476D1CE4E5B9ull ^
                    (slot + 7) * 0x94D049BB133111EBull;
  h ^= h >> 31;
  h *= 0xD6E8FEB86653D4A1ull;
  h ^= h >> 29;
  return static_cast<double>(h % 2000001) / 1000000.0 - 1.0;
}

// A profile relaxing to the linear one at rate 1 / tau(u), tau = 2 / u + 3, plus scatter
// between seeds; a shear stress that grows with u.
Sample relaxing_sample(double u, std::uint64_t seed, std::uint64_t index) {
  Sample s;
  s.index = index;
  s.step = 100 * (index + 1);
  s.time = static_cast<double>(index + 1);
  s.bin_height = 2.0;
  const double tau = 2.0 / u + 3.0;
  const std::size_t bins = 4;
  for (std::size_t b = 0; b < bins; ++b) {
    const double y = (static_cast<double>(b) + 0.5) / bins;
    const double bump = 0.5 * std::exp(-s.time / tau) * std::sin(3.14159 * y);
    s.v_x.push_back(u * y * (1.0 - bump) * (1.0 + 2e-3 * scatter(seed, index, b)));
    s.v_y.push_back(1e-4 * scatter(seed, index, 10 + b));
    s.dvy2.push_back(1e-4 * (1.0 + y) * (1.0 + 0.1 * scatter(seed, index, 20 + b)));
    s.phi.push_back(0.85 + 0.01 * scatter(seed, index, 30 + b));
    // Even seeds stand for an engine before dvy2_phase: their samples lack it.
    if (seed % 2 == 1)
      s.dvy2_phase.push_back(0.5 * s.dvy2.back() * (1.0 + 0.1 * scatter(seed, index, 50 + b)));
  }
  s.shear_stress = 1e-3 * std::sqrt(u) * (1.0 + 0.05 * scatter(seed, index, 40));
  // The walls carry about the virial stress, the top's pulled back (-x) by the bulk.
  s.wall_stress_top = -1.02 * s.shear_stress * (1.0 + 0.05 * scatter(seed, index, 42));
  s.wall_stress_bottom = 0.97 * s.shear_stress * (1.0 + 0.05 * scatter(seed, index, 43));
  s.strain = u * s.time / 8.0;
  s.kinetic_energy = 1e-5 * (1.0 + scatter(seed, index, 41));
  return s;
}

class AggregateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store = std::make_unique<Store>(file.path(), StoreOptions{3600.0, 3}, clock.function());
  }

  // Leases every queued job and uploads its first `samples` samples in batches of 7;
  // completes it when they are all.
  void run_jobs(std::uint64_t samples = 100) {
    while (const auto lease = store->lease("test:1")) {
      const ExperimentSpec spec = spec_from_json(lease->spec);
      for (std::uint64_t first = 0; first < samples; first += 7) {
        json batch = json::array();
        for (std::uint64_t i = first; i < std::min(samples, first + 7); ++i) {
          batch.push_back(sample_to_json(relaxing_sample(spec.u, spec.seed, i)));
        }
        store->store_samples(lease->job_id, lease->attempt, batch);
      }
      if (samples == 100) store->complete(lease->job_id, lease->attempt);
    }
  }

  json get(const std::string& route, const QueryParams& params) {
    return json::parse(answer_aggregate(*store, route, params).body);
  }

  // Every seed's samples of the point with this u, through the ordinary read path.
  std::vector<std::vector<Sample>> samples_of(double u) {
    std::vector<std::vector<Sample>> seeds;
    for (const auto& job : store->jobs(JobFilter{})) {
      if (job.spec.at("u").get<double>() != u) continue;
      std::vector<Sample> samples;
      for (const auto& text : store->job_samples(job.id, 0, 1000)) {
        samples.push_back(sample_from_json(json::parse(text)));
      }
      seeds.push_back(std::move(samples));
    }
    return seeds;
  }

  // Delta(t) of the seeds of u computed offline, each sample at the middle of its
  // interval (sample_interval 1) as the routes serve it, with the routes' defaults.
  analysis::NonlinearityCurve offline_nonlinearity(double u) {
    auto ensemble = analysis::ensemble_average(samples_of(u));
    for (auto& e : ensemble) e.time = averaging_midpoint(e.time, 1.0);
    analysis::NonlinearityOptions options;
    options.smoothing = 0.3;
    return analysis::degree_of_nonlinearity(ensemble, options);
  }

  testing::TempDatabase file;
  testing::FakeClock clock;
  std::unique_ptr<Store> store;
};

TEST_F(AggregateTest, IncrementalSumsEqualTheEnsembleRecomputedFromSamples) {
  store->submit_sweep(relaxation_sweep({0.2, 0.4}, 3));
  run_jobs();
  const json profiles = get("curves/profiles", {{"phi", "0.85"},
                                                {"L_y", "8"},
                                                {"aspect", "1"},
                                                {"bin_height", "2"},
                                                {"sample_interval", "1"},
                                                {"u", "0.4"},
                                                {"times", "5,50,100"}});
  const auto ensemble = analysis::ensemble_average(samples_of(0.4));
  ASSERT_EQ(profiles["curves"].size(), 3u);
  EXPECT_EQ(profiles["seeds"], 3);
  EXPECT_FALSE(profiles["in_progress"].get<bool>());
  for (const auto& curve : profiles["curves"]) {
    const auto& e = ensemble.at(curve["index"].get<std::size_t>());
    EXPECT_DOUBLE_EQ(curve["time"].get<double>(), e.time - 0.5);  // the interval's middle
    EXPECT_EQ(curve["seeds"], 3);
    for (std::size_t b = 0; b < 4; ++b) {
      // Sums against Welford means: equal to rounding (relative 1e-12).
      EXPECT_NEAR(curve["v_x_over_u"][b].get<double>() * 0.4, e.v_x.mean[b], 1e-12 * 0.4);
      EXPECT_NEAR(curve["v_x_over_u_error"][b].get<double>() * 0.4, e.v_x.standard_error[b],
                  1e-9 * e.v_x.standard_error[b]);
      EXPECT_NEAR(curve["phi"][b].get<double>(), e.phi.mean[b], 1e-12);
      EXPECT_NEAR(curve["phi_error"][b].get<double>(), e.phi.standard_error[b],
                  1e-7 * e.phi.standard_error[b]);
      EXPECT_NEAR(curve["dvy2"][b].get<double>(), e.dvy2.mean[b], 1e-16);
      // dvy2_phase: the mean over the seeds that carry it (not over all 3).
      EXPECT_EQ(curve["phase_seeds"].get<std::size_t>(), e.dvy2_phase.count);
      EXPECT_NEAR(curve["dvy2_phase"][b].get<double>(), e.dvy2_phase.mean[b], 1e-16);
    }
  }
}

TEST_F(AggregateTest, RebuildEqualsLiveAndLiveCountsSeedsPerIndex) {
  store->submit_sweep(relaxation_sweep({0.2, 0.4}, 2));
  run_jobs(40);  // every job half done: still in progress
  const std::string live = store->projection_dump();
  EXPECT_NE(live.find("[aggregate_samples]"), std::string::npos);
  store->rebuild_projections();
  EXPECT_EQ(store->projection_dump(), live);

  const json points = get("points", {});
  ASSERT_EQ(points["points"].size(), 2u);
  for (const auto& point : points["points"]) {
    EXPECT_EQ(point["seeds"], 2);
    EXPECT_EQ(point["completed"], 0);
    EXPECT_TRUE(point["in_progress"].get<bool>());
    EXPECT_FALSE(point["spec"].contains("seed"));
    EXPECT_FALSE(point["spec"].contains("t_end"));
  }
  const json profiles = get("curves/profiles", {{"phi", "0.85"},
                                                {"L_y", "8"},
                                                {"aspect", "1"},
                                                {"bin_height", "2"},
                                                {"sample_interval", "1"},
                                                {"u", "0.2"},
                                                {"times", "1000"}});
  EXPECT_DOUBLE_EQ(profiles["curves"][0]["time"].get<double>(), 39.5);  // nearest stored
  EXPECT_TRUE(profiles["in_progress"].get<bool>());
}

TEST_F(AggregateTest, LinearizationTableEqualsTheOfflineComputation) {
  const std::vector<double> us = {0.1, 0.2, 0.4, 0.8};
  store->submit_sweep(relaxation_sweep(us, 4));
  run_jobs();
  const QueryParams query = {{"phi", "0.85"},
                             {"L_y", "8"},
                             {"aspect", "1"},
                             {"bin_height", "2"},
                             {"sample_interval", "1"}};
  const json table = get("tables/tl", query);
  ASSERT_EQ(table["rows"].size(), us.size());
  EXPECT_TRUE(table["t_s"].is_null());
  std::vector<double> offline_t_l, fit_u, fit_t_l;
  for (std::size_t i = 0; i < us.size(); ++i) {
    const json& row = table["rows"][i];
    EXPECT_DOUBLE_EQ(row["u"].get<double>(), us[i]);
    EXPECT_EQ(row["seeds"], 4);
    const auto curve = offline_nonlinearity(us[i]);
    const auto t_l = analysis::linearization_time(curve, 0.05);
    ASSERT_TRUE(t_l.has_value());
    ASSERT_FALSE(row["t_l"].is_null());
    EXPECT_NEAR(row["t_l"].get<double>(), *t_l, 1e-9 * *t_l);
    offline_t_l.push_back(*t_l);
    // t_l = tau ln(0.5 <sin> / 0.05)-ish: slower relaxation at smaller u.
    if (i > 0) {
      EXPECT_LT(*t_l, offline_t_l[i - 1]);
    }
    EXPECT_DOUBLE_EQ(row["reached_fraction"].get<double>(), 1.0);
    EXPECT_GT(row["t_l_error"].get<double>(), 0.0);
    if (*t_l <= 0.5 * curve.reference_window.t_start) {
      fit_u.push_back(us[i]);
      fit_t_l.push_back(*t_l);
    }
  }
  // u = 0.1 (tau = 23): t_l = 51 against a reference window from t = 75.5, the last 25 %
  // of the samples 0.5 ... 99.5: unresolved, left out of the fit, and the run would have
  // to reach t = 2 t_l / 0.75 for the window to start at 2 t_l.
  const json& slow = table["rows"][0];
  EXPECT_FALSE(slow["resolved"].get<bool>());
  EXPECT_EQ(slow["unresolved_reason"], "reference_window");
  const double needed = *analysis::last_sample_for_reference(offline_t_l[0], 0.5, 1.0, 0.25) + 0.5;
  EXPECT_DOUBLE_EQ(slow["t_end_needed"].get<double>(), needed);
  EXPECT_NEAR(needed, 2.0 * offline_t_l[0] / 0.75, 2.0);  // within 2 samples of the estimate
  ASSERT_EQ(fit_u.size(), 3u);
  const auto fit = analysis::fit_linearization_power_law(fit_u, fit_t_l, 0.0);
  ASSERT_FALSE(table["fit"].is_null());
  EXPECT_NEAR(table["fit"]["beta"].get<double>(), fit.beta, 1e-6 * std::abs(fit.beta));
  EXPECT_NEAR(table["fit"]["u_l"].get<double>(), fit.u_l, 1e-6);
  EXPECT_EQ(table["fit"]["t_s_source"], "assumed_zero");
  EXPECT_EQ(table["fit"]["points"], 3);

  const json with_t_s = get("tables/tl", [&] {
    QueryParams q = query;
    q.emplace("t_s", "2");
    return q;
  }());
  EXPECT_DOUBLE_EQ(with_t_s["t_s"].get<double>(), 2.0);
  EXPECT_EQ(with_t_s["fit"]["t_s_source"], "query");

  // The noise floor: seeds scatter v_x by 2e-3 U(-1, 1) relative, so the floor of 4
  // seeds is about sqrt(2 / pi) 1.2e-3 / sqrt(4) = 4.6e-4 (less with a window of samples).
  for (std::size_t i = 0; i < us.size(); ++i) {
    const json& row = table["rows"][i];
    ASSERT_TRUE(row["noise_floor"].is_number()) << row.dump();
    EXPECT_GT(row["noise_floor"].get<double>(), 0.0);
    EXPECT_LT(row["noise_floor"].get<double>(), 2e-3);
    if (i == 0) continue;
    EXPECT_TRUE(row["resolved"].get<bool>()) << row.dump();
    EXPECT_TRUE(row["unresolved_reason"].is_null());
    EXPECT_TRUE(row["t_end_needed"].is_null());
  }

  // The nonlinearity curves carry the same t_l, at the same (midpoint) times.
  const json curves = get("curves/nonlinearity", query);
  ASSERT_EQ(curves["series"].size(), us.size());
  for (std::size_t i = 0; i < us.size(); ++i) {
    const json& series = curves["series"][i];
    EXPECT_DOUBLE_EQ(series["t_l"].get<double>(), table["rows"][i]["t_l"].get<double>());
    ASSERT_EQ(series["time"].size(), 100u);
    EXPECT_DOUBLE_EQ(series["time"][0].get<double>(), 0.5);  // sample 0 averages t in (0, 1]
    EXPECT_DOUBLE_EQ(series["time"][99].get<double>(), 99.5);
    const auto curve = offline_nonlinearity(us[i]);
    EXPECT_DOUBLE_EQ(series["reference_window"][0].get<double>(), curve.reference_window.t_start);
    const auto raw_t_l = analysis::linearization_time(curve.time, curve.delta, 0.05);
    ASSERT_TRUE(raw_t_l.has_value());
    EXPECT_NEAR(series["raw_t_l"].get<double>(), *raw_t_l, 1e-9 * *raw_t_l);
    for (std::size_t k = 0; k < curve.time.size(); k += 33) {
      EXPECT_NEAR(series["signed_delta"][k].get<double>(), curve.signed_delta[k], 1e-12);
      EXPECT_NEAR(series["smoothed_signed_delta"][k].get<double>(), curve.smoothed_signed_delta[k],
                  1e-12);
    }
    // The profile approaches linear from below (v_x = linear (1 - bump)): signed = delta.
    EXPECT_NEAR(series["signed_delta"][10].get<double>(), series["delta"][10].get<double>(), 1e-12);
  }
}

// `until` serves what runs to t_end = until would have: the same table as a store whose
// jobs stopped there (the samples up to until are the same; the dynamics do not depend
// on t_end), with its reference window and checks moved with it.
TEST_F(AggregateTest, UntilServesTheTableOfRunsThatEndedThere) {
  const std::vector<double> us = {0.1, 0.4, 0.8};
  store->submit_sweep(relaxation_sweep(us, 4));
  run_jobs();
  testing::TempDatabase short_file;
  Store short_runs(short_file.path(), StoreOptions{3600.0, 3}, clock.function());
  json sweep = relaxation_sweep(us, 4);
  sweep["base"]["t_end"] = 60.0;
  short_runs.submit_sweep(sweep);
  while (const auto lease = short_runs.lease("test:1")) {
    const ExperimentSpec spec = spec_from_json(lease->spec);
    json batch = json::array();
    for (std::uint64_t i = 0; i < 60; ++i) {
      batch.push_back(sample_to_json(relaxing_sample(spec.u, spec.seed, i)));
    }
    short_runs.store_samples(lease->job_id, lease->attempt, batch);
    short_runs.complete(lease->job_id, lease->attempt);
  }
  const QueryParams query = {{"phi", "0.85"},
                             {"L_y", "8"},
                             {"aspect", "1"},
                             {"bin_height", "2"},
                             {"sample_interval", "1"}};
  QueryParams until = query;
  until.emplace("until", "60");
  const json full = get("tables/tl", query);
  const json cut = get("tables/tl", until);
  const json ended = json::parse(answer_aggregate(short_runs, "tables/tl", query).body);
  ASSERT_EQ(cut["rows"].size(), us.size());
  EXPECT_EQ(cut["rows"], ended["rows"]);
  EXPECT_EQ(cut["fit"], ended["fit"]);
  EXPECT_NE(cut["rows"], full["rows"]);
  // u = 0.1 stays unresolved at 60 as at 100.
  EXPECT_FALSE(cut["rows"][0]["resolved"].get<bool>());
  const json curves = get("curves/nonlinearity", until);
  ASSERT_EQ(curves["series"].size(), us.size());
  EXPECT_EQ(curves["series"][0]["time"].size(), 60u);
  EXPECT_EQ(
      curves["series"][0]["time"],
      json::parse(
          answer_aggregate(short_runs, "curves/nonlinearity", query).body)["series"][0]["time"]);
  for (const char* bad : {"0", "-5", "abc"}) {
    QueryParams wrong = query;
    wrong.emplace("until", bad);
    try {
      answer_aggregate(*store, "tables/tl", wrong);
      ADD_FAILURE() << "no 400 for until = " << bad;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("'until'"), std::string::npos) << error.what();
    }
  }
}

// tl_phi and tl_bn: the same checks on their rows; the b_n slope uses resolved rows.
TEST_F(AggregateTest, TlAgainstAnotherKeyFlagsRowsMeasuredAgainstAMovingReference) {
  store->submit_sweep(relaxation_sweep({0.1, 0.4}, 2));
  run_jobs();
  const json table = get(
      "tables/tl_phi",
      {{"L_y", "8"}, {"aspect", "1"}, {"bin_height", "2"}, {"sample_interval", "1"}, {"u", "0.1"}});
  ASSERT_EQ(table["rows"].size(), 1u);
  const json& row = table["rows"][0];
  EXPECT_FALSE(row["resolved"].get<bool>());
  EXPECT_EQ(row["unresolved_reason"], "reference_window");
  EXPECT_GT(row["t_end_needed"].get<double>(), 100.0);
  const json fast = get(
      "tables/tl_phi",
      {{"L_y", "8"}, {"aspect", "1"}, {"bin_height", "2"}, {"sample_interval", "1"}, {"u", "0.4"}});
  EXPECT_TRUE(fast["rows"][0]["resolved"].get<bool>());
  EXPECT_TRUE(fast["rows"][0]["t_end_needed"].is_null());
}

TEST_F(AggregateTest, SteadyStressIsThePerSeedTimeAverageOverTheSecondHalf) {
  store->submit_sweep(relaxation_sweep({0.2, 0.4}, 3));
  run_jobs();
  const json table = get("tables/stress", {{"phi", "0.85"},
                                           {"L_y", "8"},
                                           {"aspect", "1"},
                                           {"bin_height", "2"},
                                           {"sample_interval", "1"}});
  ASSERT_EQ(table["rows"].size(), 2u);
  EXPECT_TRUE(table["sigma_0"].is_null());
  const auto offline = analysis::time_average_scalar(
      samples_of(0.4), analysis::ScalarQuantity::ShearStress, analysis::TimeWindow{50.0, 100.0});
  EXPECT_NEAR(table["rows"][1]["stress"].get<double>(), offline.mean, 1e-12 * offline.mean);
  EXPECT_NEAR(table["rows"][1]["stress_error"].get<double>(), offline.standard_error,
              1e-6 * offline.standard_error);
  EXPECT_EQ(table["rows"][1]["seeds"], 3);
  // Beside it the wall stress |F_x| / L_x, what the yield runs apply: per seed the mean
  // of the two walls' time averages in magnitude, then the mean over seeds.
  double wall = 0.0;
  for (const auto& seed : samples_of(0.4)) {
    const auto top = analysis::time_average_scalar({seed}, analysis::ScalarQuantity::WallStressTop,
                                                   analysis::TimeWindow{50.0, 100.0});
    const auto bottom = analysis::time_average_scalar(
        {seed}, analysis::ScalarQuantity::WallStressBottom, analysis::TimeWindow{50.0, 100.0});
    wall += 0.5 * (std::abs(top.mean) + std::abs(bottom.mean)) / 3.0;
  }
  EXPECT_NEAR(table["rows"][1]["wall_stress"].get<double>(), wall, 1e-12 * wall);
  EXPECT_GT(table["rows"][1]["wall_stress_error"].get<double>(), 0.0);

  const json delta = get("tables/delta_t", {{"phi", "0.85"},
                                            {"L_y", "8"},
                                            {"aspect", "1"},
                                            {"bin_height", "2"},
                                            {"sample_interval", "1"},
                                            {"u", "0.2"}});
  // 4 bins cannot leave 1 out and average 2 at each wall: no Delta T, but a row.
  ASSERT_EQ(delta["rows"].size(), 1u);
  EXPECT_TRUE(delta["rows"][0]["delta_T"].is_null());
}

TEST_F(AggregateTest, SteadyProfilesAreTheSeedMeanOfEachSeedsSecondHalfAverage) {
  store->submit_sweep(relaxation_sweep({0.2, 0.4}, 3));
  run_jobs();
  const json curves = get("curves/steady_profiles", {{"phi", "0.85"},
                                                     {"L_y", "8"},
                                                     {"aspect", "1"},
                                                     {"bin_height", "2"},
                                                     {"sample_interval", "1"},
                                                     {"vary", "u"}});
  ASSERT_EQ(curves["curves"].size(), 2u);
  const json& curve = curves["curves"][1];
  EXPECT_DOUBLE_EQ(curve["u"].get<double>(), 0.4);
  EXPECT_EQ(curve["seeds"], 3);
  // Offline: each seed's time average over t in [50, 100], then the mean over seeds.
  const auto seeds = samples_of(0.4);
  const analysis::TimeWindow second_half{50.0, 100.0};
  const auto v_x =
      analysis::time_average_profile(seeds, analysis::ProfileQuantity::VelocityX, second_half);
  const auto dvy2 = analysis::time_average_profile(
      seeds, analysis::ProfileQuantity::VelocityFluctuation, second_half);
  ASSERT_EQ(curve["v_x_over_u"].size(), v_x.mean.size());
  for (std::size_t b = 0; b < v_x.mean.size(); ++b) {
    EXPECT_NEAR(curve["v_x_over_u"][b].get<double>(), v_x.mean[b] / 0.4, 1e-12) << "bin " << b;
    EXPECT_NEAR(curve["v_x_over_u_error"][b].get<double>(), v_x.standard_error[b] / 0.4, 1e-9)
        << "bin " << b;
    EXPECT_NEAR(curve["dvy2"][b].get<double>(), dvy2.mean[b], 1e-12 * dvy2.mean[b]) << "bin " << b;
  }
  // dvy2_phase over the seeds whose samples carry it only.
  const auto dvy2_phase = analysis::time_average_profile(
      seeds, analysis::ProfileQuantity::VelocityFluctuationPhase, second_half);
  EXPECT_EQ(curve["phase_seeds"].get<std::size_t>(), dvy2_phase.count);
  EXPECT_GT(dvy2_phase.count, 0u);
  EXPECT_LT(dvy2_phase.count, 3u);
  for (std::size_t b = 0; b < dvy2_phase.mean.size(); ++b) {
    EXPECT_NEAR(curve["dvy2_phase"][b].get<double>(), dvy2_phase.mean[b],
                1e-12 * dvy2_phase.mean[b])
        << "bin " << b;
  }
  const AggregateResponse csv = answer_aggregate(*store, "curves/steady_profiles",
                                                 {{"phi", "0.85"},
                                                  {"L_y", "8"},
                                                  {"aspect", "1"},
                                                  {"bin_height", "2"},
                                                  {"sample_interval", "1"},
                                                  {"vary", "u"},
                                                  {"format", "csv"}});
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')),
            "u,seeds,y_over_L_y,v_x_over_u,v_x_over_u_error,phi,phi_error,dvy2,dvy2_error,"
            "phase_seeds,dvy2_phase,dvy2_phase_error");
}

// A quick look (t_end 50, seeds 1..3) and the full run (t_end 100, seeds 1..2) of one
// point: the same seed's trajectory is the same in both, so each seed counts once at
// each index, and a seed's steady state is its longest run's.
TEST_F(AggregateTest, ASeedRunTwiceCountsOnce) {
  json quick = relaxation_sweep({0.4}, 3);
  quick["base"]["t_end"] = 50.0;
  store->submit_sweep(quick);
  store->submit_sweep(relaxation_sweep({0.4}, 2));
  std::map<std::uint64_t, std::vector<Sample>> distinct;  // the longest run of each seed
  while (const auto lease = store->lease("test:1")) {
    const ExperimentSpec spec = spec_from_json(lease->spec);
    const auto samples = static_cast<std::uint64_t>(spec.t_end);  // sample_interval 1
    json batch = json::array();
    std::vector<Sample> run;
    for (std::uint64_t i = 0; i < samples; ++i) {
      run.push_back(relaxing_sample(spec.u, spec.seed, i));
      batch.push_back(sample_to_json(run.back()));
    }
    store->store_samples(lease->job_id, lease->attempt, batch);
    store->complete(lease->job_id, lease->attempt);
    if (run.size() > distinct[spec.seed].size()) distinct[spec.seed] = run;
  }
  ASSERT_EQ(distinct.size(), 3u);
  std::vector<std::vector<Sample>> seeds;
  for (const auto& [seed, run] : distinct) seeds.push_back(run);
  const auto ensemble = analysis::ensemble_average(seeds);

  const QueryParams point = {{"phi", "0.85"},          {"L_y", "8"},
                             {"aspect", "1"},          {"bin_height", "2"},
                             {"sample_interval", "1"}, {"u", "0.4"}};
  QueryParams at = point;
  at.emplace("times", "10,80");
  const json profiles = get("curves/profiles", at);
  ASSERT_EQ(profiles["curves"].size(), 2u);
  for (const auto& curve : profiles["curves"]) {
    const auto& e = ensemble.at(curve["index"].get<std::size_t>());
    EXPECT_EQ(curve["seeds"], e.seeds) << "t = " << curve["time"];
    for (std::size_t b = 0; b < 4; ++b) {
      EXPECT_NEAR(curve["v_x_over_u"][b].get<double>() * 0.4, e.v_x.mean[b], 1e-12) << "bin " << b;
    }
  }
  EXPECT_EQ(profiles["curves"][0]["seeds"], 3);  // t = 10: seeds 1, 2 and 3
  EXPECT_EQ(profiles["curves"][1]["seeds"], 2);  // t = 80: only the full runs

  // Steady state: seeds 1 and 2 over t >= 50 of their t_end = 100 runs, seed 3 over
  // t >= 25 of its only run.
  QueryParams stress_query = point;
  stress_query.erase("u");
  const json stress = get("tables/stress", stress_query);
  ASSERT_EQ(stress["rows"].size(), 1u);
  EXPECT_EQ(stress["rows"][0]["seeds"], 3);
  double expected = 0.0;
  for (const auto& [seed, run] : distinct) {
    double sum = 0.0;
    int count = 0;
    for (const auto& sample : run) {
      if (sample.time >= 0.5 * static_cast<double>(run.size())) {
        sum += sample.shear_stress;
        ++count;
      }
    }
    expected += sum / count / 3.0;
  }
  EXPECT_NEAR(stress["rows"][0]["stress"].get<double>(), expected, 1e-12 * expected);

  const std::string live = store->projection_dump();
  store->rebuild_projections();
  EXPECT_EQ(store->projection_dump(), live);
}

// Yield runs (mode stress, t_end = 100, a sample every 1): at 1e-3 every seed relaxes to
// a plateau; at 2e-3 seed 1 flows to strain 12 and seeds 2, 3 creep at 0.08 per unit time
// to strain 8 (ensemble mean 9.3, below 10, yet not stopped); at 3e-3 all flow.
double yield_strain(double stress, std::int64_t seed, double t) {
  if (stress < 1.5e-3) return 0.5 * (1.0 - std::exp(-t / 10.0));
  if (stress < 2.5e-3) return seed == 1 ? 0.12 * t : 0.08 * t;
  return 0.2 * t;
}

// Stress-mode runs of a small cell at `stresses`, three seeds each, to t = 100.
json yield_sweep(const std::string& name, const std::vector<double>& stresses) {
  return json{{"name", name},
              {"base",
               {{"phi", 0.85},
                {"L_y", 8.0},
                {"aspect", 1.0},
                {"bin_height", 2.0},
                {"mode", "stress"},
                {"t_end", 100.0},
                {"sample_interval", 1.0}}},
              {"grid", {{"stress", stresses}}},
              {"seeds", 3}};
}

TEST_F(AggregateTest, YieldRunsAreClassifiedSeedBySeed) {
  store->submit_sweep(yield_sweep("yield", {1e-3, 2e-3, 3e-3}));
  while (const auto lease = store->lease("test:1")) {
    const ExperimentSpec spec = spec_from_json(lease->spec);
    for (std::uint64_t first = 0; first < 100; first += 7) {
      json batch = json::array();
      for (std::uint64_t i = first; i < std::min<std::uint64_t>(100, first + 7); ++i) {
        Sample sample = relaxing_sample(0.1, spec.seed, i);
        sample.strain = yield_strain(spec.stress, spec.seed, sample.time);
        batch.push_back(sample_to_json(sample));
      }
      store->store_samples(lease->job_id, lease->attempt, batch);
    }
    store->complete(lease->job_id, lease->attempt);
  }
  const QueryParams query = {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"}, {"bin_height", "2"}};
  const json strain = get("curves/strain", query);
  ASSERT_EQ(strain["series"].size(), 3u);
  const json& creeping = strain["series"][1];
  EXPECT_EQ(strain["series"][0]["outcome"], "stopped");
  EXPECT_EQ(creeping["outcome"], "undecided");
  EXPECT_EQ(strain["series"][2]["outcome"], "flows");
  EXPECT_NEAR(creeping["strain"].back().get<double>(), (12.0 + 8.0 + 8.0) / 3.0, 1e-12);
  EXPECT_EQ(creeping["flows_seeds"], 1);
  EXPECT_EQ(creeping["stopped_seeds"], 0);
  EXPECT_EQ(creeping["undecided_seeds"], 2);
  ASSERT_EQ(creeping["seed_outcomes"].size(), 3u);
  const json& seed_2 = creeping["seed_outcomes"][1];
  EXPECT_EQ(seed_2["seed"], 2);
  EXPECT_EQ(seed_2["outcome"], "undecided");
  EXPECT_NEAR(seed_2["final_strain"].get<double>(), 8.0, 1e-12);
  // A straight line: the late slope is exactly 0.08, far above (10 - 8) / (10 * 100).
  EXPECT_NEAR(seed_2["late_strain_rate"].get<double>(), 0.08, 1e-12);
  EXPECT_NEAR(seed_2["rate_bound"].get<double>(), 2e-3, 1e-15);
  EXPECT_EQ(strain["series"][0]["seed_outcomes"][0]["outcome"], "stopped");
  EXPECT_EQ(strain["series"][2]["seed_outcomes"][2]["outcome"], "flows");
  // The bracket rests on the decided stresses; the creeping one stays open.
  EXPECT_DOUBLE_EQ(strain["sigma_0"].get<double>(), 3e-3);
  EXPECT_DOUBLE_EQ(strain["largest_stopped"].get<double>(), 1e-3);
  EXPECT_EQ(strain["open_stresses"], json::array({2e-3}));
  EXPECT_TRUE(strain["consistent"].get<bool>());

  QueryParams csv_query = query;
  csv_query.emplace("format", "csv");
  const AggregateResponse csv = answer_aggregate(*store, "curves/strain", csv_query);
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')),
            "stress,seeds,outcome,time,strain,flows_seeds,stopped_seeds,undecided_seeds");
  EXPECT_NE(csv.body.find("0.002,3,undecided,100"), std::string::npos);

  // Replaying the events rebuilds the same per-job strains.
  const std::string live = store->projection_dump();
  store->rebuild_projections();
  EXPECT_EQ(store->projection_dump(), live);

  // A stress whose jobs were cancelled before a sample is neither a series nor open.
  const SubmitResult extra = store->submit_sweep(yield_sweep("yield, one more", {2.2e-3}));
  store->cancel_sweep(extra.sweep_id, "not needed");
  const json after = get("curves/strain", query);
  EXPECT_EQ(after["series"].size(), 3u);
  EXPECT_EQ(after["open_stresses"], json::array({2e-3}));
}

TEST_F(AggregateTest, QueriesThatMatchNothingAre404AndBadKeysAre400) {
  store->submit_sweep(relaxation_sweep({0.2}, 1));
  run_jobs(10);
  EXPECT_THROW(answer_aggregate(*store, "tables/tl", {{"phi", "0.5"}}), NotFoundError);
  try {
    answer_aggregate(*store, "curves/profiles", {{"phi", "0.85"}, {"u", "0.3"}});
    FAIL() << "no 404";
  } catch (const NotFoundError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("\"u\":0.3"), std::string::npos) << message;
  }
  auto bad = [&](const std::string& route, const QueryParams& params, const std::string& key) {
    try {
      answer_aggregate(*store, route, params);
      ADD_FAILURE() << route << ": no 400 for " << key;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("'" + key + "'"), std::string::npos) << error.what();
    }
  };
  bad("tables/tl", {{"phi", "0.85"}, {"colour", "red"}}, "colour");
  bad("tables/tl", {{"phi", "abc"}}, "phi");
  bad("tables/tl", {{"phi", "0.85"}, {"seed", "1"}}, "seed");
  bad("tables/tl", {{"phi", "0.85"}, {"format", "xml"}}, "format");
  bad("tables/tl", {{"b_n", "0.0375"}}, "phi");
  bad("curves/nonlinearity", {{"phi", "0.85"}, {"vary", "b_n"}}, "vary");
  bad("curves/nonlinearity", {{"phi", "0.85"}, {"reference", "own"}}, "reference");
  bad("tables/stress", {{"phi", "0.85"}, {"vibrated_wall", "left"}}, "vibrated_wall");
  bad("curves/profiles", {{"phi", "0.85"}, {"times", "1,x"}}, "times");
  EXPECT_THROW(answer_aggregate(*store, "tables/nothing", {}), NotFoundError);
}

TEST_F(AggregateTest, CsvHasAHeaderRowAndOneRowPerTableRow) {
  store->submit_sweep(relaxation_sweep({0.2, 0.4, 0.8}, 2));
  run_jobs();
  const AggregateResponse csv = answer_aggregate(*store, "tables/tl",
                                                 {{"phi", "0.85"},
                                                  {"L_y", "8"},
                                                  {"aspect", "1"},
                                                  {"bin_height", "2"},
                                                  {"sample_interval", "1"},
                                                  {"format", "csv"}});
  EXPECT_EQ(csv.content_type, "text/csv");
  EXPECT_EQ(
      csv.body.substr(0, csv.body.find('\n')),
      "u,seeds,in_progress,t_l,t_l_error,t_s,reached_fraction,A,beta,beta_error,u_l,u_l_error,"
      "noise_floor,resolved,reference_drift,unresolved_reason,t_end_needed,u_l_upper");
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 4);
  // The nonlinearity curves: every CSV column is a key of the JSON series, same word.
  const QueryParams curves = {{"phi", "0.85"},
                              {"L_y", "8"},
                              {"aspect", "1"},
                              {"bin_height", "2"},
                              {"sample_interval", "1"}};
  QueryParams as_csv = curves;
  as_csv.emplace("format", "csv");
  const std::string body = answer_aggregate(*store, "curves/nonlinearity", as_csv).body;
  const std::string header = body.substr(0, body.find('\n'));
  EXPECT_EQ(header,
            "u,seeds,time,delta,smoothed_delta,signed_delta,smoothed_signed_delta,t_l,raw_t_l");
  const json series = get("curves/nonlinearity", curves)["series"][0];
  for (std::size_t begin = 0; begin < header.size();) {
    const std::size_t end = std::min(header.find(',', begin), header.size());
    EXPECT_TRUE(series.contains(header.substr(begin, end - begin)))
        << header.substr(begin, end - begin);
    begin = end + 1;
  }
  EXPECT_EQ(std::count(body.begin(), body.end(), '\n'), 1 + 3 * 100);
  const AggregateResponse points = answer_aggregate(*store, "points", {{"format", "csv"}});
  EXPECT_EQ(points.body.substr(0, 31), "key,seeds,completed,in_progress");
}

// Shear-wave jobs whose transverse currents carry, for each k_n, a damped line travelling
// each way at omega = 0.3 k_n (complex Ornstein-Uhlenbeck, gamma = 0.1 omega): the route
// gives the u_s of the analysis library from the same currents, with the k it used, and
// a shear point of another aspect takes its t_s from it.
TEST_F(AggregateTest, ShearWaveTableIsTheAnalysisOfTheStoredCurrents) {
  store->submit_sweep(json{{"name", "waves"},
                           {"base",
                            {{"protocol", "shear_wave"},
                             {"phi", 0.85},
                             {"L_y", 8.0},
                             {"aspect", 2.0},
                             {"bin_height", 2.0},
                             {"t_end", 400.0},
                             {"sample_interval", 1.0}}},
                           {"seeds", 4}});
  const double L_x = 16.0, u_s = 0.3;
  std::vector<std::vector<std::vector<double>>> currents;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, std::sqrt(0.5));
  while (const auto lease = store->lease("test:1")) {
    std::vector<std::vector<double>> series(400, std::vector<double>(2 * kShearWaveModes, 0.0));
    for (int n = 1; n <= kShearWaveModes; ++n) {
      const double omega = u_s * 2.0 * std::numbers::pi * n / L_x, gamma = 0.1 * omega;
      for (double direction : {1.0, -1.0}) {
        const auto step = std::exp(std::complex<double>(-gamma, direction * omega));
        const double kick = std::sqrt(1.0 - std::exp(-2.0 * gamma));
        std::complex<double> z(gauss(rng), gauss(rng));
        for (auto& frame : series) {
          frame[2 * (n - 1)] += z.real();
          frame[2 * (n - 1) + 1] += z.imag();
          z = step * z + kick * std::complex<double>(gauss(rng), gauss(rng));
        }
      }
    }
    for (std::uint64_t first = 0; first < 400; first += 50) {
      json batch = json::array();
      for (std::uint64_t i = first; i < first + 50; ++i) {
        Sample sample = relaxing_sample(0.1, 1, i);
        sample.transverse_current = series[i];
        sample.shear_modulus = 0.09;
        batch.push_back(sample_to_json(sample));
      }
      store->store_samples(lease->job_id, lease->attempt, batch);
    }
    store->complete(lease->job_id, lease->attempt);
    currents.push_back(std::move(series));
  }
  ASSERT_EQ(currents.size(), 4u);

  const json table = get("tables/ts", {{"phi", "0.85"}});
  ASSERT_EQ(table["rows"].size(), 1u);
  const json& row = table["rows"][0];
  const std::size_t particles = particle_count(0.85, L_x, 8.0 + 2.0 * kWallThickness);
  const analysis::ShearWaveSpeed offline = analysis::shear_wave_speed(
      analysis::transverse_current_spectra_from_currents(currents, particles, 1.0, L_x));
  EXPECT_EQ(row["seeds"], 4);
  EXPECT_DOUBLE_EQ(row["aspect"].get<double>(), 2.0);
  EXPECT_NEAR(row["u_s"].get<double>(), offline.u_s, 1e-12);
  EXPECT_NEAR(row["u_s"].get<double>(), u_s, 0.05 * u_s);
  EXPECT_NEAR(row["u_s_error"].get<double>(), offline.standard_error, 1e-12);
  EXPECT_EQ(row["k_used"].get<std::vector<double>>(), offline.k);
  const double t_s = 2.0 * 8.0 / offline.u_s;
  EXPECT_NEAR(row["t_s"].get<double>(), t_s, 1e-9 * t_s);
  EXPECT_NEAR(row["t_s_error"].get<double>(), t_s * offline.standard_error / offline.u_s, 1e-9);
  const double rho = static_cast<double>(particles) / (L_x * (8.0 + 2.0 * kWallThickness));
  EXPECT_NEAR(row["u_s_from_G"].get<double>(), std::sqrt(0.09 / rho), 1e-12);

  const AggregateResponse csv =
      answer_aggregate(*store, "tables/ts", {{"phi", "0.85"}, {"format", "csv"}});
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')),
            "phi,L_y,seeds,in_progress,u_s,u_s_error,t_s,G,u_s_from_G,aspect,t_s_error,k_used");

  // A shear cell of aspect 1 at the same phi and L_y takes this t_s.
  store->submit_sweep(relaxation_sweep({0.1, 0.2, 0.4}, 1));
  run_jobs();
  const json tl = get("tables/tl", {{"phi", "0.85"},
                                    {"L_y", "8"},
                                    {"aspect", "1"},
                                    {"bin_height", "2"},
                                    {"sample_interval", "1"}});
  EXPECT_NEAR(tl["t_s"].get<double>(), t_s, 1e-9 * t_s);
}

TEST(AggregateQuery, UnspecifiedKeysTakeTheSpecDefaults) {
  const PointQuery query = parse_point_query({{"phi", "0.90"}, {"u", "0.364"}}, {"format"});
  EXPECT_EQ(compared_value(query.values.at("b_n")), "0.0375");
  EXPECT_EQ(query.values.at("vibrated_wall"), "none");
  EXPECT_FALSE(query.values.contains("sample_interval"));  // any, unless named
  EXPECT_EQ(query.given.size(), 2u);
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.u = 0.364;
  spec.seed = 7;
  spec.t_end = 100.0;
  spec.sample_interval = 20.0;
  EXPECT_TRUE(point_matches(parameter_point(spec).spec, query.values, {}));
  spec.omega = 0.1;
  spec.vibrated_wall = VibratedWall::Top;
  EXPECT_FALSE(point_matches(parameter_point(spec).spec, query.values, {}));
  EXPECT_TRUE(point_matches(parameter_point(spec).spec, query.values, {"omega", "vibrated_wall"}));
}

TEST(AggregateQuery, PointsWithoutFrictionOrThermostatMatchTheirZeroDefaults) {
  ExperimentSpec spec;
  spec.phi = 0.84;
  spec.u = 0.364;
  spec.seed = 1;
  spec.t_end = 100.0;
  const json frictionless = parameter_point(spec).spec;
  EXPECT_FALSE(frictionless.contains("b_t"));  // the point key of older runs is kept
  const PointQuery plain = parse_point_query({{"phi", "0.84"}, {"u", "0.364"}}, {});
  const PointQuery zero = parse_point_query({{"phi", "0.84"}, {"u", "0.364"}, {"b_t", "0"}}, {});
  const PointQuery rough =
      parse_point_query({{"phi", "0.84"}, {"u", "0.364"}, {"b_t", "0.00452"}}, {});
  EXPECT_TRUE(point_matches(frictionless, plain.values, {}));
  EXPECT_TRUE(point_matches(frictionless, zero.values, {}));
  EXPECT_FALSE(point_matches(frictionless, rough.values, {}));
  spec.b_t = 0.00452;
  const ParameterPoint with_friction = parameter_point(spec);
  EXPECT_TRUE(point_matches(with_friction.spec, rough.values, {}));
  EXPECT_FALSE(point_matches(with_friction.spec, plain.values, {}));
  spec.bulk_temperature = 0.003;
  const PointQuery warm = parse_point_query(
      {{"phi", "0.84"}, {"u", "0.364"}, {"b_t", "0.00452"}, {"bulk_temperature", "0.003"}}, {});
  EXPECT_TRUE(point_matches(parameter_point(spec).spec, warm.values, {}));
  EXPECT_FALSE(point_matches(parameter_point(spec).spec, rough.values, {}));
}

TEST(AggregateQuery, CouettePointsWithFrictionAreSelectedByBtOnly) {
  ExperimentSpec spec;
  spec.geometry = Geometry::Couette;
  spec.phi = 0.845;
  spec.R_1 = kCouetteDefaultR1;
  spec.R_2 = kCouetteDefaultR2;
  spec.Omega = 0.01;
  spec.seed = 1;
  spec.t_end = 100.0;
  const json frictionless = parameter_point(spec).spec;
  EXPECT_FALSE(frictionless.contains("b_t"));
  const json* defaults = &couette_point_defaults();
  const PointQuery plain = parse_point_query({{"phi", "0.845"}, {"Omega", "0.01"}}, {}, defaults);
  const PointQuery rough =
      parse_point_query({{"phi", "0.845"}, {"Omega", "0.01"}, {"b_t", "0.0375"}}, {}, defaults);
  spec.b_t = 0.0375;
  const json with_friction = parameter_point(spec).spec;
  EXPECT_TRUE(point_matches(frictionless, plain.values, {}));
  EXPECT_FALSE(point_matches(with_friction, plain.values, {}));
  EXPECT_TRUE(point_matches(with_friction, rough.values, {}));
  EXPECT_FALSE(point_matches(frictionless, rough.values, {}));
}

}  // namespace
}  // namespace shearflow
