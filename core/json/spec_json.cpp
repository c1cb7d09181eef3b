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

void require_key(const json& object, const std::string& key) {
  if (!object.contains(key)) {
    throw std::invalid_argument("spec: '" + key + "' is required");
  }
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
  for (const SpecField& field : spec_fields()) {
    if (field.required) require_key(object, field.key);
  }
  ExperimentSpec spec;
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
    }
  }
  spec.validate();
  return spec;
}

json spec_to_json(const ExperimentSpec& spec) {
  json object = json::object();
  for (const SpecField& field : spec_fields()) {
    switch (field.kind) {
      case FieldKind::Number:
        object[field.key] = spec.*field.number;
        break;
      case FieldKind::Integer:
        object[field.key] = spec.*field.integer;
        break;
      case FieldKind::Word:
        object[field.key] = field.word(spec);
        break;
    }
  }
  return object;
}

json spec_fields_to_json() {
  const json defaults = spec_to_json(ExperimentSpec{});
  json fields = json::array();
  for (const SpecField& field : spec_fields()) {
    static const char* const kinds[] = {"number", "integer", "word"};
    json row = {{"key", field.key},
                {"kind", kinds[static_cast<int>(field.kind)]},
                {"default", field.required ? json(nullptr) : defaults.at(field.key)},
                {"required", field.required},
                {"trajectory", field.trajectory}};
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
    return s;
  } catch (const json::exception& error) {
    throw std::invalid_argument(std::string("sample: ") + error.what());
  }
}

}  // namespace shearflow
