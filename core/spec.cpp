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
  return protocol == Protocol::Shear ? "shear" : "shear_wave";
}

Protocol parse_protocol(const std::string& text) {
  if (text == "shear") return Protocol::Shear;
  if (text == "shear_wave") return Protocol::ShearWave;
  throw std::invalid_argument("spec: 'protocol' = \"" + text +
                              "\" is invalid: must be one of shear, shear_wave");
}

void ExperimentSpec::validate() const {
  const double inf = HUGE_VAL;
  require_range("phi", phi, 0.1, 0.99, true, true);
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
  require_range("dt", dt, 0.0, 0.05, false, true);
  require_range("t_end", t_end, 0.0, 1e9, false, true);
  require_range("sample_interval", sample_interval, 0.0, inf, false, false);
  if (sample_interval < dt) reject("sample_interval", sample_interval, "must be at least dt");
  require_range("bin_height", bin_height, 0.5, L_y, true, true);
  if (vibrated_wall != VibratedWall::None && omega == 0.0) {
    reject("omega", omega, "must be positive when vibrated_wall is top or bottom");
  }
  if (mode == DriveMode::Velocity && stress != 0.0) {
    reject("stress", stress, "applies only in mode 'stress'");
  }
  if (protocol == Protocol::ShearWave) {
    if (u != 0.0) reject("u", u, "must be 0 in protocol 'shear_wave' (a quiescent packing)");
    if (mode != DriveMode::Velocity || vibrated_wall != VibratedWall::None) {
      throw std::invalid_argument(
          "spec: 'protocol' = \"shear_wave\" needs mode 'velocity' and vibrated_wall 'none'");
    }
  }
  if (mode == DriveMode::Stress && u != 0.0) {
    reject("u", u, "must be 0 in mode 'stress' (the top wall moves under the applied stress)");
  }
}

std::uint64_t ExperimentSpec::total_steps() const {
  return static_cast<std::uint64_t>(std::llround(t_end / dt));
}

std::uint64_t ExperimentSpec::steps_per_sample() const {
  const auto steps = static_cast<std::uint64_t>(std::llround(sample_interval / dt));
  return steps == 0 ? 1 : steps;
}

int ExperimentSpec::bin_count() const {
  const int bins = static_cast<int>(std::lround(L_y / bin_height));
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
    }
  }
  return true;
}

}  // namespace shearflow
