#include <set>
#include <stdexcept>

#include "analysis/linearization_table.hpp"
#include "analysis/power_law_fit.hpp"
#include "routes/routes.hpp"
#include "store.hpp"

namespace shearflow {

using nlohmann::json;
namespace an = analysis;

namespace {

// The failed checks as served: their names joined by ';', null when resolved.
json unresolved_reason(const an::LinearizationEstimate& row) {
  if (row.unresolved.empty()) return nullptr;
  std::string reason;
  for (an::Unresolved r : row.unresolved) {
    if (!reason.empty()) reason += ';';
    reason += an::unresolved_name(r);
  }
  return reason;
}

// The per-row columns of a t_l table, as JSON keys.
json estimate_json(const an::LinearizationEstimate& row) {
  return {{"seeds", row.seeds},
          {"t_l", number(row.t_l)},
          {"t_l_error", number(row.t_l_error)},
          {"reached_fraction", number(row.reached_fraction)},
          {"noise_floor", number(row.noise_floor)},
          {"reference_drift", number(row.reference_drift)},
          {"resolved", row.resolved()},
          {"unresolved_reason", unresolved_reason(row)},
          {"t_end_needed", number(row.t_end_needed)}};
}

// t_l with its jackknife error for every point matching the query but `vary` (> 0: u = 0
// has no t_l(u), b_n = 0 no 1/b_n).
struct TlTable {
  std::vector<PointSummary> points;
  std::vector<an::LinearizationEstimate> rows;
};

TlTable tl_table(Store& store, const std::vector<PointSummary>& all, const PointQuery& query,
                 const std::string& vary, const an::LinearizationOptions& options) {
  TlTable table;
  for (const auto& point : select_points(all, query.values, {vary}, vary)) {
    if (!(point.spec.at(vary).get<double>() > 0.0)) continue;
    table.points.push_back(point);
  }
  if (table.points.empty()) no_match(query.values, {vary});
  const auto v_x = grouped_v_x(store, table.points, until_option(query));
  for (std::size_t i = 0; i < v_x.size(); ++i) {
    const PointSummary& point = table.points[i];
    table.rows.push_back(
        an::linearization_estimate(v_x[i], options, point.spec.at("u").get<double>(),
                                   point.spec.at("sample_interval").get<double>()));
  }
  return table;
}

}  // namespace

// <Delta(t)>_y per point along u or omega, raw and smoothed, with t_l (Figs. 3 and 7).
Answer nonlinearity_route(Store& store, const PointQuery& query) {
  require_key(query, "phi");
  const std::string vary = option_word(query, "vary", "u", {"u", "omega"});
  const an::LinearizationOptions options = linearization_options(query);
  const std::set<std::string> varied = varied_keys(query, vary);
  const auto points = select_points(all_points(store), query.values, varied, vary);
  if (points.empty()) no_match(query.values, varied);
  const bool with_wall = varied.contains("vibrated_wall");
  const double until = until_option(query);

  Answer answer;
  answer.body["threshold"] = options.threshold;
  answer.body["vary"] = vary;
  answer.body["series"] = json::array();
  answer.table = Table({vary});
  if (with_wall) answer.table.add_column("vibrated_wall");
  for (const char* column : {"seeds", "time", "delta", "smoothed_delta", "signed_delta",
                             "smoothed_signed_delta", "t_l", "raw_t_l"}) {
    answer.table.add_column(column);
  }
  Summary summary;
  for (const auto& point : points) {
    const an::GroupedProfileSeries v_x = grouped_v_x(store, point, until);
    const an::NonlinearityResult delta =
        an::nonlinearity_of(v_x.series(), options, point.spec.at("u").get<double>());
    json series = {{vary, point.spec.at(vary)}};
    if (with_wall) series["vibrated_wall"] = point.spec.at("vibrated_wall");
    series["point"] = point.spec;
    series["key"] = point.key;
    series["seeds"] = v_x.seeds();
    series["in_progress"] = point.in_progress;
    const an::NonlinearityCurve empty;
    const an::NonlinearityCurve& curve = delta.curve ? *delta.curve : empty;
    series["time"] = curve.time;
    series["delta"] = numbers(curve.delta);
    series["smoothed_delta"] = numbers(curve.smoothed_delta);
    series["signed_delta"] = numbers(curve.signed_delta);
    series["smoothed_signed_delta"] = numbers(curve.smoothed_signed_delta);
    series["t_l"] = number(delta.t_l);
    // The same threshold on the unsmoothed per-sample curve (`delta`), for comparison.
    series["raw_t_l"] =
        delta.curve ? number(an::linearization_time(curve.time, curve.delta, options.threshold))
                    : json(nullptr);
    series["reference_window"] =
        delta.curve ? json::array({curve.reference_window.t_start, curve.reference_window.t_end})
                    : json(nullptr);
    series["reference_drift"] = delta.curve ? number(curve.reference_drift) : json(nullptr);
    answer.table.add_rows(series, curve.time.size());
    summary.add(v_x.seeds(), point.in_progress);
    answer.body["series"].push_back(std::move(series));
  }
  summary.put(answer.body);
  return answer;
}

// t_l(u) with the Eq. (6) fit and its jackknife errors (Fig. 4); t_s from the query, else
// from the shear-wave points (tables/ts), else 0.
Answer tl_route(Store& store, const PointQuery& query) {
  require_key(query, "phi");
  const an::LinearizationOptions options = linearization_options(query);
  const auto all = all_points(store);
  const TlTable table = tl_table(store, all, query, "u", options);

  std::optional<double> t_s;
  std::string t_s_source = "assumed_zero";
  if (query.options.contains("t_s")) {
    t_s = option_number(query, "t_s", 0.0);
    t_s_source = "query";
  } else if ((t_s = shear_wave_t_s(store, all, query.values))) {
    t_s_source = "shear_wave";
  }
  const double t_s_fit = t_s.value_or(0.0);
  std::vector<double> u;
  for (const auto& point : table.points) u.push_back(point.spec.at("u").get<double>());
  const auto fit = an::fit_with_jackknife(u, table.rows, t_s_fit);

  Answer answer;
  answer.body["t_s"] = number(t_s);
  answer.body["threshold"] = options.threshold;
  answer.body["rows"] = json::array();
  json fit_json = nullptr;
  if (fit) {
    fit_json = {{"A", number(fit->A)},
                {"A_error", number(fit->A_error)},
                {"beta", number(fit->beta)},
                {"beta_error", number(fit->beta_error)},
                {"u_l", number(fit->u_l)},
                {"u_l_error", number(fit->u_l_error)},
                {"u_l_upper", number(fit->u_l_upper)},
                {"points", fit->points},
                {"t_s", t_s_fit},
                {"t_s_source", t_s_source}};
  }
  answer.body["fit"] = fit_json;
  answer.table = Table({"u", "seeds", "in_progress", "t_l", "t_l_error", "t_s", "reached_fraction",
                        "A", "beta", "beta_error", "u_l", "u_l_error", "noise_floor", "resolved",
                        "reference_drift", "unresolved_reason", "t_end_needed", "u_l_upper"});
  Summary summary;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    json entry = estimate_json(table.rows[i]);
    entry["u"] = u[i];
    entry["in_progress"] = table.points[i].in_progress;
    entry["t_s"] = number(t_s);
    // The CSV repeats the fit on every row (its columns are the fit's JSON keys).
    json row = entry;
    for (const char* key : {"A", "beta", "beta_error", "u_l", "u_l_error", "u_l_upper"}) {
      row[key] = fit ? fit_json.at(key) : json(nullptr);
    }
    answer.table.add_row(row);
    answer.body["rows"].push_back(std::move(entry));
    summary.add(table.rows[i].seeds, table.points[i].in_progress);
  }
  summary.put(answer.body);
  return answer;
}

// t_l against phi, or against b_n with the log-log slope of t_l against 1/b_n (Fig. 5b).
Answer tl_vary_route(Store& store, const PointQuery& query, const std::string& vary) {
  if (vary == "b_n") require_key(query, "phi");
  const an::LinearizationOptions options = linearization_options(query);
  const TlTable table = tl_table(store, all_points(store), query, vary, options);
  Answer answer;
  answer.body["threshold"] = options.threshold;
  answer.body["rows"] = json::array();
  answer.table = Table({vary});
  if (vary == "b_n") answer.table.add_column("inverse_b_n");
  for (const char* column : {"seeds", "in_progress", "t_l", "t_l_error", "noise_floor",
                             "reference_drift", "resolved", "unresolved_reason", "t_end_needed"}) {
    answer.table.add_column(column);
  }
  Summary summary;
  std::vector<double> x, y;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    const double value = table.points[i].spec.at(vary).get<double>();
    json entry = estimate_json(row);
    entry.erase("reached_fraction");
    entry[vary] = value;
    if (vary == "b_n") entry["inverse_b_n"] = 1.0 / value;
    entry["in_progress"] = table.points[i].in_progress;
    answer.table.add_row(entry);
    answer.body["rows"].push_back(std::move(entry));
    if (row.resolved() && row.t_l && *row.t_l > 0.0) {  // as the Eq. (6) fit: resolved rows only
      x.push_back(1.0 / value);
      y.push_back(*row.t_l);
    }
    summary.add(row.seeds, table.points[i].in_progress);
  }
  if (vary == "b_n") {
    answer.body["slope"] = nullptr;
    answer.body["slope_error"] = nullptr;
    if (x.size() >= 2) {
      try {
        const an::LinearFit fit = an::log_log_slope(x, y);
        answer.body["slope"] = number(fit.slope);
        answer.body["slope_error"] = number(fit.slope_error);
      } catch (const std::invalid_argument&) {
        // all 1/b_n equal: no slope
      }
    }
  }
  summary.put(answer.body);
  return answer;
}

}  // namespace shearflow
