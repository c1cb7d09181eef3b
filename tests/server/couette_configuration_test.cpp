// The Couette cell's configuration (docs/API.md): a real Couette job's checkpoint, run by
// the core and stored as a worker stores it, served by GET /api/v1/jobs/{id}/configuration
// and GET /api/v1/tables/couette_configuration through the real HTTP server.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "couette_checkpoint.hpp"
#include "http_api.hpp"
#include "json/spec_json.hpp"
#include "progress_meter.hpp"
#include "served_store_test.hpp"
#include "simulation.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

// A small annulus (R_1 = 4, R_2 = 10: about 300 disks), two seeds, a sample every 25 steps.
json couette_sweep() {
  return json{{"name", "couette configuration"},
              {"base",
               {{"geometry", "couette"},
                {"phi", 0.845},
                {"R_1", 4.0},
                {"R_2", 10.0},
                {"Omega", 0.01},
                {"bin_height", 2.0},
                {"sample_interval", 0.25},
                {"t_end", 1.0}}},
              {"seeds", 2}};
}

const std::string kPoint = "phi=0.845&Omega=0.01&R_1=4&R_2=10&bin_height=2&sample_interval=0.25";

// What the test ran of a job: its id, and the state of its checkpoint (empty if none).
struct RunJob {
  std::string job_id;
  std::int64_t seed = 0;
  CouetteState state;
};

class CouetteConfigurationTest : public testing::ServedStoreTest {
 protected:
  void SetUp() override {
    start(StoreOptions{3600.0, 3});
    store->submit_sweep(couette_sweep());
  }

  // Leases the next job and, when `steps` > 0, runs it that far with the core, storing its
  // samples and its checkpoint as a worker does.
  RunJob run_next_job(std::uint64_t steps) {
    const auto lease = store->lease("w:1");
    EXPECT_TRUE(lease);
    RunJob job{lease->job_id, lease->spec.at("seed").get<std::int64_t>(), {}};
    if (steps == 0) return job;
    Simulation simulation(spec_from_json(lease->spec));
    json samples = json::array();
    simulation.advance(steps, [&](const Sample& s) { samples.push_back(sample_to_json(s)); });
    store->store_samples(job.job_id, lease->attempt, samples);
    const auto bytes = simulation.checkpoint();
    EXPECT_TRUE(store->store_checkpoint(job.job_id, lease->attempt, bytes).stored);
    job.state = decode_couette_checkpoint(bytes);
    return job;
  }
};

std::size_t count_of(const json& roles, const std::string& role) {
  const auto list = roles.get<std::vector<std::string>>();
  return static_cast<std::size_t>(std::count(list.begin(), list.end(), role));
}

TEST_F(CouetteConfigurationTest, JobConfigurationServesTheCouetteCheckpoint) {
  const RunJob job = run_next_job(50);  // two samples
  const ParticleSystem& system = job.state.system;
  const std::vector<std::int32_t>& tracers = job.state.tracers;

  const json answer = get_json("/api/v1/jobs/" + job.job_id + "/configuration");
  EXPECT_EQ(answer.at("geometry"), "couette");
  EXPECT_EQ(answer.at("job_id"), job.job_id);
  EXPECT_EQ(answer.at("step").get<std::uint64_t>(), 50u);
  EXPECT_DOUBLE_EQ(answer.at("time").get<double>(), 0.5);
  // Omega t / 2 pi at t = 0.5 (8e-4), up to rounding (1e-17).
  EXPECT_NEAR(answer.at("rotations").get<double>(), 0.01 * 0.5 / (2.0 * std::numbers::pi), 1e-17);
  EXPECT_EQ(answer.at("R_1").get<double>(), 4.0);
  EXPECT_EQ(answer.at("R_2").get<double>(), 10.0);
  EXPECT_EQ(answer.at("Omega").get<double>(), 0.01);
  EXPECT_EQ(answer.at("tracers").get<std::vector<std::int32_t>>(), tracers);
  EXPECT_EQ(tracers.size(), 4u);  // two by the outer ring, two by the inner one

  const json& particles = answer.at("particles");
  for (const char* key : {"x", "y", "d", "role", "v_x", "v_y"})
    EXPECT_EQ(particles.at(key).size(), system.size()) << key;
  EXPECT_EQ(particles.at("x").get<std::vector<double>>(), system.x);
  EXPECT_EQ(particles.at("y").get<std::vector<double>>(), system.y);
  EXPECT_EQ(particles.at("v_y").get<std::vector<double>>(), system.vy);
  EXPECT_EQ(particles.at("d").get<std::vector<double>>(), system.diameter);
  const json& roles = particles.at("role");
  EXPECT_EQ(count_of(roles, "inner_ring"), system.count(ParticleRole::InnerRing));
  EXPECT_EQ(count_of(roles, "outer_ring"), system.count(ParticleRole::OuterRing));
  EXPECT_EQ(count_of(roles, "bulk"), system.count(ParticleRole::Bulk));
  EXPECT_GT(system.count(ParticleRole::InnerRing), 0u);
  EXPECT_GT(system.count(ParticleRole::OuterRing), 0u);
  for (std::int32_t id : tracers) EXPECT_EQ(roles.at(id), "bulk") << id;
}

TEST_F(CouetteConfigurationTest, JobConfigurationIsNotFoundNamingTheJobWithoutCheckpoint) {
  const RunJob job = run_next_job(0);
  const auto reply = get("/api/v1/jobs/" + job.job_id + "/configuration");
  EXPECT_EQ(reply.status, 404);
  EXPECT_NE(reply.body.find(job.job_id), std::string::npos) << reply.body;
}

TEST_F(CouetteConfigurationTest, PointRouteServesTheFirstSeedWithACheckpointAndItsCsv) {
  const RunJob first = run_next_job(0);  // leased, never checkpointed
  const RunJob second = run_next_job(25);
  const json answer = get_json("/api/v1/tables/couette_configuration?" + kPoint);
  EXPECT_EQ(answer.at("job_id"), second.job_id);
  EXPECT_EQ(answer.at("seed"), second.seed);
  EXPECT_EQ(answer.at("seeds"), 2);
  EXPECT_EQ(answer.at("point").at("geometry"), "couette");
  EXPECT_EQ(answer.at("step").get<std::uint64_t>(), 25u);
  EXPECT_EQ(answer.at("tracers").get<std::vector<std::int32_t>>(), second.state.tracers);
  EXPECT_EQ(answer.at("particles").at("x").size(), second.state.system.size());
  // The job route serves the same configuration.
  json job_answer = get_json("/api/v1/jobs/" + second.job_id + "/configuration");
  for (const char* key : {"particles", "tracers", "rotations", "R_1", "R_2", "step"})
    EXPECT_EQ(answer.at(key), job_answer.at(key)) << key;

  // CSV: a header, then one row per particle; tracer k's row says k.
  const auto csv = get("/api/v1/tables/couette_configuration?" + kPoint + "&format=csv");
  ASSERT_EQ(csv.status, 200) << csv.body;
  std::istringstream lines(csv.body);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "job_id,seed,step,rotations,id,role,tracer,x,y,d,v_x,v_y");
  std::vector<std::string> rows;
  while (std::getline(lines, line))
    if (!line.empty()) rows.push_back(line);
  ASSERT_EQ(rows.size(), second.state.system.size());
  const auto tracer = static_cast<std::size_t>(second.state.tracers.at(1));
  std::ostringstream prefix, middle;
  prefix << second.job_id << ',' << second.seed << ",25,";
  middle << ',' << tracer << ",bulk,1,";
  const std::string& row = rows.at(tracer);
  EXPECT_EQ(row.rfind(prefix.str(), 0), 0u) << row;
  EXPECT_NE(row.find(middle.str()), std::string::npos) << row;

  // The first seed's job, asked for, has no checkpoint yet: 404 naming it.
  const auto none = get("/api/v1/tables/couette_configuration?" + kPoint + "&job=" + first.job_id);
  EXPECT_EQ(none.status, 404);
  EXPECT_NE(none.body.find(first.job_id), std::string::npos) << none.body;
  EXPECT_NE(none.body.find("no checkpoint"), std::string::npos) << none.body;
  EXPECT_EQ(get_json("/api/v1/tables/couette_configuration?" + kPoint + "&job=" + second.job_id)
                .at("job_id"),
            second.job_id);
}

TEST_F(CouetteConfigurationTest, PointRouteNamesTheMissingPointAndTheBadKey) {
  run_next_job(25);
  const auto other_point = get("/api/v1/tables/couette_configuration?phi=0.9&Omega=0.01");
  EXPECT_EQ(other_point.status, 404);
  EXPECT_NE(other_point.body.find("no Couette point matches"), std::string::npos)
      << other_point.body;
  EXPECT_NE(other_point.body.find("0.9"), std::string::npos) << other_point.body;

  const auto no_job = get("/api/v1/tables/couette_configuration?" + kPoint + "&job=nope");
  EXPECT_EQ(no_job.status, 404);
  EXPECT_NE(no_job.body.find("'nope'"), std::string::npos) << no_job.body;

  for (const auto& [query, key] :
       {std::pair{kPoint + "&u=0.1", "'u'"}, std::pair{kPoint + "&rotations=2", "'rotations'"},
        std::pair{std::string("phi=0.845&R_1=4"), "'Omega'"},
        std::pair{kPoint + "&format=xml", "'format'"}}) {
    const auto reply = get("/api/v1/tables/couette_configuration?" + query);
    EXPECT_EQ(reply.status, 400) << query;
    EXPECT_NE(reply.body.find(key), std::string::npos) << query << ": " << reply.body;
  }
}

}  // namespace
}  // namespace shearflow
