#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "aggregate_projection.hpp"
#include "analysis/seed_groups.hpp"
#include "routes/routes.hpp"

namespace shearflow {

using nlohmann::json;
namespace an = analysis;

namespace {

// The comma-separated times of query 'times'; throws std::invalid_argument naming the item.
std::vector<double> asked_times(const PointQuery& query) {
  std::vector<double> asked;
  if (!query.options.contains("times")) return asked;
  const std::string& text = query.options.at("times");
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    const char* begin = item.c_str();
    char* end = nullptr;
    const double t = std::strtod(begin, &end);
    if (item.empty() || end != begin + item.size() || !std::isfinite(t)) {
      throw std::invalid_argument("query 'times' = \"" + text.substr(0, 100) + "\": \"" +
                                  item.substr(0, 40) + "\" is not a number");
    }
    asked.push_back(t);
    start = comma + 1;
  }
  return asked;
}

}  // namespace

// Ensemble profiles of one point at the sample times nearest the asked ones (default:
// 2.5 %, 5 %, 10 % and 100 % of the last), with the ensemble standard errors.
Answer profiles_route(Store& store, const PointQuery& query) {
  require_key(query, "phi");
  const std::vector<double> times = asked_times(query);
  const PointSummary point = single_point(all_points(store), query.values);
  const auto rows = ensemble_at_midpoints(store, point);
  const double u = point.spec.at("u").get<double>();
  const double scale = u != 0.0 ? u : 1.0;

  Answer answer;
  answer.body["point"] = point.spec;
  answer.body["key"] = point.key;
  answer.body["seeds"] = point.with_samples;
  answer.body["in_progress"] = point.in_progress;
  answer.body["u"] = u;
  answer.body["L_y"] = point.spec.at("L_y").get<double>();
  answer.body["curves"] = json::array();
  const std::size_t bins = rows.empty() ? 0 : rows.front().bins;
  const json centres = an::bin_centres(bins);
  answer.body["y_over_L_y"] = centres;
  answer.table =
      Table({"time", "seeds", "y_over_L_y", "v_x_over_u", "v_x_over_u_error", "phi", "phi_error",
             "dvy2", "dvy2_error", "phase_seeds", "dvy2_phase", "dvy2_phase_error"});
  if (rows.empty()) return answer;
  std::vector<double> asked = times;
  if (asked.empty()) {
    for (double fraction : {0.025, 0.05, 0.1, 1.0}) asked.push_back(fraction * rows.back().time);
  }
  std::set<std::int64_t> shown;
  for (double t : asked) {
    const auto nearest = std::min_element(
        rows.begin(), rows.end(),
        [t](const auto& a, const auto& b) { return std::abs(a.time - t) < std::abs(b.time - t); });
    if (!shown.insert(nearest->index).second) continue;
    const EnsembleSums& row = *nearest;
    const AggregateLayout layout{row.bins};
    const double n = static_cast<double>(row.seeds);
    const double phase_seeds =
        layout.samples_of(AggregateProfile::VelocityFluctuationPhase, row.sums, n);
    json curve = {{"time", row.time},
                  {"index", row.index},
                  {"seeds", row.seeds},
                  {"phase_seeds", phase_seeds}};
    auto profile = [&](AggregateProfile p, double divide, const std::string& name) {
      const double count = layout.samples_of(p, row.sums, n);
      json mean = json::array(), error = json::array();
      for (std::size_t b = 0; b < row.bins; ++b) {
        const std::size_t i = layout.profile(p) + b;
        mean.push_back(number(an::mean_from_sums(row.sums[i], count) / divide));
        error.push_back(
            number(an::standard_error_from_sums(row.sums[i], row.squares[i], count) / divide));
      }
      curve[name] = mean;
      curve[name + "_error"] = error;
    };
    profile(AggregateProfile::VelocityX, scale, "v_x_over_u");
    profile(AggregateProfile::PackingFraction, 1.0, "phi");
    profile(AggregateProfile::VelocityFluctuation, 1.0, "dvy2");
    profile(AggregateProfile::VelocityFluctuationPhase, 1.0, "dvy2_phase");
    json rows_of_curve = curve;
    rows_of_curve["y_over_L_y"] = centres;
    answer.table.add_rows(rows_of_curve, row.bins);
    answer.body["curves"].push_back(std::move(curve));
  }
  return answer;
}

// Time-averaged (t >= t_end / 2 of each seed) ensemble profiles, one per value of the
// varied key (Figs. 8, 9 and 12).
Answer steady_profiles_route(Store& store, const PointQuery& query) {
  require_key(query, "phi");
  const std::string vary = option_word(query, "vary", "omega", {"u", "omega"});
  const std::set<std::string> varied = varied_keys(query, vary);
  const auto points = select_points(all_points(store), query.values, varied, vary);
  if (points.empty()) no_match(query.values, varied);
  const bool with_wall = varied.contains("vibrated_wall");

  Answer answer;
  answer.body["vary"] = vary;
  answer.body["curves"] = json::array();
  answer.table = Table({vary});
  if (with_wall) answer.table.add_column("vibrated_wall");
  if (vary != "u") answer.table.add_column("u");
  for (const char* column :
       {"seeds", "y_over_L_y", "v_x_over_u", "v_x_over_u_error", "phi", "phi_error", "dvy2",
        "dvy2_error", "phase_seeds", "dvy2_phase", "dvy2_phase_error"}) {
    answer.table.add_column(column);
  }
  Summary summary;
  for (const auto& point : points) {
    const SteadyEstimate steady = steady_of(store, point);
    const double u = point.spec.at("u").get<double>();
    const double scale = u != 0.0 ? u : 1.0;
    json curve = {{vary, point.spec.at(vary)},
                  {"u", u},
                  {"point", point.spec},
                  {"key", point.key},
                  {"seeds", steady.seeds},
                  {"phase_seeds", steady.dvy2_phase.count},
                  {"in_progress", point.in_progress}};
    if (with_wall) curve["vibrated_wall"] = point.spec.at("vibrated_wall");
    const std::size_t bins = steady.v_x.mean.size();
    curve["y_over_L_y"] = an::bin_centres(bins);
    // A profile no job has (dvy2_phase of older samples) is all null.
    auto put = [&](const an::ProfileEstimate& profile, double divide, const std::string& name) {
      const bool present = profile.mean.size() == bins;
      json mean = json::array(), error = json::array();
      for (std::size_t b = 0; b < bins; ++b) {
        mean.push_back(present ? number(profile.mean[b] / divide) : json(nullptr));
        error.push_back(present ? number(profile.standard_error[b] / divide) : json(nullptr));
      }
      curve[name] = mean;
      curve[name + "_error"] = error;
    };
    put(steady.v_x, scale, "v_x_over_u");
    put(steady.phi, 1.0, "phi");
    put(steady.dvy2, 1.0, "dvy2");
    put(steady.dvy2_phase, 1.0, "dvy2_phase");
    answer.table.add_rows(curve, bins);
    summary.add(static_cast<std::int64_t>(steady.seeds), point.in_progress);
    answer.body["curves"].push_back(std::move(curve));
  }
  summary.put(answer.body);
  return answer;
}

}  // namespace shearflow
