#include "configuration_route.hpp"

#include <span>
#include <stdexcept>

#include "checkpoint.hpp"
#include "couette_checkpoint.hpp"
#include "couette_observables.hpp"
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

nlohmann::json role_names(const ParticleSystem& system) {
  nlohmann::json roles = nlohmann::json::array();
  for (ParticleRole role : system.role) roles.push_back(role_name(role));
  return roles;
}

nlohmann::json planar_configuration(const std::string& job_id, const SimulationState& state) {
  const ParticleSystem& system = state.system;
  return nlohmann::json{{"job_id", job_id},
                        {"geometry", to_string(state.spec.geometry)},
                        {"time", static_cast<double>(state.step) * state.spec.dt},
                        {"step", state.step},
                        {"box_x", system.box_x},
                        {"L_y", state.spec.L_y},
                        {"top_wall_displacement", state.walls.top_displacement},
                        {"particles",
                         {{"x", system.x},
                          {"y", system.y},
                          {"d", system.diameter},
                          {"role", role_names(system)},
                          {"v_x", system.vx}}}};
}

// Positions about the centre of the rings; rotations = Omega t / 2 pi, as in the samples.
nlohmann::json couette_configuration(const std::string& job_id, const CouetteState& state) {
  const ParticleSystem& system = state.system;
  const double time = static_cast<double>(state.step) * state.spec.dt;
  return nlohmann::json{{"job_id", job_id},
                        {"geometry", to_string(state.spec.geometry)},
                        {"time", time},
                        {"step", state.step},
                        {"rotations", couette_rotations(state.spec, time)},
                        {"R_1", state.spec.R_1},
                        {"R_2", state.spec.R_2},
                        {"Omega", state.spec.Omega},
                        {"tracers", state.tracers},
                        {"particles",
                         {{"x", system.x},
                          {"y", system.y},
                          {"d", system.diameter},
                          {"role", role_names(system)},
                          {"v_x", system.vx},
                          {"v_y", system.vy}}}};
}

}  // namespace

nlohmann::json configuration_json(const std::string& job_id, std::span<const std::uint8_t> bytes) {
  try {
    if (inspect_checkpoint(bytes).format_version == kCouetteCheckpointFormatVersion) {
      return couette_configuration(job_id, decode_couette_checkpoint(bytes));
    }
    return planar_configuration(job_id, decode_checkpoint(bytes));
  } catch (const std::invalid_argument& error) {
    // A stored checkpoint passed check_checkpoint_decodes on upload: failing now is a bug
    // (500).
    throw std::runtime_error("job '" + job_id +
                             "': stored checkpoint does not decode: " + error.what());
  }
}

nlohmann::json configuration_json(Store& store, const std::string& job_id) {
  const auto bytes = store.latest_checkpoint(job_id);
  if (!bytes) throw NotFoundError("job '" + job_id + "' has no checkpoint");
  return configuration_json(job_id, std::span<const std::uint8_t>(*bytes));
}

}  // namespace shearflow
