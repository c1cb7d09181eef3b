#include "analysis/linearization_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// v_x of every seed of one run on a common index grid, for fast resampled averages.
struct SeedGrid {
  std::vector<double> time;  // per grid position
  std::size_t bins = 0;
  // present[s][p]: seed s has the sample at grid position p; v_x[s][p * bins + b].
  std::vector<std::vector<char>> present;
  std::vector<std::vector<double>> v_x;
};

SeedGrid make_grid(const std::vector<std::vector<Sample>>& seeds) {
  SeedGrid grid;
  std::map<std::uint64_t, std::size_t> position;
  for (const auto& seed : seeds) {
    for (const Sample& s : seed) {
      if (position.emplace(s.index, 0).second && grid.bins == 0) grid.bins = s.v_x.size();
    }
  }
  std::size_t p = 0;
  for (auto& [index, pos] : position) pos = p++;
  grid.time.assign(position.size(), 0.0);
  grid.present.assign(seeds.size(), std::vector<char>(position.size(), 0));
  grid.v_x.assign(seeds.size(), std::vector<double>(position.size() * grid.bins, 0.0));
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    for (const Sample& sample : seeds[s]) {
      const std::size_t pos = position.at(sample.index);
      if (grid.present[s][pos]) continue;
      if (sample.v_x.size() != grid.bins) {
        throw std::invalid_argument("linearization_table: sample " + std::to_string(sample.index) +
                                    " has " + std::to_string(sample.v_x.size()) +
                                    " bins, expected " + std::to_string(grid.bins));
      }
      grid.present[s][pos] = 1;
      grid.time[pos] = sample.time;
      std::copy(sample.v_x.begin(), sample.v_x.end(), grid.v_x[s].begin() + pos * grid.bins);
    }
  }
  return grid;
}

// t_l of the ensemble of the chosen seeds (indices may repeat); nullopt also when it
// fails the reference-window check (linearization_checks).
std::optional<double> t_l_of(const SeedGrid& grid, const std::vector<std::size_t>& chosen,
                             const NonlinearityOptions& nonlinearity, double threshold) {
  const std::size_t positions = grid.time.size();
  std::vector<double> sum(positions * grid.bins, 0.0);
  std::vector<std::size_t> count(positions, 0);
  for (std::size_t s : chosen) {
    for (std::size_t p = 0; p < positions; ++p) {
      if (!grid.present[s][p]) continue;
      ++count[p];
      const double* v = grid.v_x[s].data() + p * grid.bins;
      double* out = sum.data() + p * grid.bins;
      for (std::size_t b = 0; b < grid.bins; ++b) out[b] += v[b];
    }
  }
  std::vector<double> time;
  std::vector<std::vector<double>> mean;
  for (std::size_t p = 0; p < positions; ++p) {
    if (count[p] == 0) continue;
    time.push_back(grid.time[p]);
    std::vector<double> profile(sum.begin() + p * grid.bins, sum.begin() + (p + 1) * grid.bins);
    for (double& v : profile) v /= static_cast<double>(count[p]);
    mean.push_back(std::move(profile));
  }
  if (time.empty()) return std::nullopt;
  const NonlinearityCurve curve = degree_of_nonlinearity(time, mean, nonlinearity);
  const auto t_l = linearization_time(curve, threshold);
  if (t_l && !linearization_checks(t_l, kNaN, kNaN, curve.reference_window, threshold).empty()) {
    return std::nullopt;  // measured against a reference that still evolves
  }
  return t_l;
}

double spread(const std::vector<double>& values) {
  RunningMean m;
  for (double v : values) m.add(v);
  return std::sqrt(m.variance());
}

// Eq. (6) fit of the rows that reached t_l; nullopt when too few are above t_s.
std::optional<PowerLawFit> try_fit(const std::vector<double>& u,
                                   const std::vector<std::optional<double>>& t_l, double t_s,
                                   const PowerLawFitOptions& options) {
  std::vector<double> u_used, t_used, w_used;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (!t_l[i] || !(*t_l[i] > t_s)) continue;
    u_used.push_back(u[i]);
    t_used.push_back(*t_l[i]);
    if (!options.relative_weights.empty()) w_used.push_back(options.relative_weights.at(i));
  }
  if (u_used.size() < 3) return std::nullopt;
  PowerLawFitOptions used = options;
  used.relative_weights = w_used;
  return fit_linearization_power_law(u_used, t_used, t_s, used);
}

}  // namespace

LinearizationTable linearization_table(const std::vector<LinearizationRun>& runs, double t_s,
                                       const LinearizationTableOptions& options) {
  LinearizationTable table;
  table.t_s = t_s;
  std::vector<SeedGrid> grids;
  std::vector<double> u;
  std::vector<std::optional<double>> t_l;
  for (const auto& run : runs) {
    grids.push_back(make_grid(run.seeds));
    u.push_back(run.u);
    std::vector<std::size_t> all(run.seeds.size());
    for (std::size_t s = 0; s < all.size(); ++s) all[s] = s;
    t_l.push_back(t_l_of(grids.back(), all, run.nonlinearity, options.threshold));
    LinearizationRow row;
    row.u = run.u;
    row.seeds = run.seeds.size();
    row.t_l = t_l.back();
    table.rows.push_back(row);
  }
  table.fit = try_fit(u, t_l, t_s, options.fit);

  std::mt19937_64 rng(options.rng_seed);
  std::vector<std::vector<double>> t_l_draws(runs.size());
  std::vector<double> A, u_l, beta;
  std::vector<std::optional<double>> drawn(runs.size());
  for (std::size_t r = 0; r < options.resamples; ++r) {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const std::size_t n = runs[i].seeds.size();
      drawn[i].reset();
      if (n == 0) continue;
      std::vector<std::size_t> chosen(n);
      for (auto& c : chosen) c = static_cast<std::size_t>(rng() % n);
      drawn[i] = t_l_of(grids[i], chosen, runs[i].nonlinearity, options.threshold);
      if (drawn[i]) t_l_draws[i].push_back(*drawn[i]);
    }
    if (const auto refit = try_fit(u, drawn, t_s, options.fit)) {
      A.push_back(refit->A);
      u_l.push_back(refit->u_l);
      beta.push_back(refit->beta);
    }
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    table.rows[i].t_l_error = spread(t_l_draws[i]);
    table.rows[i].reached_fraction =
        options.resamples == 0
            ? 0.0
            : static_cast<double>(t_l_draws[i].size()) / static_cast<double>(options.resamples);
  }
  if (table.fit) {
    table.fit->resamples = beta.size();
    table.fit->A_error = spread(A);
    table.fit->u_l_error = spread(u_l);
    table.fit->beta_error = spread(beta);
  }
  return table;
}

}  // namespace shearflow::analysis
