#include "neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "contact_law.hpp"

namespace shearflow {
namespace {

// Wraps a coordinate into [low, low + period).
double wrap(double value, double low, double period) {
  double wrapped = value - period * std::floor((value - low) / period);
  if (wrapped >= low + period) wrapped -= period;  // rounding at the upper edge
  return wrapped;
}

}  // namespace

void NeighborList::build(ParticleSystem& system) {
  const std::size_t n = system.size();
  for (std::size_t i = 0; i < n; ++i) {
    system.x[i] = wrap(system.x[i], 0.0, system.box_x);
    if (system.periodic_y) system.y[i] = wrap(system.y[i], system.y_low, system.box_y);
  }
  x_ref_ = system.x;
  y_ref_ = system.y;
  list_pairs(system);
}

void NeighborList::build_from_reference(const ParticleSystem& system, std::vector<double> x_ref,
                                        std::vector<double> y_ref) {
  x_ref_ = std::move(x_ref);
  y_ref_ = std::move(y_ref);
  list_pairs(system);
}

bool NeighborList::needs_rebuild(const ParticleSystem& system) const {
  const std::size_t n = system.size();
  if (x_ref_.size() != n) return true;
  if (n == 0) return false;
  const double limit = skin_ * skin_;
  const double* x = system.x.data();
  const double* y = system.y.data();
  const std::int32_t* members = band_members_.data();
  const int bands = static_cast<int>(band_start_.size()) - 1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Each band's bounding box of the displacements since the build.
  band_bounds_.resize(4 * static_cast<std::size_t>(bands));
  double* bounds = band_bounds_.data();
  double all_min_dy = kInf, all_max_dy = -kInf;
  for (int b = 0; b < bands; ++b) {
    double min_dx = kInf, max_dx = -kInf, min_dy = kInf, max_dy = -kInf;
#if defined(__SSE2__)
    // (dx, dy) as one pair, against the band-ordered interleaved reference positions;
    // _mm_min_pd(d, low) is d < low ? d : low, std::min(low, d), and so for max. Two
    // chains of bounds (even and odd members), so that each min and max waits on the
    // one two members back: the bounds are the same whatever the order (up to the sign
    // of a zero, which changes no spread).
    const double* reference = band_reference_xy_.data();
    __m128d low = _mm_set1_pd(kInf), high = _mm_set1_pd(-kInf);
    __m128d low_odd = low, high_odd = high;
    auto displacement = [&](int k) {
      const int i = members[k];
      return _mm_sub_pd(_mm_loadh_pd(_mm_load_sd(x + i), y + i), _mm_loadu_pd(reference + 2 * k));
    };
    int k = band_start_[b];
    for (; k + 2 <= band_start_[b + 1]; k += 2) {
      const __m128d d = displacement(k);
      const __m128d d_odd = displacement(k + 1);
      low = _mm_min_pd(d, low);
      high = _mm_max_pd(d, high);
      low_odd = _mm_min_pd(d_odd, low_odd);
      high_odd = _mm_max_pd(d_odd, high_odd);
    }
    if (k < band_start_[b + 1]) {
      const __m128d d = displacement(k);
      low = _mm_min_pd(d, low);
      high = _mm_max_pd(d, high);
    }
    low = _mm_min_pd(low_odd, low);
    high = _mm_max_pd(high_odd, high);
    min_dx = _mm_cvtsd_f64(low);
    min_dy = _mm_cvtsd_f64(_mm_unpackhi_pd(low, low));
    max_dx = _mm_cvtsd_f64(high);
    max_dy = _mm_cvtsd_f64(_mm_unpackhi_pd(high, high));
#else
    const double* xr = x_ref_.data();
    const double* yr = y_ref_.data();
    for (int k = band_start_[b]; k < band_start_[b + 1]; ++k) {
      const int i = members[k];
      const double dx = x[i] - xr[i];
      const double dy = y[i] - yr[i];
      min_dx = std::min(min_dx, dx);
      max_dx = std::max(max_dx, dx);
      min_dy = std::min(min_dy, dy);
      max_dy = std::max(max_dy, dy);
    }
#endif
    bounds[4 * b] = min_dx;
    bounds[4 * b + 1] = max_dx;
    bounds[4 * b + 2] = min_dy;
    bounds[4 * b + 3] = max_dy;
    all_min_dy = std::min(all_min_dy, min_dy);
    all_max_dy = std::max(all_max_dy, max_dy);
  }
  // y displacements within the skin keep a touching pair in adjacent bands.
  if (all_max_dy - all_min_dy > skin_) return true;
  const bool periodic_bands = system.periodic_y && bands >= 3;
  for (int b = 0; b < bands; ++b) {
    const double* low = bounds + 4 * b;
    int above = b + 1;
    if (above == bands) above = periodic_bands ? 0 : b;
    const double* high = bounds + 4 * above;
    const double min_x = std::min(low[0], high[0]);
    if (min_x == kInf) continue;  // both empty
    const double spread_x = std::max(low[1], high[1]) - min_x;
    const double spread_y = std::max(low[3], high[3]) - std::min(low[2], high[2]);
    if (spread_x * spread_x + spread_y * spread_y > limit) return true;
  }
  return false;
}

bool NeighborList::update(ParticleSystem& system) {
  if (!needs_rebuild(system)) return false;
  build(system);
  return true;
}

// Cell list with cells at least (largest diameter + skin) wide; a half stencil
// visits each pair of neighbouring cells once. The order of the pairs depends only on
// the reference positions, so a rebuild from saved ones gives the same list.
void NeighborList::list_pairs(const ParticleSystem& system) {
  ++builds_;
  const std::size_t n = system.size();
  first.clear();
  second.clear();
  shift_x.clear();
  shift_y.clear();
  sigma.clear();
  stiffness.clear();
  wrapped_.clear();
  wrapped_begin = 0;
  if (n == 0) {
    first_xy.clear();
    bulk_ends.clear();
    second_xy.clear();
    cell_particles_.clear();
    incidence.build(first, second, cell_particles_);
    return;
  }

  max_diameter_ = *std::max_element(system.diameter.begin(), system.diameter.end());
  const double reach = max_diameter_ + skin_;
  const double lx = system.box_x;
  const int nx = std::max(1, static_cast<int>(std::floor(lx / reach)));
  double y_min, span_y;
  int ny;
  if (system.periodic_y) {
    y_min = system.y_low;
    span_y = system.box_y;
    ny = std::max(1, static_cast<int>(std::floor(span_y / reach)));
  } else {
    const auto [lo, hi] = std::minmax_element(y_ref_.begin(), y_ref_.end());
    y_min = *lo;
    span_y = *hi - *lo;
    ny = static_cast<int>(std::floor(span_y / reach)) + 1;
  }
  const double cell_w = lx / nx;
  const double cell_h = system.periodic_y ? span_y / ny : reach;

  // The bands of needs_rebuild, by reference y: over the periodic height (three at
  // least, since band 0 neighbours the last), or over the reference span; each at
  // least one largest diameter plus the skin high.
  {
    const double band_height = (max_diameter_ + skin_) * (1.0 + 1e-9);  // rounding margin
    int bands = std::max(1, static_cast<int>(std::floor(span_y / band_height)));
    if (system.periodic_y && bands < 3) bands = 1;
    const double per_height = bands / std::max(span_y, band_height);
    std::vector<std::int32_t> band_of(n);
    band_start_.assign(bands + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      band_of[i] =
          std::clamp(static_cast<int>(std::floor((y_ref_[i] - y_min) * per_height)), 0, bands - 1);
      ++band_start_[band_of[i] + 1];
    }
    for (int b = 0; b < bands; ++b) band_start_[b + 1] += band_start_[b];
    band_members_.resize(n);
    std::vector<std::int32_t> next(band_start_.begin(), band_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) band_members_[next[band_of[i]]++] = static_cast<int>(i);
    band_reference_xy_.resize(2 * n);
    for (std::size_t k = 0; k < n; ++k) {
      band_reference_xy_[2 * k] = x_ref_[band_members_[k]];
      band_reference_xy_[2 * k + 1] = y_ref_[band_members_[k]];
    }
  }

  // Counting sort of particles into cells (stable, so the order is deterministic).
  const int cells = nx * ny;
  std::vector<std::int32_t> cell_of(n);
  cell_start_.assign(cells + 1, 0);
  // The cells first, in a loop of their own that the compiler vectorises (the same
  // divisions), then the counts.
  {
    const double* __restrict x_ref = x_ref_.data();
    const double* __restrict y_ref = y_ref_.data();
    std::int32_t* __restrict cell = cell_of.data();
    for (std::size_t i = 0; i < n; ++i) {
      const int cx = std::min(nx - 1, static_cast<int>(x_ref[i] / cell_w));
      const int cy = std::clamp(static_cast<int>((y_ref[i] - y_min) / cell_h), 0, ny - 1);
      cell[i] = cy * nx + cx;
    }
  }
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[cell_of[i] + 1];
  for (int c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_particles_[fill[cell_of[i]]++] = static_cast<int>(i);

  const double half_x = 0.5 * lx;
  const double half_y = 0.5 * system.box_y;
  auto try_pair = [&](int i, int j) {
    if (system.is_wall(i) && system.is_wall(j)) return;
    double dx = x_ref_[i] - x_ref_[j];
    double dy = y_ref_[i] - y_ref_[j];
    double sx = 0.0, sy = 0.0;
    if (dx > half_x)
      sx = -lx;
    else if (dx < -half_x)
      sx = lx;
    if (system.periodic_y) {
      if (dy > half_y)
        sy = -system.box_y;
      else if (dy < -half_y)
        sy = system.box_y;
    }
    dx += sx;
    dy += sy;
    const double s = 0.5 * (system.diameter[i] + system.diameter[j]);
    const double cutoff = s + skin_;
    if (dx * dx + dy * dy < cutoff * cutoff) {
      if (sx != 0.0 || sy != 0.0) {
        wrapped_.push_back({i, j, sx, sy, s});
        return;
      }
      first.push_back(i);
      second.push_back(j);
      sigma.push_back(s);
    }
  };

  // Fewer than three cells along a periodic direction: the stencil would meet a cell
  // twice, so list all pairs directly (small test systems only).
  if (nx < 3 || (system.periodic_y && ny < 3)) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) try_pair(static_cast<int>(i), static_cast<int>(j));
    }
    finish_list(system);
    return;
  }

  // Half stencil: the cell itself (j after i), east, and the three cells above. The
  // image shift of a neighbouring cell is the same for all its pairs, so it is found
  // once per cell pair, and i's data is read once per cell pair. The candidates' data
  // is read from copies in cell order (what the inner loop reads lies together, with
  // no index to load first), the same values.
  cell_x_.resize(n);
  cell_y_.resize(n);
  cell_diameter_.resize(n);
  cell_wall_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t i = cell_particles_[k];
    cell_x_[k] = x_ref_[i];
    cell_y_[k] = y_ref_[i];
    cell_diameter_[k] = system.diameter[i];
    cell_wall_[k] = system.is_wall(i);
  }
  // The inside pairs are written at `listed` without a branch on the distance (each
  // candidate is stored, and kept by advancing `listed` when it is near): the same
  // pairs in the same order as appending the near ones, without the mispredictions.
  std::size_t listed = 0;
  auto list_cell_pair = [&](int c, int o, double sx, double sy) {
    const bool shifted = sx != 0.0 || sy != 0.0;
    const int c_end = cell_start_[c + 1];
    const int o_begin = cell_start_[o];
    const int o_end = cell_start_[o + 1];
    if (!shifted) {
      const std::size_t candidates = static_cast<std::size_t>(c_end - cell_start_[c]) *
                                     static_cast<std::size_t>(o_end - o_begin);
      if (listed + candidates > first.size()) {
        const std::size_t size = std::max(2 * first.size(), listed + candidates);
        first.resize(size);
        second.resize(size);
        sigma.resize(size);
      }
    }
    std::int32_t* __restrict first_out = first.data();
    std::int32_t* __restrict second_out = second.data();
    double* __restrict sigma_out = sigma.data();
    const std::int32_t* __restrict particles = cell_particles_.data();
    const double* __restrict x_ref = cell_x_.data();
    const double* __restrict y_ref = cell_y_.data();
    const double* __restrict diameter = cell_diameter_.data();
    const std::uint8_t* __restrict wall = cell_wall_.data();
    const double skin = skin_;
    std::size_t count = listed;
    for (int a = cell_start_[c]; a < c_end; ++a) {
      const int i = particles[a];
      const double xi = x_ref[a] + sx;
      const double yi = y_ref[a] + sy;
      const double di = diameter[a];
      const std::uint8_t wall_i = wall[a];
      for (int b = o == c ? a + 1 : o_begin; b < o_end; ++b) {
        const double dx = xi - x_ref[b];
        const double dy = yi - y_ref[b];
        const double sij = 0.5 * (di + diameter[b]);
        const double cutoff = sij + skin;
        const bool near = !(wall_i & wall[b]) & (dx * dx + dy * dy < cutoff * cutoff);
        if (shifted) {
          if (near) wrapped_.push_back({i, particles[b], sx, sy, sij});
        } else {
          first_out[count] = i;
          second_out[count] = particles[b];
          sigma_out[count] = sij;
          count += near;
        }
      }
    }
    listed = count;
  };
  constexpr int kStencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < ny; ++cy) {
    for (int cx = 0; cx < nx; ++cx) {
      const int c = cy * nx + cx;
      list_cell_pair(c, c, 0.0, 0.0);
      for (const auto& offset : kStencil) {
        int ox = cx + offset[0];
        int oy = cy + offset[1];
        // j's cell across an edge: dx = x_i - x_j + shift brings j to its nearest image.
        double sx = 0.0, sy = 0.0;
        if (ox == nx) {
          ox = 0;
          sx = -lx;
        }
        if (ox < 0) {
          ox = nx - 1;
          sx = lx;
        }
        if (oy == ny) {
          if (!system.periodic_y) continue;
          oy = 0;
          sy = -system.box_y;
        }
        list_cell_pair(c, oy * nx + ox, sx, sy);
      }
    }
  }
  first.resize(listed);
  second.resize(listed);
  sigma.resize(listed);
  finish_list(system);
}

// Appends the pairs that cross a periodic edge after the others, fills the shift and
// stiffness arrays and sees the pairs from each particle, in cell order.
void NeighborList::finish_list(const ParticleSystem& system) {
  wrapped_begin = first.size();
  shift_x.assign(wrapped_begin, 0.0);
  shift_y.assign(wrapped_begin, 0.0);
  for (const WrappedPair& pair : wrapped_) {
    first.push_back(pair.i);
    second.push_back(pair.j);
    shift_x.push_back(pair.shift_x);
    shift_y.push_back(pair.shift_y);
    sigma.push_back(pair.sigma);
  }
  stiffness.resize(sigma.size());
  for (std::size_t p = 0; p < sigma.size(); ++p)
    stiffness[p] = HarmonicDampedContact::stiffness(sigma[p]);
  bulk_ends.resize(first.size());
  for (std::size_t p = 0; p < first.size(); ++p) {
    bulk_ends[p] = static_cast<double>(!system.is_wall(first[p])) + !system.is_wall(second[p]);
  }
  first_xy.resize(first.size());
  second_xy.resize(second.size());
  for (std::size_t p = 0; p < first.size(); ++p) {
    first_xy[p] = 2 * static_cast<std::uint32_t>(first[p]);
    second_xy[p] = 2 * static_cast<std::uint32_t>(second[p]);
  }
  incidence.build(first, second, cell_particles_);
}

}  // namespace shearflow
