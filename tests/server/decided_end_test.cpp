// Yield runs that end once decided (spec end_at = decided, core/run_end.hpp): the store
// completes them with fewer samples than their t_end holds, only on a checkpoint that
// says the run ended, and curves/strain classifies them and cuts their mean curve.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "aggregate_routes.hpp"
#include "decided_yield_sweep.hpp"
#include "json/spec_json.hpp"
#include "server_test_support.hpp"
#include "simulation.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

using testing::decided_yield_sweep;

class DecidedEndTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store = std::make_unique<Store>(file.path(), StoreOptions{3600.0, 3}, clock.function());
  }

  // Runs the leased job's simulation to its end, uploads its samples and final checkpoint
  // as the worker does; returns the simulation's decision.
  RunDecision run_leased(const LeaseGrant& lease, bool upload_checkpoint = true) {
    Simulation simulation(spec_from_json(lease.spec));
    json batch = json::array();
    simulation.advance(UINT64_MAX, [&](const Sample& s) { batch.push_back(sample_to_json(s)); });
    store->store_samples(lease.job_id, lease.attempt, batch);
    if (upload_checkpoint)
      store->store_checkpoint(lease.job_id, lease.attempt, simulation.checkpoint());
    return simulation.decision();
  }

  json strain_curves() {
    return json::parse(
        answer_aggregate(*store, "curves/strain",
                         {{"phi", "0.9"}, {"L_y", "16"}, {"aspect", "0.6"}, {"dt", "0.04"}})
            .body);
  }

  testing::TempDatabase file;
  testing::FakeClock clock;
  std::unique_ptr<Store> store;
};

TEST_F(DecidedEndTest, ARunThatEndedOnceDecidedCompletesWithItsFewerSamples) {
  store->submit_sweep(decided_yield_sweep({4e-3}, 2));
  const auto lease = store->lease("w");
  ASSERT_TRUE(lease);
  EXPECT_EQ(run_leased(*lease), RunDecision::Flows);
  store->complete(lease->job_id, lease->attempt);
  const JobRecord job = store->job(lease->job_id);
  EXPECT_EQ(job.state, JobState::Completed);
  EXPECT_LT(job.samples_stored, job.samples_expected);
  EXPECT_LT(job.progress_time, job.t_end);  // where the run ended
}

TEST_F(DecidedEndTest, FewerSamplesWithoutACheckpointThatEndsTheRunAreStillMissing) {
  store->submit_sweep(decided_yield_sweep({4e-3}, 2));
  const auto lease = store->lease("w");
  run_leased(*lease, false);
  try {
    store->complete(lease->job_id, lease->attempt);
    FAIL() << "completed with fewer samples and no decided checkpoint";
  } catch (const ConflictError& error) {
    EXPECT_EQ(error.code(), "samples_missing");
  }
  EXPECT_EQ(store->job(lease->job_id).state, JobState::Running);
}

TEST_F(DecidedEndTest, StrainCurvesClassifyRunsEndedOnceDecided) {
  store->submit_sweep(decided_yield_sweep({5e-4, 4e-3}, 2));
  while (const auto lease = store->lease("w")) {
    EXPECT_NE(run_leased(*lease), RunDecision::Open);
    store->complete(lease->job_id, lease->attempt);
  }
  const json strain = strain_curves();
  ASSERT_EQ(strain["series"].size(), 2u);
  const json& rest = strain["series"][0];
  const json& flowing = strain["series"][1];
  EXPECT_EQ(rest["outcome"], "stopped");
  EXPECT_EQ(rest["stopped_seeds"], 2);
  EXPECT_EQ(flowing["outcome"], "flows");
  EXPECT_EQ(flowing["flows_seeds"], 2);
  for (const json& seed : flowing["seed_outcomes"]) {
    EXPECT_EQ(seed["ended_early"], true);
    EXPECT_GE(seed["final_strain"].get<double>(), 20.0);
  }
  // The flowing mean ends where its first seed ended: every point holds both seeds.
  double first_end = HUGE_VAL;
  for (const auto& job : store->jobs({})) {
    if (spec_from_json(job.spec).stress == 4e-3) first_end = std::min(first_end, job.progress_time);
  }
  EXPECT_DOUBLE_EQ(flowing["time"].back().get<double>(), first_end);
  EXPECT_EQ(flowing["seeds"], 2);
  // The resting mean goes on to the later seed's end, the earlier held at its last strain.
  const auto rest_seeds = rest["seed_outcomes"];
  const double held_mean =
      (rest_seeds[0]["final_strain"].get<double>() + rest_seeds[1]["final_strain"].get<double>()) /
      2.0;
  EXPECT_NEAR(rest["strain"].back().get<double>(), held_mean, 1e-12);
  EXPECT_EQ(strain["run_end"]["flow_strain"], 20.0);
}

}  // namespace
}  // namespace shearflow
