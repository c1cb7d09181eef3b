#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "spec.hpp"

namespace shearflow {

// The pieces of the binary checkpoint shared by the planar cell's (checkpoint.cpp) and
// the Couette cell's (couette_checkpoint.cpp): raw little-endian writing and bounds-
// checked reading, the spec, and the envelope (magic, version, length, checksum).

class ByteWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* raw = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
  }
  template <typename T>
  void put_vector(const std::vector<T>& values) {
    put<std::uint64_t>(values.size());
    const auto* raw = reinterpret_cast<const std::uint8_t*>(values.data());
    bytes_.insert(bytes_.end(), raw, raw + values.size() * sizeof(T));
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  template <typename T>
  T get() {
    require(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  template <typename T>
  std::vector<T> get_vector() {
    const auto count = get<std::uint64_t>();
    if (count > (bytes_.size() - offset_) / sizeof(T)) {
      throw std::invalid_argument("checkpoint: array of " + std::to_string(count) +
                                  " elements at byte " + std::to_string(offset_) +
                                  " runs past the end of the file");
    }
    std::vector<T> values(count);
    // An empty vector's data() may be null, and memcpy from or to null is undefined
    // even for zero bytes.
    if (count > 0) std::memcpy(values.data(), bytes_.data() + offset_, count * sizeof(T));
    offset_ += count * sizeof(T);
    return values;
  }
  bool at_end() const { return offset_ == bytes_.size(); }

 private:
  void require(std::size_t n) const {
    if (bytes_.size() - offset_ < n) {
      throw std::invalid_argument("checkpoint: truncated at byte " + std::to_string(offset_));
    }
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t offset_ = 0;
};

// The spec, field by field in the order of spec_fields() (the fields each format version
// carries: in_checkpoint; version 4, the Couette cell's, adds the geometry code and R_1,
// R_2, Omega). get_spec validates what it read.
void put_spec(ByteWriter& out, const ExperimentSpec& spec);
ExperimentSpec get_spec(ByteReader& in, std::uint32_t version);

struct CheckpointPayload {
  std::uint32_t version = 0;
  std::span<const std::uint8_t> bytes;
};

// Checks magic, version, length and checksum; returns the version and the payload.
CheckpointPayload open_checkpoint(std::span<const std::uint8_t> bytes);
// Wraps a payload in the envelope of the given format version.
std::vector<std::uint8_t> seal_checkpoint(std::uint32_t version,
                                          const std::vector<std::uint8_t>& payload);

}  // namespace shearflow
