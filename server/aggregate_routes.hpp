#pragma once

#include <string>

#include "aggregate_queries.hpp"

// The aggregate routes of docs/API.md ("Aggregates"): GET /api/v1/points and
// /api/v1/curves/* and /api/v1/tables/*, computed from the aggregate projections with
// the numerics of core/analysis. Kept free of HTTP: http_api.cpp passes the route name
// and the query parameters.
namespace shearflow {

class Store;

struct AggregateResponse {
  std::string content_type;  // application/json or text/csv
  std::string body;
};

// `route` is "points", "curves/NAME" or "tables/NAME". Throws std::invalid_argument
// (400) for a bad query, NotFoundError (404) for an unknown route or a query that
// matches no parameter point.
AggregateResponse answer_aggregate(Store& store, const std::string& route,
                                   const QueryParams& params);

}  // namespace shearflow
