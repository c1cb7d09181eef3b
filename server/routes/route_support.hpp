#pragma once

#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "aggregate_queries.hpp"
#include "analysis/linearization_table.hpp"
#include "analysis/seed_groups.hpp"
#include "routes/table.hpp"

// What the aggregate routes share: their answer, the parsing of route options, the
// selection of parameter points, and the steady-state estimates several families serve.
namespace shearflow {

class Store;

// A route's answer: the JSON body and the same numbers as a table.
struct Answer {
  nlohmann::json body = nlohmann::json::object();
  Table table;
};

// A double as served: null when not finite or unset.
nlohmann::json number(double value);
nlohmann::json number(const std::optional<double>& value);
// Doubles as served, element by element.
nlohmann::json numbers(const std::vector<double>& values);

// The options of the routes that measure Delta(t) and t_l.
extern const std::set<std::string> kAnalysisOptions;
std::set<std::string> with(std::set<std::string> options, std::initializer_list<const char*> more);

// A route option as a finite number / one of `allowed`; throws std::invalid_argument
// naming the key and the value otherwise.
double option_number(const PointQuery& query, const std::string& key, double fallback);
std::string option_word(const PointQuery& query, const std::string& key,
                        const std::string& fallback, const std::set<std::string>& allowed);
bool wants_csv(const PointQuery& query);
void require_key(const PointQuery& query, const std::string& key);

// threshold, smoothing, reference_fraction, excluded_bins and reference, validated.
analysis::LinearizationOptions linearization_options(const PointQuery& query);

// The query's `until`, a time > 0: the routes that measure Delta(t) and t_l then read each
// run's samples up to it, which a run to t_end = until would have stored (the dynamics do
// not depend on t_end), so that they tell how long a run a figure needs. Infinity, every
// sample, when the query has none.
double until_option(const PointQuery& query);

// The keys a route varies when it varies `key` (omega carries the vibrated wall along).
std::set<std::string> varied_keys(const PointQuery& query, const std::string& key);

// NotFoundError naming the spec values asked for (without the varied keys).
[[noreturn]] void no_match(const nlohmann::json& wanted, const std::set<std::string>& varied);

// The points matching `wanted` outside `varied`, ordered by `order_key` (then key).
std::vector<PointSummary> select_points(const std::vector<PointSummary>& all,
                                        const nlohmann::json& wanted,
                                        const std::set<std::string>& varied,
                                        const std::string& order_key = "");
std::vector<PointSummary> all_points(Store& store);
// The one point matching `wanted` (of several differing in what the query leaves open,
// the one with most seeds); NotFoundError when none.
PointSummary single_point(const std::vector<PointSummary>& all, const nlohmann::json& wanted);

// A point's grouped v_x sums of the samples that end at or before `until`, stamped at the
// middle of their averaging windows (averaging_midpoint): the stored rows carry the end of
// each sample interval. Several points' sums are read in one transaction.
analysis::GroupedProfileSeries grouped_v_x(Store& store, const PointSummary& point, double until);
std::vector<analysis::GroupedProfileSeries> grouped_v_x(Store& store,
                                                        const std::vector<PointSummary>& points,
                                                        double until);
std::vector<EnsembleSums> ensemble_at_midpoints(Store& store, const PointSummary& point);

// The top-level seeds (smallest row's) and in_progress (any row's) of a body.
class Summary {
 public:
  void add(std::int64_t seeds, bool in_progress);
  void put(nlohmann::json& body) const;

 private:
  std::vector<std::int64_t> seeds_;
  bool in_progress_ = false;
};

// Steady state (time >= t_end / 2 of each seed): each job's time averages, then their
// mean and standard error over jobs (analysis::mean_with_error per bin).
struct SteadyEstimate {
  std::size_t seeds = 0;
  analysis::Estimate stress;       // virial, Eq. (4)
  analysis::Estimate wall_stress;  // |F_x| / L_x on the walls: mean of the top's and the bottom's
  // dvy2_phase: over the jobs whose steady samples carry it (its count), empty if none.
  analysis::ProfileEstimate v_x, phi, dvy2, dvy2_phase;
};
SteadyEstimate steady_of(Store& store, const PointSummary& point);

}  // namespace shearflow
