#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "aggregate_projection.hpp"
#include "aggregate_queries.hpp"
#include "aggregate_routes.hpp"
#include "analysis/ensemble.hpp"
#include "analysis/nonlinearity.hpp"
#include "analysis/power_law_fit.hpp"
#include "json/spec_json.hpp"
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

  testing::TempDatabase file;
  testing::FakeClock clock;
  std::unique_ptr<Store> store;
};

TEST_F(AggregateTest, IncrementalSumsEqualTheEnsembleRecomputedFromSamples) {
  store->submit_sweep(relaxation_sweep({0.2, 0.4}, 3));
  run_jobs();
  const json profiles = get("curves/profiles", {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"},
                                                {"bin_height", "2"}, {"sample_interval", "1"},
                                                {"u", "0.4"}, {"times", "5,50,100"}});
  const auto ensemble = analysis::ensemble_average(samples_of(0.4));
  ASSERT_EQ(profiles["curves"].size(), 3u);
  EXPECT_EQ(profiles["seeds"], 3);
  EXPECT_FALSE(profiles["in_progress"].get<bool>());
  for (const auto& curve : profiles["curves"]) {
    const auto& e = ensemble.at(curve["index"].get<std::size_t>());
    EXPECT_DOUBLE_EQ(curve["time"].get<double>(), e.time);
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
  const json profiles = get("curves/profiles", {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"},
                                                {"bin_height", "2"}, {"sample_interval", "1"},
                                                {"u", "0.2"}, {"times", "1000"}});
  EXPECT_DOUBLE_EQ(profiles["curves"][0]["time"].get<double>(), 40.0);  // nearest stored
  EXPECT_TRUE(profiles["in_progress"].get<bool>());
}

TEST_F(AggregateTest, LinearizationTableEqualsTheOfflineComputation) {
  const std::vector<double> us = {0.1, 0.2, 0.4, 0.8};
  store->submit_sweep(relaxation_sweep(us, 4));
  run_jobs();
  const QueryParams query = {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"},
                             {"bin_height", "2"}, {"sample_interval", "1"}};
  const json table = get("tables/tl", query);
  ASSERT_EQ(table["rows"].size(), us.size());
  EXPECT_TRUE(table["t_s"].is_null());
  std::vector<double> offline_t_l;
  for (std::size_t i = 0; i < us.size(); ++i) {
    const json& row = table["rows"][i];
    EXPECT_DOUBLE_EQ(row["u"].get<double>(), us[i]);
    EXPECT_EQ(row["seeds"], 4);
    const auto seeds = samples_of(us[i]);
    analysis::NonlinearityOptions options;
    options.smoothing = 0.3;  // the route's defaults
    const auto curve = analysis::degree_of_nonlinearity(analysis::ensemble_average(seeds), options);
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
  }
  const auto fit = analysis::fit_linearization_power_law(us, offline_t_l, 0.0);
  ASSERT_FALSE(table["fit"].is_null());
  EXPECT_NEAR(table["fit"]["beta"].get<double>(), fit.beta, 1e-6 * std::abs(fit.beta));
  EXPECT_NEAR(table["fit"]["u_l"].get<double>(), fit.u_l, 1e-6);
  EXPECT_EQ(table["fit"]["t_s_source"], "assumed_zero");
  EXPECT_EQ(table["fit"]["points"], 4);

  const json with_t_s = get("tables/tl", [&] {
    QueryParams q = query;
    q.emplace("t_s", "2");
    return q;
  }());
  EXPECT_DOUBLE_EQ(with_t_s["t_s"].get<double>(), 2.0);
  EXPECT_EQ(with_t_s["fit"]["t_s_source"], "query");

  // The noise floor: seeds scatter v_x by 2e-3 U(-1, 1) relative, so the floor of 4
  // seeds is about sqrt(2 / pi) 1.2e-3 / sqrt(4) = 4.6e-4 (less with a window of samples).
  for (const auto& row : table["rows"]) {
    ASSERT_TRUE(row["noise_floor"].is_number()) << row.dump();
    EXPECT_GT(row["noise_floor"].get<double>(), 0.0);
    EXPECT_LT(row["noise_floor"].get<double>(), 2e-3);
    EXPECT_TRUE(row["resolved"].get<bool>());
  }

  // The nonlinearity curves carry the same t_l.
  const json curves = get("curves/nonlinearity", query);
  ASSERT_EQ(curves["series"].size(), us.size());
  for (std::size_t i = 0; i < us.size(); ++i) {
    EXPECT_DOUBLE_EQ(curves["series"][i]["t_l"].get<double>(), table["rows"][i]["t_l"].get<double>());
    EXPECT_EQ(curves["series"][i]["time"].size(), 100u);
  }
}

TEST_F(AggregateTest, SteadyStressIsThePerSeedTimeAverageOverTheSecondHalf) {
  store->submit_sweep(relaxation_sweep({0.2, 0.4}, 3));
  run_jobs();
  const json table = get("tables/stress", {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"},
                                           {"bin_height", "2"}, {"sample_interval", "1"}});
  ASSERT_EQ(table["rows"].size(), 2u);
  EXPECT_TRUE(table["sigma_0"].is_null());
  const auto offline = analysis::time_average_scalar(samples_of(0.4), analysis::ScalarQuantity::ShearStress,
                                                     analysis::TimeWindow{50.0, 100.0});
  EXPECT_NEAR(table["rows"][1]["stress"].get<double>(), offline.mean, 1e-12 * offline.mean);
  EXPECT_NEAR(table["rows"][1]["stress_error"].get<double>(), offline.standard_error,
              1e-6 * offline.standard_error);
  EXPECT_EQ(table["rows"][1]["seeds"], 3);

  const json delta = get("tables/delta_t", {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"},
                                            {"bin_height", "2"}, {"sample_interval", "1"},
                                            {"u", "0.2"}});
  // 4 bins cannot leave 1 out and average 2 at each wall: no Delta T, but a row.
  ASSERT_EQ(delta["rows"].size(), 1u);
  EXPECT_TRUE(delta["rows"][0]["delta_T"].is_null());
}

TEST_F(AggregateTest, SteadyProfilesAreTheSeedMeanOfEachSeedsSecondHalfAverage) {
  store->submit_sweep(relaxation_sweep({0.2, 0.4}, 3));
  run_jobs();
  const json curves = get("curves/steady_profiles", {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"},
                                                    {"bin_height", "2"}, {"sample_interval", "1"},
                                                    {"vary", "u"}});
  ASSERT_EQ(curves["curves"].size(), 2u);
  const json& curve = curves["curves"][1];
  EXPECT_DOUBLE_EQ(curve["u"].get<double>(), 0.4);
  EXPECT_EQ(curve["seeds"], 3);
  // Offline: each seed's time average over t in [50, 100], then the mean over seeds.
  const auto seeds = samples_of(0.4);
  const analysis::TimeWindow second_half{50.0, 100.0};
  const auto v_x = analysis::time_average_profile(seeds, analysis::ProfileQuantity::VelocityX, second_half);
  const auto dvy2 =
      analysis::time_average_profile(seeds, analysis::ProfileQuantity::VelocityFluctuation, second_half);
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

  const QueryParams point = {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"}, {"bin_height", "2"},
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
  const AggregateResponse csv = answer_aggregate(
      *store, "tables/tl",
      {{"phi", "0.85"}, {"L_y", "8"}, {"aspect", "1"}, {"bin_height", "2"},
       {"sample_interval", "1"}, {"format", "csv"}});
  EXPECT_EQ(csv.content_type, "text/csv");
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')),
            "u,seeds,in_progress,t_l,t_l_error,t_s,reached_fraction,A,beta,beta_error,u_l,u_l_error,"
            "noise_floor,resolved,reference_drift");
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 4);
  const AggregateResponse points = answer_aggregate(*store, "points", {{"format", "csv"}});
  EXPECT_EQ(points.body.substr(0, 31), "key,seeds,completed,in_progress");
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

}  // namespace
}  // namespace shearflow
