#pragma once

#include <optional>

#include "aggregate_queries.hpp"
#include "aggregate_routes.hpp"

namespace shearflow {

class Store;

// GET /api/v1/tables/tg (docs/API.md): tau(T) of the glass-protocol points matching the
// query (phi=..., any spec key; sweep=ID; format=json|csv) and each point's Vogel-Fulcher
// fit and T_g (glass_table.hpp's convention), from core/analysis/glass_table.hpp. Throws
// std::invalid_argument for a bad query and NotFoundError when no glass point matches.
AggregateResponse answer_glass_table(Store& store, const QueryParams& params);

}  // namespace shearflow
