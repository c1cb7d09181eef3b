#include "configuration_route.hpp"

#include <span>
#include <stdexcept>

#include "checkpoint.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {

namespace {

const char* role_name(ParticleRole role) {
  switch (role) {
    case ParticleRole::Bulk:
      return "bulk";
    case ParticleRole::BottomWall:
      return "bottom_wall";
    case ParticleRole::TopWall:
      return "top_wall";
    case ParticleRole::InnerRing:
      return "inner_ring";
    case ParticleRole::OuterRing:
      return "outer_ring";
  }
  return "bulk";
}

}  // namespace

nlohmann::json configuration_json(Store& store, const std::string& job_id) {
  const auto bytes = store.latest_checkpoint(job_id);
  if (!bytes) throw NotFoundError("job '" + job_id + "' has no checkpoint");
  SimulationState state;
  try {
    state = decode_checkpoint(std::span<const std::uint8_t>(*bytes));
  } catch (const std::invalid_argument& error) {
    // A stored checkpoint passed inspect_checkpoint on upload: failing now is a bug (500).
    throw std::runtime_error("job '" + job_id +
                             "': stored checkpoint does not decode: " + error.what());
  }
  const ParticleSystem& system = state.system;

  nlohmann::json roles = nlohmann::json::array();
  for (ParticleRole role : system.role) roles.push_back(role_name(role));
  return nlohmann::json{{"job_id", job_id},
                        {"time", static_cast<double>(state.step) * state.spec.dt},
                        {"step", state.step},
                        {"box_x", system.box_x},
                        {"L_y", state.spec.L_y},
                        {"top_wall_displacement", state.walls.top_displacement},
                        {"particles",
                         {{"x", system.x},
                          {"y", system.y},
                          {"d", system.diameter},
                          {"role", roles},
                          {"v_x", system.vx}}}};
}

}  // namespace shearflow
