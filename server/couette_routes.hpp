#pragma once

#include <optional>
#include <string>

#include "aggregate_queries.hpp"
#include "aggregate_routes.hpp"

// The Couette cell's aggregate routes (docs/API.md, "Couette cell"): GET
// /api/v1/curves/couette (Fig. 14), /api/v1/tables/couette_band and
// /api/v1/curves/couette_tracers (Fig. 13), computed from the stored samples of a point's
// jobs with core/analysis/couette_profiles. Kept free of HTTP, as aggregate_routes.
namespace shearflow {

class Store;

// The answer when `route` is one of the Couette routes ("curves/couette",
// "tables/couette_band", "curves/couette_tracers"), nullopt for any other. Throws
// std::invalid_argument (400) for a bad query and NotFoundError (404) for a query that
// matches no Couette point.
std::optional<AggregateResponse> answer_couette(Store& store, const std::string& route,
                                                const QueryParams& params);

}  // namespace shearflow
