// libFuzzer target: the spec and sweep parsers on arbitrary bytes. Whatever the input,
// they must either return a valid result or throw std::invalid_argument: any other
// exception, a crash, a sanitizer report or a hang is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "json/spec_json.hpp"
#include "sweep_expansion.hpp"

namespace {

using nlohmann::json;

// Checks what an accepted spec must satisfy: valid, and stable through its JSON form.
void check_accepted_spec(const shearflow::ExperimentSpec& spec) {
  spec.validate();
  const shearflow::ExperimentSpec again = shearflow::spec_from_json(shearflow::spec_to_json(spec));
  if (shearflow::canonical_spec(again) != shearflow::canonical_spec(spec)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const json parsed = json::parse(data, data + size, nullptr, false);
  if (parsed.is_discarded()) return 0;
  try {
    check_accepted_spec(shearflow::spec_from_json(parsed));
  } catch (const std::invalid_argument&) {
  }
  // The same document as a sweep request, and as the base of a small one.
  // Sweeps are expanded only when small: a large one runs the same code, only longer,
  // and would slow the fuzzer to a crawl (the limit itself is tested elsewhere).
  const std::size_t jobs = shearflow::requested_job_count(parsed);
  try {
    if (jobs > 256) throw std::invalid_argument("too many jobs to expand while fuzzing");
    const auto sweep = shearflow::expand_sweep(parsed);
    for (const auto& job : sweep.jobs) check_accepted_spec(job.spec);
    if (sweep.jobs.size() > shearflow::kMaxJobsPerSweep) std::abort();
  } catch (const std::invalid_argument&) {
  }
  if (parsed.is_object()) {
    try {
      shearflow::expand_sweep(json{{"name", "fuzz"}, {"base", parsed}, {"seeds", 2}});
    } catch (const std::invalid_argument&) {
    }
  }
  return 0;
}
