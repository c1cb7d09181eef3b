#include "spec_json.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "../version.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

const std::set<std::string>& known_keys() {
  static const std::set<std::string> keys = {
      "phi",        "u",        "b_n",      "seed",   "omega", "vibrated_wall", "amplitude",
      "mode",       "stress",   "L_y",      "aspect", "dt",    "t_end",         "sample_interval",
      "bin_height", "protocol", "geometry", "R_1",    "R_2",   "Omega"};
  return keys;
}

// Keys that name a property of one geometry only; the others are common to both.
const std::set<std::string>& planar_only_keys() {
  static const std::set<std::string> keys = {
      "u", "omega", "vibrated_wall", "amplitude", "mode", "stress", "L_y", "aspect", "protocol"};
  return keys;
}

const std::set<std::string>& couette_only_keys() {
  static const std::set<std::string> keys = {"R_1", "R_2", "Omega"};
  return keys;
}

double read_number(const json& object, const std::string& key) {
  const json& value = object.at(key);
  if (!value.is_number()) {
    throw std::invalid_argument("spec: '" + key + "' = " + value.dump() + " must be a number");
  }
  return value.get<double>();
}

std::string read_string(const json& object, const std::string& key) {
  const json& value = object.at(key);
  if (!value.is_string()) {
    throw std::invalid_argument("spec: '" + key + "' = " + value.dump() + " must be a string");
  }
  return value.get<std::string>();
}

std::uint64_t read_seed(const json& object) {
  const json& value = object.at("seed");
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_integer() && value.get<std::int64_t>() >= 0) {
    return static_cast<std::uint64_t>(value.get<std::int64_t>());
  }
  throw std::invalid_argument("spec: 'seed' = " + value.dump() + " must be a non-negative integer");
}

void require_key(const json& object, const std::string& key) {
  if (!object.contains(key)) {
    throw std::invalid_argument("spec: '" + key + "' is required");
  }
}

// Quantises a float to 12 significant digits so that 0.1 + 0.2 and 0.3 name one job.
std::string quantised(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.12g", value);
  return buffer;
}

}  // namespace

ExperimentSpec spec_from_json(const json& object) {
  if (!object.is_object()) {
    throw std::invalid_argument("spec: must be a JSON object, got " + object.dump());
  }
  for (const auto& item : object.items()) {
    if (!known_keys().count(item.key())) {
      throw std::invalid_argument("spec: unknown key '" + item.key() + "' (value " +
                                  item.value().dump() + ")");
    }
  }
  require_key(object, "phi");
  require_key(object, "seed");
  require_key(object, "t_end");
  ExperimentSpec spec;
  if (object.contains("geometry")) spec.geometry = parse_geometry(read_string(object, "geometry"));
  const auto& foreign =
      spec.geometry == Geometry::Couette ? planar_only_keys() : couette_only_keys();
  for (const auto& item : object.items()) {
    if (foreign.count(item.key())) {
      throw std::invalid_argument("spec: '" + item.key() + "' = " + item.value().dump() +
                                  " means nothing in geometry '" + to_string(spec.geometry) +
                                  "'; leave it out");
    }
  }
  if (spec.geometry == Geometry::Couette) {
    spec.R_1 = kCouetteDefaultR1;
    spec.R_2 = kCouetteDefaultR2;
  }
  spec.phi = read_number(object, "phi");
  spec.seed = read_seed(object);
  spec.t_end = read_number(object, "t_end");
  auto optional_number = [&](const char* key, double& field) {
    if (object.contains(key)) field = read_number(object, key);
  };
  optional_number("u", spec.u);
  optional_number("b_n", spec.b_n);
  optional_number("omega", spec.omega);
  optional_number("amplitude", spec.amplitude);
  optional_number("stress", spec.stress);
  optional_number("L_y", spec.L_y);
  optional_number("aspect", spec.aspect);
  optional_number("dt", spec.dt);
  optional_number("sample_interval", spec.sample_interval);
  optional_number("bin_height", spec.bin_height);
  optional_number("R_1", spec.R_1);
  optional_number("R_2", spec.R_2);
  optional_number("Omega", spec.Omega);
  if (object.contains("vibrated_wall")) {
    spec.vibrated_wall = parse_vibrated_wall(read_string(object, "vibrated_wall"));
  }
  if (object.contains("mode")) spec.mode = parse_drive_mode(read_string(object, "mode"));
  if (object.contains("protocol")) spec.protocol = parse_protocol(read_string(object, "protocol"));
  spec.validate();
  return spec;
}

json spec_to_json(const ExperimentSpec& spec) {
  // A Couette spec has its own keys and none of the planar cell's; a planar spec keeps the
  // keys it always had, so its canonical form and job id do not change.
  if (spec.geometry == Geometry::Couette) {
    return json{{"geometry", to_string(spec.geometry)},
                {"phi", spec.phi},
                {"b_n", spec.b_n},
                {"seed", spec.seed},
                {"R_1", spec.R_1},
                {"R_2", spec.R_2},
                {"Omega", spec.Omega},
                {"dt", spec.dt},
                {"t_end", spec.t_end},
                {"sample_interval", spec.sample_interval},
                {"bin_height", spec.bin_height}};
  }
  return json{{"phi", spec.phi},
              {"u", spec.u},
              {"b_n", spec.b_n},
              {"seed", spec.seed},
              {"omega", spec.omega},
              {"vibrated_wall", to_string(spec.vibrated_wall)},
              {"amplitude", spec.amplitude},
              {"mode", to_string(spec.mode)},
              {"stress", spec.stress},
              {"L_y", spec.L_y},
              {"aspect", spec.aspect},
              {"dt", spec.dt},
              {"t_end", spec.t_end},
              {"sample_interval", spec.sample_interval},
              {"bin_height", spec.bin_height},
              {"protocol", to_string(spec.protocol)}};
}

namespace {

json canonical_fields(const ExperimentSpec& spec) {
  json canonical = json::object();
  const json fields = spec_to_json(spec);
  for (const auto& item : fields.items()) {
    canonical[item.key()] =
        item.value().is_number_float() ? json(quantised(item.value().get<double>())) : item.value();
  }
  canonical["engine"] = kEngineVersion;
  return canonical;  // nlohmann::json objects keep keys sorted
}

}  // namespace

std::string canonical_spec(const ExperimentSpec& spec) {
  return canonical_fields(spec).dump();
}

std::string canonical_trajectory(const ExperimentSpec& spec) {
  json canonical = canonical_fields(spec);
  canonical.erase("t_end");
  return canonical.dump();
}

json sample_to_json(const Sample& s) {
  json o{{"index", s.index},
         {"step", s.step},
         {"time", s.time},
         {"bin_height", s.bin_height},
         {"v_x", s.v_x},
         {"v_y", s.v_y},
         {"dvy2", s.dvy2},
         {"phi", s.phi},
         {"shear_stress", s.shear_stress},
         {"shear_stress_kinetic", s.shear_stress_kinetic},
         {"shear_stress_conservative", s.shear_stress_conservative},
         {"shear_stress_damping", s.shear_stress_damping},
         {"wall_stress_top", s.wall_stress_top},
         {"wall_stress_bottom", s.wall_stress_bottom},
         {"top_wall_displacement", s.top_wall_displacement},
         {"strain", s.strain},
         {"kinetic_energy", s.kinetic_energy},
         {"potential_energy", s.potential_energy},
         {"contact_number", s.contact_number},
         {"transverse_current", s.transverse_current},
         {"shear_modulus", s.shear_modulus}};
  // Samples of older engines have no dvy2_phase; they keep none.
  if (!s.dvy2_phase.empty()) o["dvy2_phase"] = s.dvy2_phase;
  // Geometry couette only; planar samples carry none of these keys.
  if (!s.v_theta.empty()) {
    o["v_theta"] = s.v_theta;
    o["v_r"] = s.v_r;
    o["dv_theta2"] = s.dv_theta2;
    o["torque_inner"] = s.torque_inner;
    o["torque_outer"] = s.torque_outer;
    o["rotations"] = s.rotations;
  }
  if (!s.tracers.empty()) o["tracers"] = s.tracers;
  return o;
}

Sample sample_from_json(const json& o) {
  try {
    Sample s;
    // get<std::uint64_t>() would turn -1 into 2^64 - 1.
    for (const char* key : {"index", "step"}) {
      const json& value = o.at(key);
      if (!value.is_number_unsigned() &&
          !(value.is_number_integer() && value.get<std::int64_t>() >= 0)) {
        throw std::invalid_argument(std::string("sample: '") + key + "' = " + value.dump() +
                                    " must be a non-negative integer");
      }
    }
    s.index = o.at("index").get<std::uint64_t>();
    s.step = o.at("step").get<std::uint64_t>();
    s.time = o.at("time").get<double>();
    s.bin_height = o.at("bin_height").get<double>();
    s.v_x = o.at("v_x").get<std::vector<double>>();
    s.v_y = o.at("v_y").get<std::vector<double>>();
    s.dvy2 = o.at("dvy2").get<std::vector<double>>();
    if (o.contains("dvy2_phase")) s.dvy2_phase = o.at("dvy2_phase").get<std::vector<double>>();
    s.phi = o.at("phi").get<std::vector<double>>();
    s.shear_stress = o.at("shear_stress").get<double>();
    s.shear_stress_kinetic = o.at("shear_stress_kinetic").get<double>();
    s.shear_stress_conservative = o.at("shear_stress_conservative").get<double>();
    s.shear_stress_damping = o.at("shear_stress_damping").get<double>();
    s.wall_stress_top = o.at("wall_stress_top").get<double>();
    s.wall_stress_bottom = o.at("wall_stress_bottom").get<double>();
    s.top_wall_displacement = o.at("top_wall_displacement").get<double>();
    s.strain = o.at("strain").get<double>();
    s.kinetic_energy = o.at("kinetic_energy").get<double>();
    s.potential_energy = o.at("potential_energy").get<double>();
    s.contact_number = o.at("contact_number").get<double>();
    if (o.contains("transverse_current")) {
      s.transverse_current = o.at("transverse_current").get<std::vector<double>>();
    }
    if (o.contains("shear_modulus")) s.shear_modulus = o.at("shear_modulus").get<double>();
    if (o.contains("v_theta")) {
      s.v_theta = o.at("v_theta").get<std::vector<double>>();
      s.v_r = o.at("v_r").get<std::vector<double>>();
      s.dv_theta2 = o.at("dv_theta2").get<std::vector<double>>();
      s.torque_inner = o.at("torque_inner").get<double>();
      s.torque_outer = o.at("torque_outer").get<double>();
      s.rotations = o.at("rotations").get<double>();
    }
    if (o.contains("tracers")) s.tracers = o.at("tracers").get<std::vector<double>>();
    return s;
  } catch (const json::exception& error) {
    throw std::invalid_argument(std::string("sample: ") + error.what());
  }
}

}  // namespace shearflow
