// libFuzzer target: the fast reader of sample uploads (simdjson) against the general
// path (nlohmann's parse and sample_from_json) on arbitrary bytes. Whatever the input,
// the fast reader returns nothing, or an upload that the general path reads too, with
// the same attempt and the same samples to the bit, and row texts that read back as
// them; anything else, a crash or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "json/spec_json.hpp"
#include "sample_upload.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using nlohmann::json;
  const std::string_view body(reinterpret_cast<const char*>(data), size);
  const auto upload = shearflow::read_sample_upload(body, 8);
  if (!upload) return 0;
  const json parsed = json::parse(body, nullptr, false);
  if (parsed.is_discarded() || !parsed.is_object()) std::abort();
  const json& attempt = parsed.at("attempt");
  if (!attempt.is_number_integer() || attempt.get<std::int64_t>() != upload->attempt) std::abort();
  const json& samples = parsed.at("samples");
  if (!samples.is_array() || samples.size() != upload->samples.size()) std::abort();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const std::string expected =
        shearflow::sample_to_json(shearflow::sample_from_json(samples[k])).dump();
    if (shearflow::sample_to_json(upload->samples[k]).dump() != expected) std::abort();
    const json row = json::parse(upload->texts[k], nullptr, false);
    if (row.is_discarded()) std::abort();
    if (shearflow::sample_to_json(shearflow::sample_from_json(row)).dump() != expected)
      std::abort();
  }
  return 0;
}
