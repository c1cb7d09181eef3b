#include "aggregate_routes.hpp"

#include <functional>
#include <map>
#include <set>

#include "routes/routes.hpp"
#include "store_errors.hpp"

namespace shearflow {

namespace {

// A route: the options its query may carry besides spec keys, its answer, and the spec
// keys its query may name with their defaults (null: the planar cell's).
struct AggregateRoute {
  std::set<std::string> options;
  std::function<Answer(Store&, const PointQuery&)> answer;
  const nlohmann::json* defaults = nullptr;
};

const std::map<std::string, AggregateRoute>& aggregate_routes() {
  static const std::map<std::string, AggregateRoute> routes = {
      {"points", {{"format", "sweep"}, points_route}},
      {"curves/profiles", {{"format", "times"}, profiles_route}},
      {"curves/nonlinearity", {with(kAnalysisOptions, {"vary"}), nonlinearity_route}},
      {"curves/strain", {{"format"}, strain_route}},
      {"curves/steady_profiles", {{"format", "vary"}, steady_profiles_route}},
      {"tables/tl", {with(kAnalysisOptions, {"t_s"}), tl_route}},
      {"tables/tl_phi",
       {kAnalysisOptions,
        [](Store& s, const PointQuery& q) { return tl_vary_route(s, q, "phi"); }}},
      {"tables/tl_bn",
       {kAnalysisOptions,
        [](Store& s, const PointQuery& q) { return tl_vary_route(s, q, "b_n"); }}},
      {"tables/stress", {{"format", "vary"}, stress_route}},
      {"tables/delta_t", {{"format", "threshold", "excluded_bins"}, delta_t_route}},
      {"tables/ts", {{"format", "sweep"}, ts_route}},
      {"tables/tg", {{"format", "sweep"}, tg_route}},
      {"curves/couette", {kCouetteProfileOptions, couette_route, &couette_point_defaults()}},
      {"tables/couette_band",
       {with(kCouetteProfileOptions, {"vary"}), couette_band_route, &couette_point_defaults()}},
      {"curves/couette_tracers",
       {{"format", "rotations", "job"}, couette_tracers_route, &couette_point_defaults()}},
      {"tables/couette_configuration",
       {{"format", "job"}, couette_configuration_route, &couette_point_defaults()}},
  };
  return routes;
}

}  // namespace

AggregateResponse answer_aggregate(Store& store, const std::string& route,
                                   const QueryParams& params) {
  const auto& routes = aggregate_routes();
  const auto it = routes.find(route);
  if (it == routes.end()) throw NotFoundError("no route GET /api/v1/" + route);
  const PointQuery query = parse_point_query(params, it->second.options, it->second.defaults);
  const bool csv = wants_csv(query);
  const Answer answer = it->second.answer(store, query);
  if (csv) return {"text/csv", answer.table.csv()};
  return {"application/json", answer.body.dump()};
}

}  // namespace shearflow
