#include "sample_upload.hpp"

#include <simdjson.h>

#include <array>
#include <cstdint>
#include <limits>

namespace shearflow {
namespace {

namespace dom = simdjson::dom;

// The keys of a planar sample as sample_to_json writes them and sample_from_json reads
// them, with where each goes. A key that is not here (glass, Couette, tracers, or one
// that sample_to_json gains later) sends the upload down the general path.
enum class Kind { Count, Number, Numbers };
struct Key {
  std::string_view name;
  Kind kind;
  bool required;
  std::uint64_t Sample::*count = nullptr;
  double Sample::*number = nullptr;
  std::vector<double> Sample::*numbers = nullptr;
};
constexpr Key count(std::string_view name, std::uint64_t Sample::*member) {
  return {name, Kind::Count, true, member, nullptr, nullptr};
}
constexpr Key number(std::string_view name, double Sample::*member, bool required = true) {
  return {name, Kind::Number, required, nullptr, member, nullptr};
}
constexpr Key numbers(std::string_view name, std::vector<double> Sample::*member,
                      bool required = true) {
  return {name, Kind::Numbers, required, nullptr, nullptr, member};
}
constexpr std::array kKeys = {
    count("index", &Sample::index),
    count("step", &Sample::step),
    number("time", &Sample::time),
    number("bin_height", &Sample::bin_height),
    numbers("v_x", &Sample::v_x),
    numbers("v_y", &Sample::v_y),
    numbers("dvy2", &Sample::dvy2),
    numbers("dvy2_phase", &Sample::dvy2_phase, false),
    numbers("phi", &Sample::phi),
    number("shear_stress", &Sample::shear_stress),
    number("shear_stress_kinetic", &Sample::shear_stress_kinetic),
    number("shear_stress_conservative", &Sample::shear_stress_conservative),
    number("shear_stress_damping", &Sample::shear_stress_damping),
    number("wall_stress_top", &Sample::wall_stress_top),
    number("wall_stress_bottom", &Sample::wall_stress_bottom),
    number("top_wall_displacement", &Sample::top_wall_displacement),
    number("strain", &Sample::strain),
    number("kinetic_energy", &Sample::kinetic_energy),
    number("potential_energy", &Sample::potential_energy),
    number("contact_number", &Sample::contact_number),
    numbers("transverse_current", &Sample::transverse_current, false),
    number("shear_modulus", &Sample::shear_modulus, false),
};
static_assert(kKeys.size() <= 32, "seen keys are a 32-bit mask");

int key_slot(std::string_view name) {
  for (std::size_t k = 0; k < kKeys.size(); ++k) {
    if (kKeys[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

// A number as nlohmann's get<double>() reads it: integers converted, doubles as they
// are (both parsers round a decimal to the nearest double); booleans, which nlohmann
// would read as 0 or 1, are left to the general path.
bool read_number(dom::element value, double& out) {
  const dom::element_type type = value.type();
  if (type != dom::element_type::DOUBLE && type != dom::element_type::INT64 &&
      type != dom::element_type::UINT64) {
    return false;
  }
  if (type == dom::element_type::INT64) {
    out = static_cast<double>(value.get_int64().value_unsafe());
  } else if (type == dom::element_type::UINT64) {
    out = static_cast<double>(value.get_uint64().value_unsafe());
  } else {
    out = value.get_double().value_unsafe();
  }
  return true;
}

// index and step: a JSON integer >= 0 (what sample_from_json accepts).
bool read_count(dom::element value, std::uint64_t& out) {
  if (value.type() == dom::element_type::UINT64) {
    out = value.get_uint64().value_unsafe();
    return true;
  }
  if (value.type() != dom::element_type::INT64) return false;
  const std::int64_t signed_value = value.get_int64().value_unsafe();
  if (signed_value < 0) return false;
  out = static_cast<std::uint64_t>(signed_value);
  return true;
}

bool read_sample(dom::element element, Sample& sample) {
  dom::object object;
  if (element.get_object().get(object)) return false;
  std::uint32_t seen = 0;
  for (const dom::key_value_pair field : object) {
    const int slot = key_slot(field.key);
    if (slot < 0 || (seen & (1u << slot))) return false;  // unknown, or said twice
    seen |= 1u << slot;
    const Key& key = kKeys[slot];
    if (key.kind == Kind::Count) {
      if (!read_count(field.value, sample.*key.count)) return false;
    } else if (key.kind == Kind::Number) {
      if (!read_number(field.value, sample.*key.number)) return false;
    } else {
      dom::array array;
      if (field.value.get_array().get(array)) return false;
      std::vector<double>& out = sample.*key.numbers;
      out.clear();
      out.reserve(array.size());
      for (const dom::element item : array) {
        double value = 0.0;
        if (!read_number(item, value)) return false;
        out.push_back(value);
      }
    }
  }
  for (std::size_t k = 0; k < kKeys.size(); ++k) {
    if (kKeys[k].required && !(seen & (1u << k))) return false;
  }
  return true;
}

}  // namespace

std::optional<SampleUpload> read_sample_upload(std::string_view body, std::size_t max_samples) {
  // One parser per connection thread, which keeps its buffers from one upload to the
  // next; a rare large upload (a spool caught up) gets a parser of its own, so that no
  // thread holds on to its buffers.
  constexpr std::size_t kKeptBufferBytes = 1 << 20;
  thread_local dom::parser kept;
  std::optional<dom::parser> own;
  dom::parser& parser = body.size() <= kKeptBufferBytes ? kept : own.emplace();
  dom::element document;
  if (parser.parse(body.data(), body.size()).get(document)) return std::nullopt;
  dom::object object;
  if (document.get_object().get(object)) return std::nullopt;
  SampleUpload upload;
  bool has_attempt = false, has_samples = false;
  dom::array samples;
  for (const dom::key_value_pair field : object) {
    if (field.key == "attempt" && !has_attempt) {
      has_attempt = true;
      std::uint64_t attempt = 0;
      if (!read_count(field.value, attempt) || attempt < 1 ||
          attempt > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        return std::nullopt;
      }
      upload.attempt = static_cast<std::int64_t>(attempt);
    } else if (field.key == "samples" && !has_samples) {
      has_samples = true;
      if (field.value.get_array().get(samples)) return std::nullopt;
    } else {
      return std::nullopt;
    }
  }
  if (!has_attempt || !has_samples || samples.size() > max_samples) return std::nullopt;
  upload.samples.reserve(samples.size());
  upload.texts.reserve(samples.size());
  for (const dom::element element : samples) {
    Sample sample;
    if (!read_sample(element, sample)) return std::nullopt;
    upload.samples.push_back(std::move(sample));
    upload.texts.push_back(simdjson::minify(element));
  }
  return upload;
}

}  // namespace shearflow
