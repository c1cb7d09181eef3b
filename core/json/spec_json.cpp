#include "spec_json.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "../spec_fields.hpp"
#include "../version.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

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

std::uint64_t read_integer(const json& object, const std::string& key) {
  const json& value = object.at(key);
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_integer() && value.get<std::int64_t>() >= 0) {
    return static_cast<std::uint64_t>(value.get<std::int64_t>());
  }
  throw std::invalid_argument("spec: '" + key + "' = " + value.dump() +
                              " must be a non-negative integer");
}

std::vector<double> read_number_list(const json& object, const std::string& key) {
  const json& list = object.at(key);
  if (!list.is_array()) {
    throw std::invalid_argument("spec: '" + key + "' = " + list.dump().substr(0, 200) +
                                " must be a list of numbers");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_number()) {
      throw std::invalid_argument("spec: '" + key + "[" + std::to_string(i) +
                                  "]' = " + list[i].dump() + " must be a number");
    }
    values.push_back(list[i].get<double>());
  }
  return values;
}

void require_key(const json& object, const std::string& key) {
  if (!object.contains(key)) {
    throw std::invalid_argument("spec: '" + key + "' is required");
  }
}

// The field's value in `spec` as spec JSON writes it.
json field_value(const SpecField& field, const ExperimentSpec& spec) {
  switch (field.kind) {
    case FieldKind::Number:
      return spec.*field.number;
    case FieldKind::Integer:
      return spec.*field.integer;
    case FieldKind::Word:
      return field.word(spec);
    case FieldKind::NumberList:
      return spec.*field.numbers;
  }
  return nullptr;
}

// The defaults of a spec of `geometry`: a Couette spec that leaves out R_1 and R_2 gets
// kCouetteDefaultR1 and kCouetteDefaultR2.
ExperimentSpec defaults_of(Geometry geometry) {
  ExperimentSpec spec;
  if (geometry == Geometry::Couette) {
    spec.geometry = Geometry::Couette;
    spec.R_1 = kCouetteDefaultR1;
    spec.R_2 = kCouetteDefaultR2;
  }
  return spec;
}

}  // namespace

std::string quantised(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.12g", value);
  return buffer;
}

std::string canonical_values(const json& values) {
  json canonical = json::object();
  for (const auto& item : values.items()) {
    canonical[item.key()] =
        item.value().is_number_float() ? json(quantised(item.value().get<double>())) : item.value();
  }
  canonical["engine"] = kEngineVersion;
  return canonical.dump();  // nlohmann::json objects keep keys sorted
}

ExperimentSpec spec_from_json(const json& object) {
  if (!object.is_object()) {
    throw std::invalid_argument("spec: must be a JSON object, got " + object.dump());
  }
  for (const auto& item : object.items()) {
    if (!find_spec_field(item.key())) {
      throw std::invalid_argument("spec: unknown key '" + item.key() + "' (value " +
                                  item.value().dump() + ")");
    }
  }
  const Geometry geometry = object.contains("geometry")
                                ? parse_geometry(read_string(object, "geometry"))
                                : Geometry::Planar;
  // A key of the other geometry's cell means nothing here, even at its default.
  for (const auto& item : object.items()) {
    const SpecField& field = *find_spec_field(item.key());
    if (field.geometry && *field.geometry != geometry) {
      throw std::invalid_argument("spec: '" + item.key() + "' = " + item.value().dump() +
                                  " means nothing in geometry '" + to_string(geometry) +
                                  "'; leave it out");
    }
  }
  for (const SpecField& field : spec_fields()) {
    if (field.required) require_key(object, field.key);
  }
  ExperimentSpec spec = defaults_of(geometry);
  for (const SpecField& field : spec_fields()) {
    if (!object.contains(field.key)) continue;
    switch (field.kind) {
      case FieldKind::Number:
        spec.*field.number = read_number(object, field.key);
        break;
      case FieldKind::Integer:
        spec.*field.integer = read_integer(object, field.key);
        break;
      case FieldKind::Word:
        field.set_word(spec, read_string(object, field.key));
        break;
      case FieldKind::NumberList:
        spec.*field.numbers = read_number_list(object, field.key);
        break;
    }
  }
  spec.validate();
  return spec;
}

json spec_to_json(const ExperimentSpec& spec) {
  json object = json::object();
  for (const SpecField& field : spec_fields()) {
    if (in_spec_json(field, spec)) object[field.key] = field_value(field, spec);
  }
  return object;
}

json spec_defaults_json() {
  const ExperimentSpec defaults;
  json object = spec_to_json(defaults);
  for (const SpecField& field : spec_fields()) {
    const bool planar = !field.geometry || *field.geometry == Geometry::Planar;
    if (field.kind == FieldKind::Number && field.omitted_at_default && planar) {
      object[field.key] = field_value(field, defaults);
    }
  }
  return object;
}

json spec_fields_to_json() {
  json fields = json::array();
  for (const SpecField& field : spec_fields()) {
    static const char* const kinds[] = {"number", "integer", "word", "numbers"};
    const ExperimentSpec defaults = defaults_of(field.geometry.value_or(Geometry::Planar));
    json row = {{"key", field.key},
                {"kind", kinds[static_cast<int>(field.kind)]},
                {"default", field.required ? json(nullptr) : field_value(field, defaults)},
                {"required", field.required},
                {"trajectory", field.trajectory},
                {"geometry", field.geometry ? json(to_string(*field.geometry)) : json(nullptr)}};
    if (field.kind == FieldKind::Word) row["words"] = field.words;
    fields.push_back(std::move(row));
  }
  return {{"fields", fields}};
}

std::string canonical_spec(const ExperimentSpec& spec) {
  return canonical_values(spec_to_json(spec));
}

std::string canonical_trajectory(const ExperimentSpec& spec) {
  json values = spec_to_json(spec);
  values.erase("t_end");
  return canonical_values(values);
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
  if (s.glass) {
    const GlassSample& g = *s.glass;
    o["glass"] = json{{"temperature", g.temperature},
                      {"measured", g.measured},
                      {"k_0", g.k_0},
                      {"structure_factor", g.structure_factor},
                      {"density_modes", g.density_modes},
                      {"self_lags", g.self_lags},
                      {"self_intermediate", g.self_intermediate},
                      {"self_intermediate_plain", g.self_intermediate_plain}};
  }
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
    if (o.contains("glass")) {
      const json& g = o.at("glass");
      GlassSample glass;
      glass.temperature = g.at("temperature").get<double>();
      glass.measured = g.at("measured").get<bool>();
      glass.k_0 = g.at("k_0").get<double>();
      glass.structure_factor = g.at("structure_factor").get<std::vector<double>>();
      glass.density_modes = g.at("density_modes").get<std::vector<double>>();
      glass.self_lags = g.at("self_lags").get<std::vector<double>>();
      glass.self_intermediate = g.at("self_intermediate").get<std::vector<double>>();
      glass.self_intermediate_plain = g.at("self_intermediate_plain").get<std::vector<double>>();
      s.glass = std::move(glass);
    }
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
