#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sample.hpp"

namespace shearflow {

// A worker's sample upload, {"attempt": A, "samples": [...]}, read by simdjson: the
// service's hottest input (a planar sample is about 2.7 kB of numbers), which
// nlohmann's parser reads at about 90 MB/s. Each sample's row text is its own text
// from the body, minified.
struct SampleUpload {
  std::int64_t attempt = 0;
  std::vector<Sample> samples;
  std::vector<std::string> texts;  // texts[k]: the row text of samples[k]
};

// The upload, when the body is one that this fast path reads exactly as the general
// one (parse_body, require_attempt, sample_from_json) would: an object with the keys
// attempt (an integer >= 1) and samples (an array of at most max_samples), each sample
// an object of planar-shear keys only (no glass, Couette or tracer keys), each key once,
// the required ones present, index and step integers >= 0 and every other value a
// number or an array of numbers. Anything else, bad input included, gives nullopt:
// the caller then takes the general path, which reads it or names what is wrong.
std::optional<SampleUpload> read_sample_upload(std::string_view body, std::size_t max_samples);

}  // namespace shearflow
