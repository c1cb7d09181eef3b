#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "sample.hpp"
#include "spec.hpp"

namespace shearflow {

// Checks that `sample`, the one at `position` in an upload, fits the job of `spec`:
// one value per bin of the job in every profile, the step at which the job's sample
// of that index ends, every number finite, the shear-wave data only in that
// protocol. Throws UnprocessableError ("sample_mismatch" or "sample_not_finite")
// naming the field and the value.
void check_sample_fits_job(const Sample& sample, const ExperimentSpec& spec, std::size_t position);

// Checks a whole checkpoint, not just its header: it must decode into a consistent
// state (decode_checkpoint), so a worker that resumes from it never gets a file that
// passed the checksum but cannot be read. Throws UnprocessableError "bad_checkpoint".
void check_checkpoint_decodes(std::span<const std::uint8_t> bytes);

}  // namespace shearflow
