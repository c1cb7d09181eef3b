#include "couette_neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "contact_law.hpp"

namespace shearflow {

void CouetteNeighborList::build(const ParticleSystem& system) {
  x_ref_ = system.x;
  y_ref_ = system.y;
  list_pairs(system);
}

void CouetteNeighborList::build_from_reference(const ParticleSystem& system,
                                               std::vector<double> x_ref,
                                               std::vector<double> y_ref) {
  x_ref_ = std::move(x_ref);
  y_ref_ = std::move(y_ref);
  list_pairs(system);
}

bool CouetteNeighborList::needs_rebuild(const ParticleSystem& system) const {
  if (x_ref_.size() != system.size()) return true;
  const double limit = 0.25 * skin_ * skin_;
  bool moved = false;
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double dx = system.x[i] - x_ref_[i];
    const double dy = system.y[i] - y_ref_[i];
    moved |= dx * dx + dy * dy > limit;
  }
  return moved;
}

bool CouetteNeighborList::update(const ParticleSystem& system) {
  if (!needs_rebuild(system)) return false;
  build(system);
  return true;
}

// Cells at least (largest diameter + skin) wide over the bounding box of the reference
// positions; a half stencil (the cell itself, then east, north-west, north, north-east)
// visits each pair of neighbouring cells once. The order of the pairs depends only on
// the reference positions, so a rebuild from saved ones gives the same list.
void CouetteNeighborList::list_pairs(const ParticleSystem& system) {
  ++builds_;
  first.clear();
  second.clear();
  sigma.clear();
  stiffness.clear();
  const std::size_t n = system.size();
  if (n == 0) return;
  const double max_diameter = *std::max_element(system.diameter.begin(), system.diameter.end());
  const double reach = max_diameter + skin_;
  const auto [x_low, x_high] = std::minmax_element(x_ref_.begin(), x_ref_.end());
  const auto [y_low, y_high] = std::minmax_element(y_ref_.begin(), y_ref_.end());
  const int nx = std::max(1, static_cast<int>(std::floor((*x_high - *x_low) / reach)));
  const int ny = std::max(1, static_cast<int>(std::floor((*y_high - *y_low) / reach)));
  const double cell_x = (*x_high - *x_low) / nx;
  const double cell_y = (*y_high - *y_low) / ny;
  auto cell_of = [&](std::size_t i) {
    const int cx =
        cell_x > 0.0 ? std::min(nx - 1, static_cast<int>((x_ref_[i] - *x_low) / cell_x)) : 0;
    const int cy =
        cell_y > 0.0 ? std::min(ny - 1, static_cast<int>((y_ref_[i] - *y_low) / cell_y)) : 0;
    return cy * nx + cx;
  };
  // Counting sort of the particles into cells, each cell's particles in index order.
  cell_start_.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
  std::vector<std::int32_t> cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell[i] = cell_of(i);
    ++cell_start_[cell[i] + 1];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  cell_particles_.assign(n, 0);
  std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_particles_[fill[cell[i]]++] = static_cast<int>(i);

  auto consider = [&](int i, int j) {
    if (system.is_wall(i) && system.is_wall(j)) return;
    const double s = 0.5 * (system.diameter[i] + system.diameter[j]);
    const double dx = x_ref_[i] - x_ref_[j];
    const double dy = y_ref_[i] - y_ref_[j];
    const double cutoff = s + skin_;
    if (dx * dx + dy * dy >= cutoff * cutoff) return;
    first.push_back(std::min(i, j));
    second.push_back(std::max(i, j));
    sigma.push_back(s);
    stiffness.push_back(HarmonicDampedContact::stiffness(s));
  };
  constexpr int kStencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < ny; ++cy) {
    for (int cx = 0; cx < nx; ++cx) {
      const int c = cy * nx + cx;
      for (int a = cell_start_[c]; a < cell_start_[c + 1]; ++a) {
        for (int b = a + 1; b < cell_start_[c + 1]; ++b) {
          consider(cell_particles_[a], cell_particles_[b]);
        }
      }
      for (const auto& offset : kStencil) {
        const int ox = cx + offset[0];
        const int oy = cy + offset[1];
        if (ox < 0 || ox >= nx || oy >= ny) continue;
        const int o = oy * nx + ox;
        for (int a = cell_start_[c]; a < cell_start_[c + 1]; ++a) {
          for (int b = cell_start_[o]; b < cell_start_[o + 1]; ++b) {
            consider(cell_particles_[a], cell_particles_[b]);
          }
        }
      }
    }
  }
}

}  // namespace shearflow
