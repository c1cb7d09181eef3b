#pragma once

#include <cstdint>
#include <vector>

#include "pair_incidence.hpp"
#include "particle_system.hpp"

namespace shearflow {

// Verlet half list built from a cell list: each pair (i, j) once, with the periodic
// image shift of j. A pair enters when r < s_ij + skin; the list is rebuilt only when
// two particles that may now touch have moved more than skin relative to each other
// since the last build (see needs_rebuild), so a rigidly sliding wall and the bulk
// that moves with it do not force rebuilds. Wall-wall pairs are never listed.
// Positions are wrapped into the box at each build only, so the shifts stay valid
// between builds.
class NeighborList {
 public:
  static constexpr double kDefaultSkin = 0.3;
  // The skin a run at time step dt uses: kDefaultSkin up to dt = 0.05, 6 dt above. A
  // larger step moves the disks further per step, so more steps end in a rebuild, and
  // a larger skin trades rebuilds for pairs: at dt = 0.1 a run is 13 % (the standard
  // cell) to 17 % (a vibrated wall) cheaper with 0.6 than with 0.3, and costs more again
  // at 0.8 and 1.0 (2026-12-22). Every dt up to 0.05 keeps 0.3, and so its runs' bits.
  static double skin_for(double dt) { return dt > 0.05 ? 6.0 * dt : kDefaultSkin; }

  explicit NeighborList(double skin = kDefaultSkin) : skin_(skin) {}

  // Wraps positions, bins them and lists the pairs; records the reference positions.
  void build(ParticleSystem& system);
  // Lists the pairs from saved reference positions (resume): same pairs, same order.
  void build_from_reference(const ParticleSystem& system, std::vector<double> x_ref,
                            std::vector<double> y_ref);
  // True when the list may miss a touching pair. An unlisted pair was at least
  // s_ij + skin apart at the build, so it touches only if its two displacements since
  // then differ by more than the skin. The particles are put in horizontal bands by
  // their reference y, each one largest diameter plus the skin high; while all y
  // displacements lie within the skin of each other, a touching pair lies in one band
  // or two adjacent ones, so it is enough that the displacements of each band and its
  // upper neighbour spread by no more than the skin. A common drift (the top wall and
  // the bulk that follows it) costs nothing: the walls' rigid sliding does not force
  // rebuilds. A function of the positions and the reference positions only, so a
  // resumed run rebuilds at the same steps.
  bool needs_rebuild(const ParticleSystem& system) const;
  // Rebuilds when needed; returns true if it did.
  bool update(ParticleSystem& system);

  std::size_t pair_count() const { return first.size(); }
  double skin() const { return skin_; }
  std::uint64_t builds() const { return builds_; }
  const std::vector<double>& x_reference() const { return x_ref_; }
  const std::vector<double>& y_reference() const { return y_ref_; }

  // The pairs, as parallel arrays (read by the force loop): pairs [0, wrapped_begin)
  // lie inside the box (zero shift), pairs [wrapped_begin, pair_count()) cross a
  // periodic edge. sigma is s_ij and stiffness 1/s_ij^2, looked up once per build.
  std::vector<std::int32_t> first, second;
  std::vector<double> shift_x, shift_y;
  std::vector<double> sigma, stiffness;
  std::vector<double> bulk_ends;  // how many of the pair's two particles are bulk ones
  std::size_t wrapped_begin = 0;
  // For the SIMD force loop: first and second as the offsets 2i, 2j into interleaved
  // (x, y) arrays, and the same pairs seen from each particle.
  std::vector<std::uint32_t> first_xy, second_xy;
  PairIncidence incidence;

 private:
  void list_pairs(const ParticleSystem& system);
  void finish_list(const ParticleSystem& system);

  struct WrappedPair {
    std::int32_t i, j;
    double shift_x, shift_y, sigma;
  };
  std::vector<WrappedPair> wrapped_;

  double skin_;
  double max_diameter_ = 0.0;
  // The bands of needs_rebuild, fixed at each build: band b holds particles
  // band_members_[band_start_[b] .. band_start_[b + 1]).
  std::vector<std::int32_t> band_start_, band_members_;
  std::vector<double> band_reference_xy_;  // (x_ref, y_ref) of band_members_, interleaved
  std::uint64_t builds_ = 0;
  mutable std::vector<double> band_bounds_;  // per band: min dx, max dx, min dy, max dy
  std::vector<double> x_ref_, y_ref_;
  std::vector<std::int32_t> cell_start_, cell_particles_;
  // Reference positions, diameters and wall flags in the order of cell_particles_.
  std::vector<double> cell_x_, cell_y_, cell_diameter_;
  std::vector<std::uint8_t> cell_wall_;
};

}  // namespace shearflow
