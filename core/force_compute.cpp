#include "force_compute.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace shearflow {

namespace {

// The pair loop over pairs [begin, end), one pair at a time. kShifted: the pairs
// cross a periodic edge and carry an image shift. kObserve: also sum what the
// observables need. The SIMD kernels (pair_kernel.hpp) do the same, W pairs at a time.
template <bool kObserve, bool kShifted>
void pair_loop(const PairArrays& a, const HarmonicDampedContact& law, std::size_t begin,
               std::size_t end, PairObservables& observed) {
  ObservedLanes lanes;
  double* __restrict fx = a.fx;
  double* __restrict fy = a.fy;
  const double* __restrict x = a.x;
  const double* __restrict y = a.y;
  const double* __restrict vx = a.vx;
  const double* __restrict vy = a.vy;
  for (std::size_t p = begin; p < end; ++p) {
    const int i = a.first[p];
    const int j = a.second[p];
    double dx = x[i] - x[j];
    double dy = y[i] - y[j];
    if constexpr (kShifted) {
      dx += a.shift_x[p];
      dy += a.shift_y[p];
    }
    const double s = a.sigma[p];
    if (dx * dx + dy * dy >= s * s) continue;
    const PairForce<double> f = law.force(dx, dy, s, a.stiffness[p], vx[i] - vx[j], vy[i] - vy[j]);
    fx[i] += f.fx;
    fy[i] += f.fy;
    fx[j] -= f.fx;
    fy[j] -= f.fy;
    if constexpr (kObserve) {
      observe_pair(lanes, p - begin, dx, f.spring, f.damping, f.r, f.ny, s, a.bulk_ends[p]);
    }
  }
  if constexpr (kObserve) lanes.finish(observed);
}

void scalar_pair_loop(const PairArrays& a, const HarmonicDampedContact& law, std::size_t begin,
                      std::size_t end, bool shifted, PairObservables* observed) {
  PairObservables unused;
  if (observed) {
    if (shifted) {
      pair_loop<true, true>(a, law, begin, end, *observed);
    } else {
      pair_loop<true, false>(a, law, begin, end, *observed);
    }
  } else if (shifted) {
    pair_loop<false, true>(a, law, begin, end, unused);
  } else {
    pair_loop<false, false>(a, law, begin, end, unused);
  }
}

}  // namespace

const char* to_string(PairKernel kernel) {
  switch (kernel) {
    case PairKernel::Scalar:
      return "scalar";
    case PairKernel::Avx2:
      return "avx2";
    case PairKernel::Avx512:
      return "avx512";
  }
  return "unknown";
}

bool ForceCompute::available(PairKernel kernel) {
  switch (kernel) {
    case PairKernel::Scalar:
      return true;
#if SHEARFLOW_X86_KERNELS
    case PairKernel::Avx2:
      return __builtin_cpu_supports("avx2");
    case PairKernel::Avx512:
      return __builtin_cpu_supports("avx512f");
#else
    case PairKernel::Avx2:
    case PairKernel::Avx512:
      return false;
#endif
  }
  return false;
}

PairKernel ForceCompute::best_kernel() {
  static const PairKernel best = available(PairKernel::Avx512) ? PairKernel::Avx512
                                 : available(PairKernel::Avx2) ? PairKernel::Avx2
                                                               : PairKernel::Scalar;
  return best;
}

ForceCompute::ForceCompute(double b_n, PairKernel kernel, double b_t)
    : law_{b_n}, tangential_{b_t}, kernel_(kernel) {
  if (!available(kernel)) {
    throw std::invalid_argument(std::string("force kernel '") + to_string(kernel) +
                                "' is not available on this CPU or build");
  }
}

PairObservables ForceCompute::loop(ParticleSystem& system, const NeighborList& list,
                                   bool observe) const {
  PairObservables observed;
  PairObservables* sums = observe ? &observed : nullptr;
  PairArrays arrays{system.fx.data(),
                    system.fy.data(),
                    system.x.data(),
                    system.y.data(),
                    system.vx.data(),
                    system.vy.data(),
                    list.first.data(),
                    list.second.data(),
                    list.shift_x.data(),
                    list.shift_y.data(),
                    list.sigma.data(),
                    list.stiffness.data(),
                    list.bulk_ends.data(),
                    nullptr,
                    nullptr,
                    list.first_xy.data(),
                    list.second_xy.data(),
                    nullptr};
  // The inside pairs, then the wrapped ones, each in list order: the order of the sums.
  const std::size_t ranges[2][2] = {{0, list.wrapped_begin},
                                    {list.wrapped_begin, list.pair_count()}};
  const std::size_t n = system.size();
#if SHEARFLOW_X86_KERNELS
  if (kernel_ != PairKernel::Scalar) {
    xy_.resize(2 * n);
    vxy_.resize(2 * n);
    signed_forces_.resize(4 * list.pair_count());
    const bool avx512 = kernel_ == PairKernel::Avx512;
    (avx512 ? interleave_avx512 : interleave_avx2)(system.x.data(), system.y.data(), n, xy_.data());
    (avx512 ? interleave_avx512 : interleave_avx2)(system.vx.data(), system.vy.data(), n,
                                                   vxy_.data());
    arrays.xy = xy_.data();
    arrays.vxy = vxy_.data();
    arrays.signed_forces = signed_forces_.data();
    for (int shifted = 0; shifted < 2; ++shifted) {
      if (avx512) {
        pair_loop_avx512(arrays, law_, ranges[shifted][0], ranges[shifted][1], shifted, sums);
      } else {
        pair_loop_avx2(arrays, law_, ranges[shifted][0], ranges[shifted][1], shifted, sums);
      }
    }
    const PairIncidence& incidence = list.incidence;
    const IncidenceArrays sums_of{incidence.group_pairs.data(), incidence.group_begin.data(),
                                  incidence.group_pairs.size(), incidence.members.data(),
                                  incidence.slots.data()};
    (avx512 ? sum_signed_forces_avx512 : sum_signed_forces_avx2)(
        sums_of, signed_forces_.data(), system.fx.data(), system.fy.data());
    return observed;
  }
#endif
  std::fill(system.fx.begin(), system.fx.end(), 0.0);
  std::fill(system.fy.begin(), system.fy.end(), 0.0);
  for (int shifted = 0; shifted < 2; ++shifted) {
    scalar_pair_loop(arrays, law_, ranges[shifted][0], ranges[shifted][1], shifted, sums);
  }
  return observed;
}

void ForceCompute::compute(ParticleSystem& system, const NeighborList& list) const {
  loop(system, list, false);
  if (tangential_.b_t > 0.0) tangential_pass(system, list);
}

PairObservables ForceCompute::compute_observed(ParticleSystem& system,
                                               const NeighborList& list) const {
  PairObservables observed = loop(system, list, true);
  if (tangential_.b_t > 0.0) observed.virial_xy_damping += tangential_pass(system, list);
  return observed;
}

double ForceCompute::tangential_pass(ParticleSystem& system, const NeighborList& list) const {
  std::fill(system.torque.begin(), system.torque.end(), 0.0);
  double virial_xy = 0.0;
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    const int i = list.first[p];
    const int j = list.second[p];
    ContactGeometry contact;
    contact.dx = system.x[i] - system.x[j] + list.shift_x[p];
    contact.dy = system.y[i] - system.y[j] + list.shift_y[p];
    contact.s = list.sigma[p];
    const double r2 = contact.dx * contact.dx + contact.dy * contact.dy;
    if (r2 >= contact.s * contact.s) continue;
    contact.r = std::sqrt(r2);
    contact.nx = contact.dx / contact.r;
    contact.ny = contact.dy / contact.r;
    const double radius_i = 0.5 * system.diameter[i];
    const double radius_j = 0.5 * system.diameter[j];
    const TangentialDampedContact::PairTangential t =
        tangential_.pair(contact, system.vx[i] - system.vx[j], system.vy[i] - system.vy[j],
                         radius_i, system.omega[i], radius_j, system.omega[j]);
    system.fx[i] += t.fx;
    system.fy[i] += t.fy;
    system.fx[j] -= t.fx;
    system.fy[j] -= t.fy;
    system.torque[i] += t.torque_i;  // x + (-y) rounds as x - y
    system.torque[j] += t.torque_j;
    virial_xy += contact.dx * t.fy;
  }
  return virial_xy;
}

double ForceCompute::potential_energy(const ParticleSystem& system,
                                      const NeighborList& list) const {
  double energy = 0.0;
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    const int i = list.first[p];
    const int j = list.second[p];
    const double dx = system.x[i] - system.x[j] + list.shift_x[p];
    const double dy = system.y[i] - system.y[j] + list.shift_y[p];
    const double s = 0.5 * (system.diameter[i] + system.diameter[j]);
    const double r = std::sqrt(dx * dx + dy * dy);
    if (r < s) energy += HarmonicDampedContact::energy(r, s);
  }
  return energy;
}

}  // namespace shearflow
