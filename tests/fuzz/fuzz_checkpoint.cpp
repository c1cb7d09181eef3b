// libFuzzer target: the checkpoint decoder on arbitrary bytes. It must either return
// a consistent state or throw std::invalid_argument; never crash, read out of bounds
// or allocate without bound. Most mutations break the checksum, which would stop the
// decoder at the envelope, so for inputs whose first byte is odd the target first
// rewrites the length field and the checksum to match: the payload parser then sees
// the mutated bytes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <stdexcept>
#include <vector>

#include "checkpoint.hpp"
#include "simulation.hpp"

namespace {

constexpr std::size_t kHeaderBytes = 24;  // magic, version, reserved, payload length
constexpr std::size_t kTrailerBytes = 8;  // FNV-1a-64 of everything before it

void decode_and_check(std::span<const std::uint8_t> bytes) {
  try {
    const shearflow::CheckpointInfo info = shearflow::inspect_checkpoint(bytes);
    info.spec.validate();
  } catch (const std::invalid_argument&) {
  }
  try {
    const shearflow::SimulationState state = shearflow::decode_checkpoint(bytes);
    state.spec.validate();
    // A decoded state re-encodes to bytes that decode and re-encode to themselves
    // (not always to the input: a reserved field or a flag byte of 2 reads as 0 or 1).
    const std::vector<std::uint8_t> once = shearflow::encode_checkpoint(state);
    const std::vector<std::uint8_t> twice =
        shearflow::encode_checkpoint(shearflow::decode_checkpoint(once));
    if (once != twice) std::abort();
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool fix_envelope = (data[0] & 1) != 0;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  if (fix_envelope && bytes.size() >= kHeaderBytes + kTrailerBytes) {
    const std::uint64_t payload = bytes.size() - kHeaderBytes - kTrailerBytes;
    std::memcpy(bytes.data() + 16, &payload, sizeof payload);
    const std::uint64_t checksum = shearflow::fnv1a64(
        std::span<const std::uint8_t>(bytes.data(), bytes.size() - kTrailerBytes));
    std::memcpy(bytes.data() + bytes.size() - kTrailerBytes, &checksum, sizeof checksum);
  }
  decode_and_check(bytes);
  return 0;
}
