#include <algorithm>
#include <stdexcept>

#include "analysis/shear_wave.hpp"
#include "json/spec_json.hpp"
#include "packing.hpp"
#include "routes/routes.hpp"
#include "spec.hpp"
#include "store.hpp"

namespace shearflow {

using nlohmann::json;
namespace an = analysis;

namespace {

struct ShearWaveEstimate {
  std::int64_t seeds = 0;
  std::optional<double> u_s, u_s_error, t_s, t_s_error, G, u_s_from_G;
  std::vector<double> k_used;  // the linear part of the dispersion the slope rests on
};

// Height of the doubly periodic box of a shear-wave packing: the walled cell's L_y plus
// the two wall slabs it is cut from.
double periodic_height(const ExperimentSpec& spec) {
  return spec.L_y + 2.0 * kWallThickness;
}

ExperimentSpec point_spec(const PointSummary& point) {
  json spec = point.spec;
  spec["seed"] = 1;
  spec["t_end"] = std::max(1.0, spec.value("sample_interval", 10.0));
  return spec_from_json(spec);
}

// u_s from the transverse-current spectra and from the shear modulus, and t_s = L_y / u_s.
// sweep: only that sweep's jobs of the point (u_s as seeds are added: the sweeps of one
// file submitted with --seeds 4, 12, 24 hold the first 4, 12, 24 seeds).
ShearWaveEstimate shear_wave_of(Store& store, const PointSummary& point,
                                const std::optional<std::string>& sweep = std::nullopt) {
  ShearWaveEstimate estimate;
  auto series = store.read([&](SqliteDatabase& db) { return read_currents(db, point.key); });
  if (sweep) {
    const auto members =
        store.read([&](SqliteDatabase& db) { return read_sweep_jobs(db, *sweep); });
    std::erase_if(series, [&](const CurrentSeries& job) { return !members.contains(job.job_id); });
  }
  const ExperimentSpec spec = point_spec(point);
  std::vector<std::vector<std::vector<double>>> currents;
  std::vector<double> moduli;
  for (const auto& job : series) {
    if (job.current.size() >= 2 && !job.current.front().empty()) currents.push_back(job.current);
    moduli.push_back(job.shear_modulus);
  }
  estimate.seeds = static_cast<std::int64_t>(series.size());
  const double height = periodic_height(spec);
  const std::size_t particles = particle_count(spec.phi, spec.L_x(), height);
  if (!moduli.empty()) {
    const double modulus = an::mean_with_error(moduli).mean;
    estimate.G = modulus;
    try {
      const double rho =
          an::areal_mass_density(static_cast<double>(particles), spec.L_x() * height);
      estimate.u_s_from_G = an::shear_wave_speed_from_modulus(modulus, rho);
    } catch (const std::invalid_argument&) {
      // no positive modulus or density: no u_s from G
    }
  }
  if (currents.empty()) return estimate;
  try {
    const auto modes = an::transverse_current_spectra_from_currents(
        currents, particles, spec.sample_interval, spec.L_x());
    const an::ShearWaveSpeed speed = an::shear_wave_speed(modes);
    estimate.u_s = speed.u_s;
    estimate.u_s_error = speed.standard_error;
    estimate.k_used = speed.k;
    estimate.t_s = an::shear_wave_transit_time(spec.L_y, speed.u_s);
    estimate.t_s_error = *estimate.t_s * speed.standard_error / speed.u_s;
  } catch (const std::invalid_argument&) {
    // too few samples or modes for a dispersion fit: no u_s yet
  }
  return estimate;
}

}  // namespace

// t_s for a point of the shear cell: from the shear-wave point of the same phi and L_y
// with most seeds, of any aspect (a shear-wave box may be longer in x than the sheared
// cell so that more k fall in the linear part; u_s is the packing's, not the box's);
// between equal seeds the longer box.
std::optional<double> shear_wave_t_s(Store& store, const std::vector<PointSummary>& all,
                                     const json& values) {
  const PointSummary* best = nullptr;
  for (const auto& point : all) {
    if (point.spec.value("protocol", "shear") != "shear_wave") continue;
    bool same = true;
    for (const char* key : {"phi", "L_y"}) {
      same = same && compared_value(point.spec.at(key)) == compared_value(values.at(key));
    }
    if (!same) continue;
    const bool more =
        !best || point.with_samples > best->with_samples ||
        (point.with_samples == best->with_samples &&
         point.spec.at("aspect").get<double>() > best->spec.at("aspect").get<double>());
    if (more) best = &point;
  }
  if (!best) return std::nullopt;
  return shear_wave_of(store, *best).t_s;
}

// The shear-wave speed and transit time of every shear-wave point matching the query.
Answer ts_route(Store& store, const PointQuery& query) {
  json wanted = query.given;
  wanted["protocol"] = "shear_wave";
  std::optional<std::string> sweep;
  if (query.options.contains("sweep")) sweep = query.options.at("sweep");
  const auto points = select_points(
      store.read([&](SqliteDatabase& db) { return read_points(db, sweep); }), wanted, {}, "phi");
  if (points.empty()) no_match(wanted, {});
  Answer answer;
  answer.body["rows"] = json::array();
  answer.table = Table({"phi", "L_y", "seeds", "in_progress", "u_s", "u_s_error", "t_s", "G",
                        "u_s_from_G", "aspect", "t_s_error", "k_used"});
  Summary summary;
  for (const auto& point : points) {
    const ShearWaveEstimate estimate = shear_wave_of(store, point, sweep);
    json entry = {{"phi", point.spec.at("phi")},
                  {"L_y", point.spec.at("L_y")},
                  {"key", point.key},
                  {"seeds", estimate.seeds},
                  {"in_progress", point.in_progress},
                  {"u_s", number(estimate.u_s)},
                  {"u_s_error", number(estimate.u_s_error)},
                  {"t_s", number(estimate.t_s)},
                  {"G", number(estimate.G)},
                  {"u_s_from_G", number(estimate.u_s_from_G)},
                  {"aspect", point.spec.at("aspect")},
                  {"t_s_error", number(estimate.t_s_error)},
                  {"k_used", estimate.k_used}};
    answer.table.add_row(entry);
    answer.body["rows"].push_back(std::move(entry));
    summary.add(estimate.seeds, point.in_progress);
  }
  summary.put(answer.body);
  return answer;
}

}  // namespace shearflow
