#include "upload_checks.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "checkpoint.hpp"
#include "couette_checkpoint.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

std::string field_name(std::size_t position, const std::string& field) {
  return "samples[" + std::to_string(position) + "]." + field;
}

std::string number_text(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return std::to_string(value);
}

void require_finite(double value, std::size_t position, const std::string& field) {
  if (!std::isfinite(value)) {
    throw UnprocessableError("sample_not_finite", field_name(position, field) + " = " +
                                                      number_text(value) + " is not finite");
  }
}

void require_profile(const std::vector<double>& values, std::size_t bins, std::size_t position,
                     const std::string& field) {
  if (values.size() != bins) {
    throw UnprocessableError("sample_mismatch", field_name(position, field) + " has " +
                                                    std::to_string(values.size()) +
                                                    " bins; the job has " + std::to_string(bins));
  }
  for (std::size_t bin = 0; bin < values.size(); ++bin) {
    require_finite(values[bin], position, field + "[" + std::to_string(bin) + "]");
  }
}

// Protocol glass samples carry their glass part, finite; no other sample does.
void check_glass_sample(const Sample& sample, const ExperimentSpec& spec, std::size_t position) {
  const bool glass = spec.protocol == Protocol::Glass;
  if (sample.glass.has_value() != glass) {
    throw UnprocessableError(
        "sample_mismatch",
        field_name(position, "glass") +
            (glass ? " is missing; the job's protocol is 'glass'"
                   : " is present; the job's protocol is '" + to_string(spec.protocol) + "'"));
  }
  if (!glass) return;
  const GlassSample& g = *sample.glass;
  require_finite(g.temperature, position, "glass.temperature");
  require_finite(g.k_0, position, "glass.k_0");
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"glass.structure_factor", &g.structure_factor},
      {"glass.density_modes", &g.density_modes},
      {"glass.self_lags", &g.self_lags},
      {"glass.self_intermediate", &g.self_intermediate},
      {"glass.self_intermediate_plain", &g.self_intermediate_plain}};
  for (const auto& [name, values] : arrays) {
    for (std::size_t i = 0; i < values->size(); ++i) {
      require_finite((*values)[i], position, std::string(name) + "[" + std::to_string(i) + "]");
    }
  }
  if (g.self_intermediate.size() != g.self_lags.size() ||
      g.self_intermediate_plain.size() != g.self_lags.size()) {
    throw UnprocessableError("sample_mismatch", field_name(position, "glass.self_intermediate") +
                                                    " and self_lags differ in length");
  }
}

}  // namespace

void check_sample_fits_job(const Sample& sample, const ExperimentSpec& spec, std::size_t position) {
  const auto bins = static_cast<std::size_t>(spec.bin_count());
  const bool couette = spec.geometry == Geometry::Couette;
  // Each geometry's profiles have the job's bin count; the other geometry's are empty.
  const std::size_t planar_bins = couette ? 0 : bins;
  const std::size_t couette_bins = couette ? bins : 0;
  require_profile(sample.v_x, planar_bins, position, "v_x");
  require_profile(sample.v_y, planar_bins, position, "v_y");
  require_profile(sample.dvy2, planar_bins, position, "dvy2");
  // Optional: samples of engines before dvy2_phase lack it.
  if (!sample.dvy2_phase.empty()) {
    require_profile(sample.dvy2_phase, planar_bins, position, "dvy2_phase");
  }
  require_profile(sample.phi, bins, position, "phi");
  require_profile(sample.v_theta, couette_bins, position, "v_theta");
  require_profile(sample.v_r, couette_bins, position, "v_r");
  require_profile(sample.dv_theta2, couette_bins, position, "dv_theta2");
  if (!couette && !sample.tracers.empty()) {
    throw UnprocessableError("sample_mismatch", field_name(position, "tracers") + " has " +
                                                    std::to_string(sample.tracers.size()) +
                                                    " values; a planar job has none");
  }
  if (sample.tracers.size() % 2 != 0) {
    throw UnprocessableError("sample_mismatch", field_name(position, "tracers") + " has " +
                                                    std::to_string(sample.tracers.size()) +
                                                    " values; it holds x, y pairs");
  }
  for (std::size_t i = 0; i < sample.tracers.size(); ++i) {
    require_finite(sample.tracers[i], position, "tracers[" + std::to_string(i) + "]");
  }
  const std::uint64_t step = (sample.index + 1) * spec.steps_per_sample();
  if (sample.step != step) {
    throw UnprocessableError("sample_mismatch",
                             field_name(position, "step") + " = " + std::to_string(sample.step) +
                                 " is not where sample " + std::to_string(sample.index) +
                                 " of the job ends (step " + std::to_string(step) + ")");
  }
  const std::size_t modes =
      spec.protocol == Protocol::ShearWave ? 2 * static_cast<std::size_t>(kShearWaveModes) : 0;
  if (sample.transverse_current.size() != modes) {
    throw UnprocessableError("sample_mismatch",
                             field_name(position, "transverse_current") + " has " +
                                 std::to_string(sample.transverse_current.size()) +
                                 " values; the job's protocol '" + to_string(spec.protocol) +
                                 "' has " + std::to_string(modes));
  }
  for (std::size_t i = 0; i < modes; ++i) {
    require_finite(sample.transverse_current[i], position,
                   "transverse_current[" + std::to_string(i) + "]");
  }
  check_glass_sample(sample, spec, position);
  const std::pair<const char*, double> scalars[] = {
      {"time", sample.time},
      {"bin_height", sample.bin_height},
      {"shear_stress", sample.shear_stress},
      {"shear_stress_kinetic", sample.shear_stress_kinetic},
      {"shear_stress_conservative", sample.shear_stress_conservative},
      {"shear_stress_damping", sample.shear_stress_damping},
      {"wall_stress_top", sample.wall_stress_top},
      {"wall_stress_bottom", sample.wall_stress_bottom},
      {"top_wall_displacement", sample.top_wall_displacement},
      {"strain", sample.strain},
      {"kinetic_energy", sample.kinetic_energy},
      {"potential_energy", sample.potential_energy},
      {"contact_number", sample.contact_number},
      {"shear_modulus", sample.shear_modulus},
      {"torque_inner", sample.torque_inner},
      {"torque_outer", sample.torque_outer},
      {"rotations", sample.rotations}};
  for (const auto& [name, value] : scalars) require_finite(value, position, name);
}

void check_checkpoint_decodes(std::span<const std::uint8_t> bytes) {
  try {
    // Format version 3 is the Couette cell's state; the others the planar cell's.
    if (inspect_checkpoint(bytes).format_version == kCouetteCheckpointFormatVersion) {
      decode_couette_checkpoint(bytes);
    } else {
      decode_checkpoint(bytes);
    }
  } catch (const std::exception& error) {
    throw UnprocessableError("bad_checkpoint", std::string("checkpoint: ") + error.what());
  }
}

}  // namespace shearflow
