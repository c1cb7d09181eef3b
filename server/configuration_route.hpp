#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace shearflow {

class Store;

// The answer of GET /api/v1/jobs/{id}/configuration: the particles of the job's latest
// checkpoint (positions, diameters, roles, x velocities) with the box, for the
// dashboard's configuration picture. Throws NotFoundError when there is no checkpoint.
nlohmann::json configuration_json(Store& store, const std::string& job_id);

}  // namespace shearflow
