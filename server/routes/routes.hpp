#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "aggregate_queries.hpp"
#include "analysis/yield_stress.hpp"
#include "routes/route_support.hpp"

// The aggregate routes of docs/API.md, one file per family; each selects points, calls
// core/analysis and fills an Answer. aggregate_routes.cpp names them and their options.
namespace shearflow {

class Store;

// points_route.cpp: GET /api/v1/points
Answer points_route(Store& store, const PointQuery& query);

// profile_routes.cpp: curves/profiles (one point at chosen times), curves/steady_profiles
Answer profiles_route(Store& store, const PointQuery& query);
Answer steady_profiles_route(Store& store, const PointQuery& query);

// linearization_routes.cpp: curves/nonlinearity, tables/tl (with the Eq. (6) fit),
// tables/tl_phi and tables/tl_bn (vary = "phi" or "b_n")
Answer nonlinearity_route(Store& store, const PointQuery& query);
Answer tl_route(Store& store, const PointQuery& query);
Answer tl_vary_route(Store& store, const PointQuery& query, const std::string& vary);

// yield_routes.cpp: tables/stress (with sigma_0), curves/strain
Answer stress_route(Store& store, const PointQuery& query);
Answer strain_route(Store& store, const PointQuery& query);

// shear_wave_routes.cpp: tables/ts
Answer ts_route(Store& store, const PointQuery& query);
// t_s for a point of the shear cell from the shear-wave point of the same phi and L_y
// (see the definition); nullopt when there is none or it has no u_s yet.
std::optional<double> shear_wave_t_s(Store& store, const std::vector<PointSummary>& all,
                                     const nlohmann::json& values);

// temperature_routes.cpp: tables/delta_t
Answer delta_t_route(Store& store, const PointQuery& query);

// glass_routes.cpp: tables/tg (tau(T), the Vogel-Fulcher fit and T_g of glass points)
Answer tg_route(Store& store, const PointQuery& query);

// couette_routes.cpp: the Couette cell's routes, whose queries take the Couette point's
// keys (couette_point_defaults): curves/couette (Fig. 14), tables/couette_band (with
// `vary`) and curves/couette_tracers (Fig. 13), from the stored samples of a point's jobs;
// tables/couette_configuration (Fig. 13's disks): the latest checkpoint of a seed's job.
extern const std::set<std::string> kCouetteProfileOptions;
Answer couette_route(Store& store, const PointQuery& query);
Answer couette_band_route(Store& store, const PointQuery& query);
Answer couette_tracers_route(Store& store, const PointQuery& query);
Answer couette_configuration_route(Store& store, const PointQuery& query);

}  // namespace shearflow
