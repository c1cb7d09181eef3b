#pragma once

// Engine version: part of every job's identity, so a physics change never
// silently mixes results of two engines in one aggregate.
namespace shearflow {
inline constexpr const char* kEngineVersion = "shearflow-core/1";
}  // namespace shearflow
