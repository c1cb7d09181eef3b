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
  // The SIMD kernels read positions and velocities as interleaved (x, y) pairs: one
  // 16-byte access per particle instead of two 8-byte ones, at the offsets 2i and 2j
  // of each pair's particles (unsigned, so that they need no sign extension).
  const double* xy;
  const double* vxy;
  const std::uint32_t* first_xy;
  const std::uint32_t* second_xy;
  // The SIMD kernels write each pair's force instead of adding it: pair p's F_p at
  // signed_forces[4p], [4p + 1] and -F_p at [4p + 2], [4p + 3] (PairIncidence's slots
  // 4p and 4p + 2), +0.0 and -0.0 for an untouching pair; ForceCompute adds them up.
  double* signed_forces;
};

// The instruction sets a pair loop can use; ForceCompute picks the widest the CPU has.
enum class PairKernel { Scalar, Avx2, Avx512 };

// The SIMD kernels: pairs [begin, end) W at a time (W = 4 with AVX2, 8 with
// AVX-512), the last ones (fewer than W) one at a time, on the interleaved arrays.
// shifted: the pairs carry an image shift. observed: null, or the sums to add to.
// Each adds every force and sum in list order, as the scalar loop does.
void pair_loop_avx2(const PairArrays& arrays, const HarmonicDampedContact& law, std::size_t begin,
                    std::size_t end, bool shifted, PairObservables* observed);
void pair_loop_avx512(const PairArrays& arrays, const HarmonicDampedContact& law, std::size_t begin,
                      std::size_t end, bool shifted, PairObservables* observed);

// A PairIncidence as plain pointers (see pair_incidence.hpp).
struct IncidenceArrays {
  const std::int32_t* group_pairs;
  const std::int32_t* group_begin;
  std::size_t groups;
  const std::int32_t* members;
  const std::int32_t* slots;
};

// Each particle's force from the signed pair forces that a SIMD kernel wrote: its slots
// added in list order, starting from +0.0, into fx and fy.
void sum_signed_forces_avx2(const IncidenceArrays& incidence, const double* signed_forces,
                            double* fx, double* fy);
void sum_signed_forces_avx512(const IncidenceArrays& incidence, const double* signed_forces,
                              double* fx, double* fy);

// The interleaved copies that the SIMD kernels read: xy[2i] = x[i], xy[2i + 1] = y[i]
// for i < n, W particles at a time.
void interleave_avx2(const double* x, const double* y, std::size_t n, double* xy);
void interleave_avx512(const double* x, const double* y, std::size_t n, double* xy);

// Adds the sums of the observables for one touching pair (as the scalar loop does).
SHEARFLOW_ALWAYS_INLINE void observe_pair(PairObservables& observed, double dx, double spring,
                                          double damping, double r, double ny, double sigma,
                                          std::uint8_t role_i, std::uint8_t role_j) {
  // Eq. (4): r_ij,x F_ij,y, split into the spring and damping parts of F_ij.
  observed.virial_xy_conservative += dx * spring * ny;
  observed.virial_xy_damping += dx * damping * ny;
  observed.potential_energy += HarmonicDampedContact::energy(r, sigma);
  observed.bulk_contacts += (role_i == 0) + (role_j == 0);
}

// The body of both SIMD kernels, for a vector type V of V::kWidth doubles with
// +, -, *, /, sqrt, a broadcast constructor, load_pairs (the x and y of W particles
// at the given offsets of an interleaved array), interleave (the reverse), store_signed (W pairs'
// (F, -F) into signed_forces), a lane mask from less(a, b) and zero_unless(mask, a): the
// separations and relative velocities of W listed pairs are gathered, the contact law
// (HarmonicDampedContact::force, shared with the scalar loop) is evaluated on all W,
// and the forces are written, without a branch: an untouching pair's force is +0.0
// (and its negative -0.0), and adding either changes no sum (a sum that starts at +0.0
// never becomes -0.0), so once ForceCompute has added each particle's pairs in
// list order every value and every sum is the scalar loop's, which skips such pairs.
// The observables' sums, every few steps only, are added for touching lanes.
template <class V, bool kShifted, bool kObserve>
SHEARFLOW_ALWAYS_INLINE void simd_pair_loop(const PairArrays& a, const HarmonicDampedContact& law,
                                            std::size_t begin, std::size_t end,
                                            PairObservables& observed) {
  constexpr int kWidth = V::kWidth;
  alignas(64) double conservative_lanes[kWidth], damping_lanes[kWidth], energy_lanes[kWidth];
  // The arrays in locals, so that the stores of the forces do not make the compiler
  // reload them.
  const double* __restrict xy = a.xy;
  const double* __restrict vxy = a.vxy;
  const std::uint32_t* __restrict first_xy = a.first_xy;
  const std::uint32_t* __restrict second_xy = a.second_xy;
  const double* __restrict sigma = a.sigma;
  const double* __restrict stiffness = a.stiffness;
  double* __restrict signed_forces = a.signed_forces;
  const HarmonicDampedContact contact = law;  // b_n in a register, not reloaded per batch
  std::size_t p = begin;
  for (; p + kWidth <= end; p += kWidth) {
    V xi, yi, xj, yj;
    V::load_pairs(xy, first_xy + p, xi, yi);
    V::load_pairs(xy, second_xy + p, xj, yj);
    V dx = xi - xj;
    V dy = yi - yj;
    if constexpr (kShifted) {
      dx = dx + V::load(a.shift_x + p);
      dy = dy + V::load(a.shift_y + p);
    }
    const V s = V::load(sigma + p);
    const typename V::Mask touching = V::less(dx * dx + dy * dy, s * s);
    unsigned lanes = V::bits(touching);
    if (!lanes) {
      V::store_signed(V(0.0), V(0.0), signed_forces + 4 * p);
      continue;
    }
    // Read the offsets again rather than keep sixteen of them in registers across the
    // force (which spills them to vector registers and back).
    asm volatile("" ::: "memory");
    V vxi, vyi, vxj, vyj;
    V::load_pairs(vxy, first_xy + p, vxi, vyi);
    V::load_pairs(vxy, second_xy + p, vxj, vyj);
    const PairForce<V> f = contact.force(dx, dy, s, V::load(stiffness + p), vxi - vxj, vyi - vyj);
    V::store_signed(V::zero_unless(touching, f.fx), V::zero_unless(touching, f.fy),
                    signed_forces + 4 * p);
    if constexpr (kObserve) {
      // observe_pair's terms on all lanes at once, added lane by lane in list order.
      (dx * f.spring * f.ny).store(conservative_lanes);
      (dx * f.damping * f.ny).store(damping_lanes);
      HarmonicDampedContact::energy(f.r, s).store(energy_lanes);
      while (lanes) {
        const int lane = __builtin_ctz(lanes);
        lanes &= lanes - 1;
        observed.virial_xy_conservative += conservative_lanes[lane];
        observed.virial_xy_damping += damping_lanes[lane];
        observed.potential_energy += energy_lanes[lane];
        observed.bulk_contacts +=
            (a.role[a.first[p + lane]] == 0) + (a.role[a.second[p + lane]] == 0);
      }
    }
  }
  // The last pairs, one at a time.
  for (; p < end; ++p) {
    const int i = a.first[p];
    const int j = a.second[p];
    double dx = a.xy[2 * i] - a.xy[2 * j];
    double dy = a.xy[2 * i + 1] - a.xy[2 * j + 1];
    if constexpr (kShifted) {
      dx += a.shift_x[p];
      dy += a.shift_y[p];
    }
    const double s = a.sigma[p];
    double* out = a.signed_forces + 4 * p;
    if (dx * dx + dy * dy >= s * s) {
      out[0] = out[1] = 0.0;
      out[2] = out[3] = -0.0;
      continue;
    }
    const PairForce<double> f = law.force(dx, dy, s, a.stiffness[p], a.vxy[2 * i] - a.vxy[2 * j],
                                          a.vxy[2 * i + 1] - a.vxy[2 * j + 1]);
    out[0] = f.fx;
    out[1] = f.fy;
    out[2] = -f.fx;
    out[3] = -f.fy;
    if constexpr (kObserve) {
      observe_pair(observed, dx, f.spring, f.damping, f.r, f.ny, s, a.role[i], a.role[j]);
    }
  }
}

// The body of interleave_avx2 and interleave_avx512, for V with load and interleave.
template <class V>
SHEARFLOW_ALWAYS_INLINE void simd_interleave(const double* x, const double* y, std::size_t n,
                                             double* xy) {
  std::size_t i = 0;
  for (; i + V::kWidth <= n; i += V::kWidth)
    V::interleave(V::load(x + i), V::load(y + i), xy + 2 * i);
  for (; i < n; ++i) {
    xy[2 * i] = x[i];
    xy[2 * i + 1] = y[i];
  }
}

// The forces of a group's particles, members [begin, end), each with kCount slots
// (kCount < 0: count slots, in a loop), as (x, y) pairs of a 128-bit V::Pair.
template <class V, int kCount>
SHEARFLOW_ALWAYS_INLINE const std::int32_t* sum_group(const std::int32_t* slot,
                                                      const std::int32_t* members, int begin,
                                                      int end, int count,
                                                      const double* signed_forces, double* fx,
                                                      double* fy) {
  if constexpr (kCount >= 0) count = kCount;
  for (int m = begin; m < end; ++m) {
    typename V::Pair sum = V::pair_zero();
    for (int k = 0; k < count; ++k) sum = V::pair_add(sum, signed_forces + slot[k]);
    slot += count;
    V::pair_store(sum, fx + members[m], fy + members[m]);
  }
  return slot;
}

// The body of sum_signed_forces_avx2 and _avx512: group by group, the common counts
// with their loop unrolled.
template <class V>
SHEARFLOW_ALWAYS_INLINE void simd_sum_signed_forces(const IncidenceArrays& incidence,
                                                    const double* signed_forces, double* fx,
                                                    double* fy) {
  const std::int32_t* slot = incidence.slots;
  for (std::size_t g = 0; g < incidence.groups; ++g) {
    const int count = incidence.group_pairs[g];
    const int begin = incidence.group_begin[g];
    const int end = incidence.group_begin[g + 1];
    const std::int32_t* members = incidence.members;
    auto sum = [&]<int kCount>() {
      slot = sum_group<V, kCount>(slot, members, begin, end, count, signed_forces, fx, fy);
    };
    switch (count) {
      case 0:
        sum.template operator()<0>();
        break;
      case 1:
        sum.template operator()<1>();
        break;
      case 2:
        sum.template operator()<2>();
        break;
      case 3:
        sum.template operator()<3>();
        break;
      case 4:
        sum.template operator()<4>();
        break;
      case 5:
        sum.template operator()<5>();
        break;
      case 6:
        sum.template operator()<6>();
        break;
      case 7:
        sum.template operator()<7>();
        break;
      case 8:
        sum.template operator()<8>();
        break;
      case 9:
        sum.template operator()<9>();
        break;
      case 10:
        sum.template operator()<10>();
        break;
      default:
        sum.template operator()<-1>();
        break;
    }
  }
}

// Dispatches simd_pair_loop on the two flags.
template <class V>
SHEARFLOW_ALWAYS_INLINE void simd_pair_loop(const PairArrays& a, const HarmonicDampedContact& law,
                                            std::size_t begin, std::size_t end, bool shifted,
                                            PairObservables* observed) {
  PairObservables unused;
  if (observed) {
    if (shifted) {
      simd_pair_loop<V, true, true>(a, law, begin, end, *observed);
    } else {
      simd_pair_loop<V, false, true>(a, law, begin, end, *observed);
    }
  } else if (shifted) {
    simd_pair_loop<V, true, false>(a, law, begin, end, unused);
  } else {
    simd_pair_loop<V, false, false>(a, law, begin, end, unused);
  }
}

}  // namespace shearflow
