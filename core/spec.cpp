#include "spec.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "spec_fields.hpp"

namespace shearflow {
namespace {

// Shortest text that reads back as the same double (0.9 prints as 0.9).
std::string format_value(double value) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  return std::string(buffer, end);
}

[[noreturn]] void reject(const std::string& key, double value, const std::string& rule) {
  throw std::invalid_argument("spec: '" + key + "' = " + format_value(value) +
                              " is invalid: " + rule);
}

void require_finite(const std::string& key, double value) {
  if (!std::isfinite(value)) reject(key, value, "must be a finite number");
}

void require_range(const std::string& key, double value, double low, double high,
                   bool low_inclusive, bool high_inclusive) {
  require_finite(key, value);
  const bool low_ok = low_inclusive ? value >= low : value > low;
  const bool high_ok = high_inclusive ? value <= high : value < high;
  if (!low_ok || !high_ok) {
    reject(key, value,
           "must lie in " + std::string(low_inclusive ? "[" : "(") + format_value(low) + ", " +
               format_value(high) + (high_inclusive ? "]" : ")"));
  }
}

// The temperature schedule of protocol glass (spec.hpp): present exactly there.
void validate_glass_schedule(const ExperimentSpec& spec) {
  if (spec.protocol != Protocol::Glass) {
    if (!spec.temperatures.empty() || spec.temperature_interval != 0.0 ||
        spec.equilibration_time != 0.0) {
      throw std::invalid_argument(
          "spec: 'temperatures', 'temperature_interval' and 'equilibration_time' apply only "
          "in protocol 'glass'");
    }
    return;
  }
  if (spec.temperatures.empty() || spec.temperatures.size() > 64) {
    throw std::invalid_argument("spec: 'temperatures' has " +
                                std::to_string(spec.temperatures.size()) +
                                " values; protocol 'glass' needs 1 to 64");
  }
  for (std::size_t i = 0; i < spec.temperatures.size(); ++i) {
    const std::string key = "temperatures[" + std::to_string(i) + "]";
    require_range(key, spec.temperatures[i], 0.0, 1.0, false, true);
    if (i > 0 && spec.temperatures[i] >= spec.temperatures[i - 1]) {
      reject(key, spec.temperatures[i],
             "must be below temperatures[" + std::to_string(i - 1) + "] (the schedule walks down)");
    }
  }
  require_range("temperature_interval", spec.temperature_interval, 0.0, 1e9, false, true);
  require_range("equilibration_time", spec.equilibration_time, 0.0, spec.temperature_interval, true,
                false);
  const auto per_sample = spec.steps_per_sample();
  for (const auto& [key, value] : {std::pair{"temperature_interval", spec.temperature_interval},
                                   std::pair{"equilibration_time", spec.equilibration_time}}) {
    const auto steps = static_cast<std::uint64_t>(std::llround(value / spec.dt));
    if (steps % per_sample != 0 || std::fabs(steps * spec.dt - value) > 1e-9 * value) {
      reject(key, value, "must be a whole number of sample intervals");
    }
  }
}

}  // namespace

std::string to_string(VibratedWall wall) {
  switch (wall) {
    case VibratedWall::None:
      return "none";
    case VibratedWall::Top:
      return "top";
    case VibratedWall::Bottom:
      return "bottom";
  }
  return "none";
}

std::string to_string(DriveMode mode) {
  return mode == DriveMode::Velocity ? "velocity" : "stress";
}

VibratedWall parse_vibrated_wall(const std::string& text) {
  if (text == "none") return VibratedWall::None;
  if (text == "top") return VibratedWall::Top;
  if (text == "bottom") return VibratedWall::Bottom;
  throw std::invalid_argument("spec: 'vibrated_wall' = \"" + text +
                              "\" is invalid: must be one of none, top, bottom");
}

DriveMode parse_drive_mode(const std::string& text) {
  if (text == "velocity") return DriveMode::Velocity;
  if (text == "stress") return DriveMode::Stress;
  throw std::invalid_argument("spec: 'mode' = \"" + text +
                              "\" is invalid: must be one of velocity, stress");
}

std::string to_string(Protocol protocol) {
  switch (protocol) {
    case Protocol::Shear:
      return "shear";
    case Protocol::ShearWave:
      return "shear_wave";
    case Protocol::Glass:
      return "glass";
  }
  return "shear";
}

Protocol parse_protocol(const std::string& text) {
  if (text == "shear") return Protocol::Shear;
  if (text == "shear_wave") return Protocol::ShearWave;
  if (text == "glass") return Protocol::Glass;
  throw std::invalid_argument("spec: 'protocol' = \"" + text +
                              "\" is invalid: must be one of shear, shear_wave, glass");
}

std::string to_string(Geometry geometry) {
  return geometry == Geometry::Planar ? "planar" : "couette";
}

Geometry parse_geometry(const std::string& text) {
  if (text == "planar") return Geometry::Planar;
  if (text == "couette") return Geometry::Couette;
  throw std::invalid_argument("spec: 'geometry' = \"" + text +
                              "\" is invalid: must be one of planar, couette");
}

std::string to_string(RunEnd end) {
  return end == RunEnd::TEnd ? "t_end" : "decided";
}

RunEnd parse_run_end(const std::string& text) {
  if (text == "t_end") return RunEnd::TEnd;
  if (text == "decided") return RunEnd::Decided;
  throw std::invalid_argument("spec: 'end_at' = \"" + text +
                              "\" is invalid: must be one of t_end, decided");
}

namespace {

// A string value as JSON shows it: "top". (Built by appending: GCC 12 warns on the
// prepending form, as in projection_dump.)
std::string quoted(const std::string& text) {
  std::string out(1, '"');
  out.append(text).push_back('"');
  return out;
}

[[noreturn]] void reject_foreign(const std::string& key, const std::string& value,
                                 Geometry geometry) {
  throw std::invalid_argument("spec: '" + key + "' = " + value + " means nothing in geometry '" +
                              to_string(geometry) + "'; leave it out");
}

// Keys of the planar cell left at their defaults in a Couette spec, and the Couette keys
// at 0 in a planar one: each named with its value.
void require_geometry_keys(const ExperimentSpec& spec) {
  const ExperimentSpec defaults;
  if (spec.geometry == Geometry::Planar) {
    if (spec.R_1 != 0.0) reject_foreign("R_1", format_value(spec.R_1), spec.geometry);
    if (spec.R_2 != 0.0) reject_foreign("R_2", format_value(spec.R_2), spec.geometry);
    if (spec.Omega != 0.0) reject_foreign("Omega", format_value(spec.Omega), spec.geometry);
    return;
  }
  const std::pair<const char*, std::pair<double, double>> numbers[] = {
      {"u", {spec.u, defaults.u}},
      {"omega", {spec.omega, defaults.omega}},
      {"amplitude", {spec.amplitude, defaults.amplitude}},
      {"stress", {spec.stress, defaults.stress}},
      {"L_y", {spec.L_y, defaults.L_y}},
      {"aspect", {spec.aspect, defaults.aspect}}};
  for (const auto& [key, values] : numbers) {
    if (values.first != values.second)
      reject_foreign(key, format_value(values.first), spec.geometry);
  }
  if (spec.vibrated_wall != defaults.vibrated_wall) {
    reject_foreign("vibrated_wall", quoted(to_string(spec.vibrated_wall)), spec.geometry);
  }
  if (spec.mode != defaults.mode) {
    reject_foreign("mode", quoted(to_string(spec.mode)), spec.geometry);
  }
  if (spec.protocol != defaults.protocol) {
    reject_foreign("protocol", quoted(to_string(spec.protocol)), spec.geometry);
  }
  if (spec.end_at != defaults.end_at) {
    reject_foreign("end_at", quoted(to_string(spec.end_at)), spec.geometry);
  }
}

// The Couette cell's own keys: the radii, the ring speed, the radial bins.
void validate_couette(const ExperimentSpec& spec) {
  require_range("R_1", spec.R_1, 0.0, 500.0, false, true);
  if (spec.R_1 < kWallThickness) {
    reject("R_1", spec.R_1,
           "must be at least 2.8: the inner ring R_1 - 2.8 < r < R_1 is two large diameters "
           "thick, and a thinner ring is not rough");
  }
  require_range("R_2", spec.R_2, 0.0, 500.0, false, true);
  if (spec.R_2 <= spec.R_1) reject("R_2", spec.R_2, "must exceed R_1 = " + format_value(spec.R_1));
  if (spec.R_2 - spec.R_1 < kCouetteMinGap) {
    reject(
        "R_2", spec.R_2,
        "must exceed R_1 by at least 5.6 (four large diameters); R_1 = " + format_value(spec.R_1));
  }
  // |Omega R_1| <= 1 for the reason |u| <= 1 in the planar cell.
  require_range("Omega", spec.Omega, -1.0, 1.0, true, true);
  if (std::abs(spec.Omega) * spec.R_1 > 1.0) {
    reject("Omega", spec.Omega, "must keep the ring speed |Omega| R_1 at most 1");
  }
  require_range("bin_height", spec.bin_height, 0.5, spec.R_2 - spec.R_1, true, true);
}

}  // namespace

void ExperimentSpec::validate() const {
  const double inf = HUGE_VAL;
  require_range("phi", phi, 0.1, 0.99, true, true);
  require_geometry_keys(*this);
  if (geometry == Geometry::Couette) {
    require_range("b_n", b_n, 0.0, 10.0, true, true);
    require_range("dt", dt, 0.0, kMaxDt, false, true);
    require_range("t_end", t_end, 0.0, 1e9, false, true);
    require_range("sample_interval", sample_interval, 0.0, inf, false, false);
    if (sample_interval < dt) reject("sample_interval", sample_interval, "must be at least dt");
    require_range("b_t", b_t, 0.0, 10.0, true, true);
    validate_couette(*this);
    return;
  }
  // |u| <= 1: the repulsion's barrier is eps/2, so disks meeting faster than sqrt(2)
  // pass through each other; the paper's fastest wall moves at 0.727.
  require_range("u", u, -1.0, 1.0, true, true);
  require_range("b_n", b_n, 0.0, 10.0, true, true);
  require_range("omega", omega, 0.0, 100.0, true, true);
  require_range("amplitude", amplitude, 0.0, 0.5, true, true);
  require_range("stress", stress, -1.0, 1.0, true, true);
  require_range("L_y", L_y, 8.0, 1000.0, true, true);
  require_range("aspect", aspect, 0.0, 10.0, false, true);
  if (L_x() < 4.0 * (kLargeDiameter + 0.5)) {
    reject("aspect", aspect, "L_x = aspect * L_y must be at least 7.6 (four neighbour cells)");
  }
  require_range("dt", dt, 0.0, kMaxDt, false, true);
  require_range("t_end", t_end, 0.0, 1e9, false, true);
  require_range("sample_interval", sample_interval, 0.0, inf, false, false);
  if (sample_interval < dt) reject("sample_interval", sample_interval, "must be at least dt");
  require_range("bin_height", bin_height, 0.5, L_y, true, true);
  require_range("observation_interval", observation_interval, 0.0, 1e9, false, true);
  if (vibrated_wall != VibratedWall::None && omega == 0.0) {
    reject("omega", omega, "must be positive when vibrated_wall is top or bottom");
  }
  if (mode == DriveMode::Velocity && stress != 0.0) {
    reject("stress", stress, "applies only in mode 'stress'");
  }
  if (protocol == Protocol::ShearWave || protocol == Protocol::Glass) {
    const std::string name = to_string(protocol);
    if (u != 0.0) reject("u", u, "must be 0 in protocol '" + name + "' (a quiescent packing)");
    if (mode != DriveMode::Velocity || vibrated_wall != VibratedWall::None) {
      throw std::invalid_argument("spec: 'protocol' = \"" + name +
                                  "\" needs mode 'velocity' and vibrated_wall 'none'");
    }
  }
  require_range("b_t", b_t, 0.0, 10.0, true, true);
  require_range("bulk_temperature", bulk_temperature, 0.0, 1.0, true, true);
  if (protocol == Protocol::ShearWave && b_t != 0.0) {
    reject("b_t", b_t, "must be 0 in protocol 'shear_wave' (an undamped packing)");
  }
  if (protocol == Protocol::ShearWave && bulk_temperature != 0.0) {
    reject("bulk_temperature", bulk_temperature,
           "must be 0 in protocol 'shear_wave' (an undamped packing)");
  }
  if (protocol == Protocol::Glass && b_t != 0.0) {
    reject("b_t", b_t, "must be 0 in protocol 'glass' (frictionless disks in a thermostat)");
  }
  if (protocol == Protocol::Glass && bulk_temperature != 0.0) {
    reject("bulk_temperature", bulk_temperature,
           "must be 0 in protocol 'glass' (its own thermostat sets the temperature)");
  }
  validate_glass_schedule(*this);
  if (mode == DriveMode::Stress && u != 0.0) {
    reject("u", u, "must be 0 in mode 'stress' (the top wall moves under the applied stress)");
  }
  if (end_at == RunEnd::Decided && (mode != DriveMode::Stress || protocol != Protocol::Shear)) {
    throw std::invalid_argument(
        "spec: 'end_at' = \"decided\" needs mode 'stress' and protocol 'shear' (a yield run, "
        "whose outcome decides its end); mode is '" +
        to_string(mode) + "', protocol '" + to_string(protocol) + "'");
  }
}

std::uint64_t ExperimentSpec::total_steps() const {
  return static_cast<std::uint64_t>(std::llround(t_end / dt));
}

std::uint64_t ExperimentSpec::steps_per_sample() const {
  const auto steps = static_cast<std::uint64_t>(std::llround(sample_interval / dt));
  return steps == 0 ? 1 : steps;
}

std::uint64_t ExperimentSpec::steps_per_observation() const {
  const std::uint64_t per_sample = steps_per_sample();
  auto stride = static_cast<std::uint64_t>(std::max(1LL, std::llround(observation_interval / dt)));
  stride = std::min(stride, per_sample);
  while (per_sample % stride != 0) --stride;
  return stride;
}

int ExperimentSpec::bin_count() const {
  const double width = geometry == Geometry::Couette ? R_2 - R_1 : L_y;
  const int bins = static_cast<int>(std::lround(width / bin_height));
  return bins < 1 ? 1 : bins;
}

bool same_trajectory(const ExperimentSpec& a, const ExperimentSpec& b) {
  for (const SpecField& field : spec_fields()) {
    if (!field.trajectory) continue;
    switch (field.kind) {
      case FieldKind::Number:
        if (a.*field.number != b.*field.number) return false;
        break;
      case FieldKind::Integer:
        if (a.*field.integer != b.*field.integer) return false;
        break;
      case FieldKind::Word:
        if (field.word(a) != field.word(b)) return false;
        break;
      case FieldKind::NumberList:
        if (a.*field.numbers != b.*field.numbers) return false;
        break;
    }
  }
  return true;
}

}  // namespace shearflow
