#pragma once

#include <cstdint>
#include <vector>

#include "particle_system.hpp"

namespace shearflow {

// Verlet half list for the Couette cell, where no direction is periodic: a cell list
// over the bounding box of the particles, each pair (i, j) once with r < s_ij + skin,
// rebuilt when any particle (rings included: the inner ring turns) has moved more
// than skin / 2 since the last build. Ring-ring pairs are never listed.
class CouetteNeighborList {
 public:
  static constexpr double kDefaultSkin = 0.3;

  explicit CouetteNeighborList(double skin = kDefaultSkin) : skin_(skin) {}

  // Bins the current positions, lists the pairs and records them as the reference.
  void build(const ParticleSystem& system);
  // Lists the pairs from saved reference positions (resume): same pairs, same order.
  void build_from_reference(const ParticleSystem& system, std::vector<double> x_ref,
                            std::vector<double> y_ref);
  bool needs_rebuild(const ParticleSystem& system) const;
  // Rebuilds when needed; returns true if it did.
  bool update(const ParticleSystem& system);

  std::size_t pair_count() const { return first.size(); }
  std::uint64_t builds() const { return builds_; }
  const std::vector<double>& x_reference() const { return x_ref_; }
  const std::vector<double>& y_reference() const { return y_ref_; }

  // The pairs as parallel arrays: indices, s_ij and the stiffness 1 / s_ij^2.
  std::vector<std::int32_t> first, second;
  std::vector<double> sigma, stiffness;

 private:
  void list_pairs(const ParticleSystem& system);

  double skin_;
  std::uint64_t builds_ = 0;
  std::vector<double> x_ref_, y_ref_;
  std::vector<std::int32_t> cell_start_, cell_particles_;
};

}  // namespace shearflow
