#include <limits>
#include <stdexcept>

#include "analysis/linearization_table.hpp"
#include "analysis/temperature_difference.hpp"
#include "routes/routes.hpp"
#include "spec.hpp"

namespace shearflow {

using nlohmann::json;
namespace an = analysis;

namespace {

json threshold_json(const an::TemperatureThreshold& threshold) {
  return {{"largest_linear", number(threshold.largest_linear)},
          {"smallest_nonlinear", number(threshold.smallest_nonlinear)},
          {"consistent", threshold.consistent}};
}

// Delta T of a steady temperature profile from the hot wall; NaN for no profile or too
// few bins.
an::Estimate difference(const an::ProfileEstimate& profile, VibratedWall wall, bool with_wall_bin) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  an::Estimate delta{nan, nan, profile.count};
  if (profile.count == 0 || profile.mean.empty()) return delta;
  an::TemperatureDifferenceOptions choice;
  choice.include_hot_wall_bin = with_wall_bin;
  try {
    delta = an::temperature_difference(profile, an::hot_wall(wall), choice);
  } catch (const std::invalid_argument&) {
    // too few bins
  }
  return delta;
}

}  // namespace

// Delta T per vibrated point from both temperature definitions (dvy2: variance over each
// sample interval; dvy2_phase: about the mean at the same vibration phase), each with
// and without the hot wall's own bin, and the Delta T_0 bracket from the steady profiles'
// shapes.
Answer delta_t_route(Store& store, const PointQuery& query) {
  require_key(query, "phi");
  const an::LinearizationOptions options = linearization_options(query);
  const std::set<std::string> varied = varied_keys(query, "omega");
  const auto points = select_points(all_points(store), query.values, varied, "omega");
  if (points.empty()) no_match(query.values, varied);
  Answer answer;
  answer.body["rows"] = json::array();
  answer.table = Table({"omega", "vibrated_wall", "delta_T", "delta_T_error", "seeds",
                        "in_progress", "delta_T_with_wall_bin", "delta_T_with_wall_bin_error",
                        "phase_seeds", "delta_T_phase", "delta_T_phase_error",
                        "delta_T_phase_with_wall_bin", "delta_T_phase_with_wall_bin_error",
                        "nonlinearity", "nonlinearity_noise_floor", "shape"});
  Summary summary;
  std::vector<an::ProfileShapePoint> shapes_old, shapes_phase;
  for (const auto& point : points) {
    const SteadyEstimate steady = steady_of(store, point);
    const VibratedWall wall =
        parse_vibrated_wall(point.spec.at("vibrated_wall").get<std::string>());
    const an::Estimate old_delta = difference(steady.dvy2, wall, false);
    const an::Estimate old_with_bin = difference(steady.dvy2, wall, true);
    const an::Estimate phase_delta = difference(steady.dvy2_phase, wall, false);
    const an::Estimate phase_with_bin = difference(steady.dvy2_phase, wall, true);
    const an::SteadyShape shape =
        an::steady_shape(steady.v_x, point.spec.at("u").get<double>(), options.threshold,
                         options.nonlinearity.excluded_bins);
    if (shape.nonlinear) {
      shapes_old.push_back({old_delta.mean, *shape.nonlinear});
      shapes_phase.push_back({phase_delta.mean, *shape.nonlinear});
    }
    const json entry = {
        {"omega", point.spec.at("omega")},
        {"vibrated_wall", point.spec.at("vibrated_wall")},
        {"delta_T", number(old_delta.mean)},
        {"delta_T_error", number(old_delta.standard_error)},
        {"seeds", steady.seeds},
        {"in_progress", point.in_progress},
        {"delta_T_with_wall_bin", number(old_with_bin.mean)},
        {"delta_T_with_wall_bin_error", number(old_with_bin.standard_error)},
        {"phase_seeds", steady.dvy2_phase.count},
        {"delta_T_phase", number(phase_delta.mean)},
        {"delta_T_phase_error", number(phase_delta.standard_error)},
        {"delta_T_phase_with_wall_bin", number(phase_with_bin.mean)},
        {"delta_T_phase_with_wall_bin_error", number(phase_with_bin.standard_error)},
        {"nonlinearity", number(shape.nonlinearity)},
        {"nonlinearity_noise_floor", number(shape.noise_floor)},
        {"shape",
         shape.nonlinear ? json(*shape.nonlinear ? "nonlinear" : "linear") : json("unresolved")}};
    answer.table.add_row(entry);
    answer.body["rows"].push_back(entry);
    summary.add(static_cast<std::int64_t>(steady.seeds), point.in_progress);
  }
  answer.body["threshold"] = options.threshold;
  answer.body["delta_T_0"] = {
      {"dvy2_phase", threshold_json(an::temperature_threshold(shapes_phase))},
      {"dvy2", threshold_json(an::temperature_threshold(shapes_old))}};
  summary.put(answer.body);
  return answer;
}

}  // namespace shearflow
