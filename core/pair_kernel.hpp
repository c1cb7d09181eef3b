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

// The observables' sums of one pair loop in kLanes interleaved partial sums: the pair
// at position k from the loop's begin adds to lane k % kLanes, and the lanes are added
// to PairObservables in order 0 .. kLanes - 1 at the end. The scalar loop and both SIMD
// kernels (kLanes = one AVX-512 vector, two AVX2 ones) keep this order, so every kernel
// gives the same bits, and a SIMD batch adds its terms in one vector add per sum rather
// than lane by lane. The bulk-contact count is an integer, the same in any order.
struct ObservedLanes {
  static constexpr int kLanes = 8;
  alignas(64) double conservative[kLanes] = {};
  alignas(64) double damping[kLanes] = {};
  alignas(64) double energy[kLanes] = {};
  alignas(64) double contacts[kLanes] = {};  // whole numbers, exact below 2^53

  void finish(PairObservables& observed) const {
    double count = 0.0;
    for (int lane = 0; lane < kLanes; ++lane) {
      observed.virial_xy_conservative += conservative[lane];
      observed.virial_xy_damping += damping[lane];
      observed.potential_energy += energy[lane];
      count += contacts[lane];
    }
    observed.bulk_contacts += static_cast<std::uint64_t>(count);
  }
};

// What a pair loop reads and writes: the particles' arrays and the list's.
struct PairArrays {
  double* fx;
  double* fy;
  const double* x;
  const double* y;
  const double* vx;
  const double* vy;
  const std::int32_t* first;
  const std::int32_t* second;
  const double* shift_x;
  const double* shift_y;
  const double* sigma;
  const double* stiffness;
  const double* bulk_ends;  // per pair, how many of its two particles are bulk ones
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

// Adds the observables' terms of one touching pair, the k-th from the loop's begin.
SHEARFLOW_ALWAYS_INLINE void observe_pair(ObservedLanes& lanes, std::size_t k, double dx,
                                          double spring, double damping, double r, double ny,
                                          double sigma, double bulk_ends) {
  const std::size_t lane = k % ObservedLanes::kLanes;
  // Eq. (4): r_ij,x F_ij,y, split into the spring and damping parts of F_ij.
  lanes.conservative[lane] += dx * spring * ny;
  lanes.damping[lane] += dx * damping * ny;
  lanes.energy[lane] += HarmonicDampedContact::energy(r, sigma);
  lanes.contacts[lane] += bulk_ends;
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
// The observables' sums, every few steps only, are added a batch at a time into the
// lanes of ObservedLanes, in the scalar loop's order of lanes.
template <class V, bool kShifted, bool kObserve>
SHEARFLOW_ALWAYS_INLINE void simd_pair_loop(const PairArrays& a, const HarmonicDampedContact& law,
                                            std::size_t begin, std::size_t end,
                                            PairObservables& observed) {
  constexpr int kWidth = V::kWidth;
  static_assert(ObservedLanes::kLanes % kWidth == 0, "a batch fills whole lanes");
  ObservedLanes sums;
  // The lanes' sums in registers while the batches run: kSets vectors of each (one with
  // AVX-512, two alternating with AVX2), into sums before the last pairs.
  constexpr int kSets = ObservedLanes::kLanes / kWidth;
  V conservative[kSets], damping[kSets], energy[kSets], contacts[kSets];
  for (int set = 0; set < kSets; ++set) {
    conservative[set] = damping[set] = energy[set] = contacts[set] = V(0.0);
  }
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
      // observe_pair's terms on all W lanes at once, lanes (p - begin) % 8 onwards; an
      // untouching lane adds +0.0, which changes no sum (none is -0.0).
      const int set = kSets == 1 ? 0 : static_cast<int>((p - begin) / kWidth % kSets);
      conservative[set] = conservative[set] + V::zero_unless(touching, dx * f.spring * f.ny);
      damping[set] = damping[set] + V::zero_unless(touching, dx * f.damping * f.ny);
      energy[set] = energy[set] + V::zero_unless(touching, HarmonicDampedContact::energy(f.r, s));
      contacts[set] = contacts[set] + V::zero_unless(touching, V::load(a.bulk_ends + p));
    }
  }
  if constexpr (kObserve) {
    // The batches covered lanes 0 .. 7 in turn from begin, so the last pairs go on at
    // lane (p - begin) % 8 (observe_pair).
    for (int set = 0; set < kSets; ++set) {
      conservative[set].store(sums.conservative + set * kWidth);
      damping[set].store(sums.damping + set * kWidth);
      energy[set].store(sums.energy + set * kWidth);
      contacts[set].store(sums.contacts + set * kWidth);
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
      observe_pair(sums, p - begin, dx, f.spring, f.damping, f.r, f.ny, s, a.bulk_ends[p]);
    }
  }
  if constexpr (kObserve) sums.finish(observed);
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
