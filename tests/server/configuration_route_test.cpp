#include "configuration_route.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>

#include "checkpoint.hpp"
#include "json/spec_json.hpp"
#include "server_test_support.hpp"
#include "simulation.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

class ConfigurationRoute : public ::testing::Test {
 protected:
  void SetUp() override {
    store = std::make_unique<Store>(file.path(), StoreOptions{30.0, 3}, clock.function());
    store->submit_sweep(testing::small_sweep());
    lease = store->lease("w");
    ASSERT_TRUE(lease);
  }

  testing::TempDatabase file;
  testing::FakeClock clock;
  std::unique_ptr<Store> store;
  std::optional<LeaseGrant> lease;
};

TEST_F(ConfigurationRoute, AnswersNotFoundBeforeTheFirstCheckpoint) {
  EXPECT_THROW(configuration_json(*store, lease->job_id), NotFoundError);
}

TEST_F(ConfigurationRoute, GivesEveryParticleOfTheLatestCheckpoint) {
  Simulation simulation(spec_from_json(lease->spec));
  simulation.advance(50, [](const Sample&) {});  // two samples of small_sweep
  const auto bytes = simulation.checkpoint();
  store->store_samples(lease->job_id, 1, testing::fake_samples(0, 2));
  ASSERT_TRUE(store->store_checkpoint(lease->job_id, 1, bytes).stored);
  const SimulationState state = decode_checkpoint(bytes);

  const json answer = configuration_json(*store, lease->job_id);
  EXPECT_EQ(answer.at("job_id"), lease->job_id);
  EXPECT_EQ(answer.at("geometry"), "planar");
  EXPECT_EQ(answer.at("step").get<std::uint64_t>(), 50u);
  EXPECT_DOUBLE_EQ(answer.at("time").get<double>(), 50 * state.spec.dt);
  EXPECT_DOUBLE_EQ(answer.at("box_x").get<double>(), state.system.box_x);
  EXPECT_DOUBLE_EQ(answer.at("L_y").get<double>(), state.spec.L_y);
  const json& particles = answer.at("particles");
  const std::size_t n = state.system.size();
  for (const char* key : {"x", "y", "d", "role", "v_x"})
    EXPECT_EQ(particles.at(key).size(), n) << key;
  EXPECT_EQ(particles.at("x").get<std::vector<double>>(), state.system.x);
  EXPECT_EQ(particles.at("v_x").get<std::vector<double>>(), state.system.vx);
  EXPECT_EQ(particles.at("d").get<std::vector<double>>(), state.system.diameter);
  const auto roles = particles.at("role").get<std::vector<std::string>>();
  EXPECT_EQ(static_cast<std::size_t>(std::count(roles.begin(), roles.end(), "top_wall")),
            state.system.count(ParticleRole::TopWall));
  EXPECT_EQ(static_cast<std::size_t>(std::count(roles.begin(), roles.end(), "bottom_wall")),
            state.system.count(ParticleRole::BottomWall));
  EXPECT_EQ(static_cast<std::size_t>(std::count(roles.begin(), roles.end(), "bulk")),
            state.system.count(ParticleRole::Bulk));
}

}  // namespace
}  // namespace shearflow
