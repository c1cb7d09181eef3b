#include "spec_fields.hpp"

namespace shearflow {

namespace {

SpecField number(const char* key, double ExperimentSpec::*member, bool required = false) {
  SpecField field;
  field.key = key;
  field.number = member;
  field.required = required;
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
  SpecField seed;
  seed.key = "seed";
  seed.kind = FieldKind::Integer;
  seed.required = true;
  seed.integer = &ExperimentSpec::seed;
  SpecField t_end = number("t_end", &ExperimentSpec::t_end, true);
  t_end.trajectory = false;
  return {
      number("phi", &ExperimentSpec::phi, true),
      number("u", &ExperimentSpec::u),
      number("b_n", &ExperimentSpec::b_n),
      seed,
      number("omega", &ExperimentSpec::omega),
      word<&ExperimentSpec::vibrated_wall, parse_vibrated_wall>("vibrated_wall",
                                                                {"none", "top", "bottom"}),
      number("amplitude", &ExperimentSpec::amplitude),
      word<&ExperimentSpec::mode, parse_drive_mode>("mode", {"velocity", "stress"}),
      number("stress", &ExperimentSpec::stress),
      number("L_y", &ExperimentSpec::L_y),
      number("aspect", &ExperimentSpec::aspect),
      number("dt", &ExperimentSpec::dt),
      t_end,
      number("sample_interval", &ExperimentSpec::sample_interval),
      number("bin_height", &ExperimentSpec::bin_height),
      word<&ExperimentSpec::protocol, parse_protocol>("protocol", {"shear", "shear_wave"}),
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

}  // namespace shearflow
