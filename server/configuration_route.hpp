#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

namespace shearflow {

class Store;

// The answer of GET /api/v1/jobs/{id}/configuration: the particles of the job's latest
// checkpoint (positions, diameters, roles, velocities) with the cell, for the dashboard's
// configuration picture: the planar cell's box and walls, or the Couette cell's R_1, R_2,
// Omega, rotations done and tracer ids (docs/API.md). Throws NotFoundError when there is
// no checkpoint.
nlohmann::json configuration_json(Store& store, const std::string& job_id);
// The same from the stored checkpoint bytes of job `job_id`, planar or Couette by the
// checkpoint's format version.
nlohmann::json configuration_json(const std::string& job_id, std::span<const std::uint8_t> bytes);

}  // namespace shearflow
