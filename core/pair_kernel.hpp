#pragma once

// The force loop over a neighbour list's pairs, as plain pointers, and the SIMD
// kernels that run it several pairs at a time. Included by force_compute.cpp and by
// the kernels' own translation units (compiled for AVX2 and AVX-512), so it includes
// nothing with out-of-line code.
#include <cstddef>
#include <cstdint>

#include "contact_law.hpp"

namespace shearflow {

// Pair sums that the observables need, from the same loop that computes forces.
struct PairObservables {
  double virial_xy_conservative = 0.0;  // sum over pairs of r_ij,x F_ij,y (spring part)
  double virial_xy_damping = 0.0;       // the same for the damping part
  double potential_energy = 0.0;        // sum of V over overlapping pairs
  std::uint64_t bulk_contacts = 0;      // overlapping pairs counted once per bulk member
};

// What a pair loop reads and writes: the particles' arrays and the list's.
struct PairArrays {
  double* fx;
  double* fy;
  const double* x;
  const double* y;
  const double* vx;
  const double* vy;
  const std::uint8_t* role;  // ParticleRole as its underlying value (Bulk = 0)
  const std::int32_t* first;
  const std::int32_t* second;
  const double* shift_x;
  const double* shift_y;
  const double* sigma;
  const double* stiffness;
};

// The instruction sets a pair loop can use; ForceCompute picks the widest the CPU has.
enum class PairKernel { Scalar, Avx2, Avx512 };

// The SIMD kernels: pairs [begin, end) W at a time (W = 4 with AVX2, 8 with
// AVX-512); return where they stopped (the last pairs, fewer than W, are left to the
// scalar loop). kShifted: the pairs carry an image shift. observed: null, or the sums
// to add to. Each adds every force and sum in list order, as the scalar loop does.
std::size_t pair_loop_avx2(const PairArrays& arrays, const HarmonicDampedContact& law,
                           std::size_t begin, std::size_t end, bool shifted,
                           PairObservables* observed);
std::size_t pair_loop_avx512(const PairArrays& arrays, const HarmonicDampedContact& law,
                             std::size_t begin, std::size_t end, bool shifted,
                             PairObservables* observed);

// The body of both SIMD kernels, for a vector type V of V::kWidth doubles with
// +, -, *, /, sqrt, a broadcast constructor, gather(base, indices), a lane mask from
// less(a, b) and zero_unless(mask, a): the separations and relative velocities of W
// listed pairs are gathered, the contact law (HarmonicDampedContact::force, shared
// with the scalar loop) is evaluated on all W, and the forces are added to the
// particles lane by lane in list order, without a branch: an untouching pair's force
// is +0.0, and adding +0.0 changes no sum (a sum that starts at +0.0 never becomes
// -0.0), so every value and every sum is the scalar loop's, which skips such pairs.
// The observables' sums, every few steps only, are added for the touching lanes.
template <class V, bool kShifted, bool kObserve>
SHEARFLOW_ALWAYS_INLINE std::size_t simd_pair_loop(const PairArrays& a,
                                                   const HarmonicDampedContact& law,
                                                   std::size_t begin, std::size_t end,
                                                   PairObservables& observed) {
  constexpr int kWidth = V::kWidth;
  alignas(64) double fpx[kWidth], fpy[kWidth];
  alignas(64) double dx_lanes[kWidth], spring_lanes[kWidth], damping_lanes[kWidth];
  alignas(64) double r_lanes[kWidth], ny_lanes[kWidth];
  std::size_t p = begin;
  for (; p + kWidth <= end; p += kWidth) {
    const std::int32_t* i = a.first + p;
    const std::int32_t* j = a.second + p;
    V dx = V::gather(a.x, i) - V::gather(a.x, j);
    V dy = V::gather(a.y, i) - V::gather(a.y, j);
    if constexpr (kShifted) {
      dx = dx + V::load(a.shift_x + p);
      dy = dy + V::load(a.shift_y + p);
    }
    const V s = V::load(a.sigma + p);
    const typename V::Mask touching = V::less(dx * dx + dy * dy, s * s);
    unsigned lanes = V::bits(touching);
    if (!lanes) continue;
    const V dvx = V::gather(a.vx, i) - V::gather(a.vx, j);
    const V dvy = V::gather(a.vy, i) - V::gather(a.vy, j);
    const PairForce<V> f = law.force(dx, dy, s, V::load(a.stiffness + p), dvx, dvy);
    V::zero_unless(touching, f.fx).store(fpx);
    V::zero_unless(touching, f.fy).store(fpy);
    for (int lane = 0; lane < kWidth; ++lane) {
      a.fx[i[lane]] += fpx[lane];
      a.fy[i[lane]] += fpy[lane];
      a.fx[j[lane]] -= fpx[lane];
      a.fy[j[lane]] -= fpy[lane];
    }
    if constexpr (kObserve) {
      dx.store(dx_lanes);
      f.spring.store(spring_lanes);
      f.damping.store(damping_lanes);
      f.r.store(r_lanes);
      f.ny.store(ny_lanes);
      while (lanes) {
        const int lane = __builtin_ctz(lanes);
        lanes &= lanes - 1;
        // Eq. (4): r_ij,x F_ij,y, split into the spring and damping parts of F_ij.
        observed.virial_xy_conservative += dx_lanes[lane] * spring_lanes[lane] * ny_lanes[lane];
        observed.virial_xy_damping += dx_lanes[lane] * damping_lanes[lane] * ny_lanes[lane];
        observed.potential_energy +=
            HarmonicDampedContact::energy(r_lanes[lane], a.sigma[p + lane]);
        observed.bulk_contacts += (a.role[i[lane]] == 0) + (a.role[j[lane]] == 0);
      }
    }
  }
  return p;
}

// Dispatches simd_pair_loop on the two flags.
template <class V>
SHEARFLOW_ALWAYS_INLINE std::size_t simd_pair_loop(const PairArrays& a,
                                                   const HarmonicDampedContact& law,
                                                   std::size_t begin, std::size_t end, bool shifted,
                                                   PairObservables* observed) {
  PairObservables unused;
  if (observed) {
    return shifted ? simd_pair_loop<V, true, true>(a, law, begin, end, *observed)
                   : simd_pair_loop<V, false, true>(a, law, begin, end, *observed);
  }
  return shifted ? simd_pair_loop<V, true, false>(a, law, begin, end, unused)
                 : simd_pair_loop<V, false, false>(a, law, begin, end, unused);
}

}  // namespace shearflow
