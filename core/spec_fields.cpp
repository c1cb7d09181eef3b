#include "spec_fields.hpp"

#include "checkpoint.hpp"

namespace shearflow {

namespace {

SpecField number(const char* key, double ExperimentSpec::*member, bool required = false) {
  SpecField field;
  field.key = key;
  field.number = member;
  field.required = required;
  return field;
}

// A key of one geometry's cell only.
SpecField only_in(Geometry geometry, SpecField field) {
  field.geometry = geometry;
  return field;
}

// A key that checkpoints carry from format `version` on.
SpecField since(std::uint32_t version, SpecField field) {
  field.checkpoint_since = version;
  return field;
}

// A key added after the first engine: left out of spec JSON at its default (so that
// older specs keep their ids), carried by checkpoints from format `version` on.
SpecField added(std::uint32_t version, SpecField field) {
  field.omitted_at_default = true;
  return since(version, std::move(field));
}

bool is_glass(const ExperimentSpec& spec) {
  return spec.protocol == Protocol::Glass;
}

// The schedule of protocol glass: in spec JSON and checkpoints of glass specs only.
SpecField glass(SpecField field) {
  field.geometry = Geometry::Planar;
  field.present = is_glass;
  return field;
}

template <auto Member, auto Parse>
SpecField word(const char* key, std::vector<std::string> words) {
  SpecField field;
  field.key = key;
  field.kind = FieldKind::Word;
  field.words = std::move(words);
  field.word = [](const ExperimentSpec& spec) { return to_string(spec.*Member); };
  field.set_word = [](ExperimentSpec& spec, const std::string& text) {
    spec.*Member = Parse(text);
  };
  return field;
}

std::vector<SpecField> make_fields() {
  constexpr Geometry planar = Geometry::Planar;
  constexpr Geometry couette = Geometry::Couette;
  SpecField seed;
  seed.key = "seed";
  seed.kind = FieldKind::Integer;
  seed.required = true;
  seed.integer = &ExperimentSpec::seed;
  SpecField t_end = number("t_end", &ExperimentSpec::t_end, true);
  t_end.trajectory = false;
  SpecField temperatures;
  temperatures.key = "temperatures";
  temperatures.kind = FieldKind::NumberList;
  temperatures.numbers = &ExperimentSpec::temperatures;
  // The geometry word: a Couette checkpoint (format 4) carries it, a planar one none.
  SpecField geometry =
      added(kCouetteCheckpointFormatVersion,
            word<&ExperimentSpec::geometry, parse_geometry>("geometry", {"planar", "couette"}));
  return {
      number("phi", &ExperimentSpec::phi, true),
      only_in(planar, number("u", &ExperimentSpec::u)),
      number("b_n", &ExperimentSpec::b_n),
      seed,
      only_in(planar, number("omega", &ExperimentSpec::omega)),
      only_in(planar, word<&ExperimentSpec::vibrated_wall, parse_vibrated_wall>(
                          "vibrated_wall", {"none", "top", "bottom"})),
      only_in(planar, number("amplitude", &ExperimentSpec::amplitude)),
      only_in(planar,
              word<&ExperimentSpec::mode, parse_drive_mode>("mode", {"velocity", "stress"})),
      only_in(planar, number("stress", &ExperimentSpec::stress)),
      only_in(planar, number("L_y", &ExperimentSpec::L_y)),
      only_in(planar, number("aspect", &ExperimentSpec::aspect)),
      number("dt", &ExperimentSpec::dt),
      t_end,
      number("sample_interval", &ExperimentSpec::sample_interval),
      number("bin_height", &ExperimentSpec::bin_height),
      only_in(planar, word<&ExperimentSpec::protocol, parse_protocol>(
                          "protocol", {"shear", "shear_wave", "glass"})),
      added(3, number("b_t", &ExperimentSpec::b_t)),  // both cells (couette: its rings spin)
      only_in(planar, added(3, number("bulk_temperature", &ExperimentSpec::bulk_temperature))),
      glass(temperatures),
      glass(number("temperature_interval", &ExperimentSpec::temperature_interval)),
      glass(number("equilibration_time", &ExperimentSpec::equilibration_time)),
      geometry,
      only_in(couette, since(kCouetteCheckpointFormatVersion, number("R_1", &ExperimentSpec::R_1))),
      only_in(couette, since(kCouetteCheckpointFormatVersion, number("R_2", &ExperimentSpec::R_2))),
      only_in(couette,
              since(kCouetteCheckpointFormatVersion, number("Omega", &ExperimentSpec::Omega))),
      only_in(planar,
              added(kDecidedEndCheckpointFormatVersion,
                    word<&ExperimentSpec::end_at, parse_run_end>("end_at", {"t_end", "decided"}))),
      only_in(planar, added(kObservationIntervalCheckpointFormatVersion,
                            number("observation_interval", &ExperimentSpec::observation_interval))),
  };
}

}  // namespace

const std::vector<SpecField>& spec_fields() {
  static const std::vector<SpecField> fields = make_fields();
  return fields;
}

const SpecField* find_spec_field(const std::string& key) {
  for (const auto& field : spec_fields()) {
    if (key == field.key) return &field;
  }
  return nullptr;
}

bool at_default(const SpecField& field, const ExperimentSpec& spec) {
  static const ExperimentSpec defaults;
  switch (field.kind) {
    case FieldKind::Number:
      return spec.*field.number == defaults.*field.number;
    case FieldKind::Integer:
      return spec.*field.integer == defaults.*field.integer;
    case FieldKind::Word:
      return field.word(spec) == field.word(defaults);
    case FieldKind::NumberList:
      return spec.*field.numbers == defaults.*field.numbers;
  }
  return false;
}

bool in_spec_json(const SpecField& field, const ExperimentSpec& spec) {
  if (field.geometry && *field.geometry != spec.geometry) return false;
  if (field.present && !field.present(spec)) return false;
  return !(field.omitted_at_default && at_default(field, spec));
}

bool in_checkpoint(const SpecField& field, const ExperimentSpec& spec, std::uint32_t version) {
  if (version < field.checkpoint_since) return false;
  return !field.present || field.present(spec);
}

}  // namespace shearflow
