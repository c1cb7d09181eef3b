#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace shearflow {

// SHA-256 (FIPS 180-4) of `data`.
std::array<std::uint8_t, 32> sha256(std::span<const std::uint8_t> data);
std::array<std::uint8_t, 32> sha256(std::string_view text);

// Lower-case hex of the digest.
std::string sha256_hex(std::span<const std::uint8_t> data);
std::string sha256_hex(std::string_view text);

// The id of a canonical text: the first 16 hex digits of its SHA-256 (the ids of jobs,
// parameter points and sweeps).
std::string content_id(std::string_view canonical);

}  // namespace shearflow
