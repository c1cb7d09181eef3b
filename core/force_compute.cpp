#include "force_compute.hpp"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SHEARFLOW_AVX_PAIR_LOOP 1
#include <immintrin.h>
#else
#define SHEARFLOW_AVX_PAIR_LOOP 0
#endif

namespace shearflow {

namespace {

// The pair loop over pairs [begin, end). kShifted: the pairs cross a periodic edge
// and carry an image shift. kObserve: also sum what the observables need.
template <bool kObserve, bool kShifted>
void pair_loop(ParticleSystem& system, const NeighborList& list, const HarmonicDampedContact& law,
               std::size_t begin, std::size_t end, PairObservables& observed) {
  double* __restrict fx = system.fx.data();
  double* __restrict fy = system.fy.data();
  const double* __restrict x = system.x.data();
  const double* __restrict y = system.y.data();
  const double* __restrict vx = system.vx.data();
  const double* __restrict vy = system.vy.data();
  const std::int32_t* __restrict first = list.first.data();
  const std::int32_t* __restrict second = list.second.data();
  const double* __restrict shift_x = list.shift_x.data();
  const double* __restrict shift_y = list.shift_y.data();
  const double* __restrict sigma = list.sigma.data();
  const double* __restrict stiffness = list.stiffness.data();

  for (std::size_t p = begin; p < end; ++p) {
    const int i = first[p];
    const int j = second[p];
    double dx = x[i] - x[j];
    double dy = y[i] - y[j];
    if constexpr (kShifted) {
      dx += shift_x[p];
      dy += shift_y[p];
    }
    const double s = sigma[p];
    const double r2 = dx * dx + dy * dy;
    if (r2 >= s * s) continue;
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r;
    const double ny = dy * inv_r;
    const double spring = HarmonicDampedContact::spring_force(r, s, stiffness[p]);
    const double damping = law.damping_force((vx[i] - vx[j]) * nx + (vy[i] - vy[j]) * ny);
    const double magnitude = spring + damping;
    const double fpx = magnitude * nx;
    const double fpy = magnitude * ny;
    fx[i] += fpx;
    fy[i] += fpy;
    fx[j] -= fpx;
    fy[j] -= fpy;
    if constexpr (kObserve) {
      // Eq. (4): r_ij,x F_ij,y, split into the spring and damping parts of F_ij.
      observed.virial_xy_conservative += dx * spring * ny;
      observed.virial_xy_damping += dx * damping * ny;
      observed.potential_energy += HarmonicDampedContact::energy(r, s);
      observed.bulk_contacts +=
          (system.role[i] == ParticleRole::Bulk) + (system.role[j] == ParticleRole::Bulk);
    }
  }
}

#if SHEARFLOW_AVX_PAIR_LOOP
// Forces only, four pairs at a time with AVX; returns where it stopped (the last
// pairs, fewer than four, are left to the scalar loop). The separations and relative
// velocities of four listed pairs are gathered, the contact law is evaluated on all
// four (the same operations in the same order as pair_loop; sqrt and division are
// correctly rounded in any width and the target enables no FMA, so every value is
// pair_loop's), and the forces of the overlapping ones are added to the particles in
// list order, so every sum is pair_loop's too: results are bit-identical with or
// without AVX. The sqrt and division, which bound the scalar loop, run four-wide.
template <bool kShifted>
__attribute__((target("avx"))) std::size_t pair_loop_avx(ParticleSystem& system,
                                                         const NeighborList& list,
                                                         const HarmonicDampedContact& law,
                                                         std::size_t begin, std::size_t end) {
  double* __restrict fx = system.fx.data();
  double* __restrict fy = system.fy.data();
  const double* __restrict x = system.x.data();
  const double* __restrict y = system.y.data();
  const double* __restrict vx = system.vx.data();
  const double* __restrict vy = system.vy.data();
  const std::int32_t* __restrict first = list.first.data();
  const std::int32_t* __restrict second = list.second.data();
  const double* __restrict shift_x = list.shift_x.data();
  const double* __restrict shift_y = list.shift_y.data();
  const double* __restrict sigma = list.sigma.data();
  const double* __restrict stiffness = list.stiffness.data();
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d minus_b = _mm256_set1_pd(-law.b_n);
  alignas(32) double dx[4], dy[4], dvx[4], dvy[4], fpx[4], fpy[4];
  std::size_t p = begin;
  for (; p + 4 <= end; p += 4) {
    for (int lane = 0; lane < 4; ++lane) {
      const int i = first[p + lane];
      const int j = second[p + lane];
      dx[lane] = x[i] - x[j];
      dy[lane] = y[i] - y[j];
      if constexpr (kShifted) {
        dx[lane] += shift_x[p + lane];
        dy[lane] += shift_y[p + lane];
      }
      dvx[lane] = vx[i] - vx[j];
      dvy[lane] = vy[i] - vy[j];
    }
    const __m256d vdx = _mm256_load_pd(dx);
    const __m256d vdy = _mm256_load_pd(dy);
    const __m256d s = _mm256_loadu_pd(sigma + p);
    const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(vdx, vdx), _mm256_mul_pd(vdy, vdy));
    const int overlapping = _mm256_movemask_pd(_mm256_cmp_pd(r2, _mm256_mul_pd(s, s), _CMP_LT_OQ));
    if (!overlapping) continue;
    const __m256d r = _mm256_sqrt_pd(r2);
    const __m256d inv_r = _mm256_div_pd(one, r);
    const __m256d nx = _mm256_mul_pd(vdx, inv_r);
    const __m256d ny = _mm256_mul_pd(vdy, inv_r);
    const __m256d spring = _mm256_mul_pd(_mm256_sub_pd(s, r), _mm256_loadu_pd(stiffness + p));
    const __m256d normal_velocity = _mm256_add_pd(_mm256_mul_pd(_mm256_load_pd(dvx), nx),
                                                  _mm256_mul_pd(_mm256_load_pd(dvy), ny));
    const __m256d magnitude = _mm256_add_pd(spring, _mm256_mul_pd(minus_b, normal_velocity));
    _mm256_store_pd(fpx, _mm256_mul_pd(magnitude, nx));
    _mm256_store_pd(fpy, _mm256_mul_pd(magnitude, ny));
    for (int lane = 0; lane < 4; ++lane) {
      if (!(overlapping & (1 << lane))) continue;
      const int i = first[p + lane];
      const int j = second[p + lane];
      fx[i] += fpx[lane];
      fy[i] += fpy[lane];
      fx[j] -= fpx[lane];
      fy[j] -= fpy[lane];
    }
  }
  return p;
}

// True when this CPU runs pair_loop_avx.
bool avx_available() {
  static const bool available = __builtin_cpu_supports("avx");
  return available;
}
#endif  // SHEARFLOW_AVX_PAIR_LOOP

}  // namespace

template <bool kObserve>
PairObservables ForceCompute::loop(ParticleSystem& system, const NeighborList& list) const {
  PairObservables observed;
  std::fill(system.fx.begin(), system.fx.end(), 0.0);
  std::fill(system.fy.begin(), system.fy.end(), 0.0);
  // The inside pairs, then the wrapped ones, each in list order: the order of the sums.
  std::size_t inside_done = 0;
  std::size_t wrapped_done = list.wrapped_begin;
#if SHEARFLOW_AVX_PAIR_LOOP
  const bool wide = !kObserve && avx_available();
  if (wide) inside_done = pair_loop_avx<false>(system, list, law_, 0, list.wrapped_begin);
#endif
  pair_loop<kObserve, false>(system, list, law_, inside_done, list.wrapped_begin, observed);
#if SHEARFLOW_AVX_PAIR_LOOP
  if (wide) {
    wrapped_done = pair_loop_avx<true>(system, list, law_, list.wrapped_begin, list.pair_count());
  }
#endif
  pair_loop<kObserve, true>(system, list, law_, wrapped_done, list.pair_count(), observed);
  return observed;
}

void ForceCompute::compute(ParticleSystem& system, const NeighborList& list) const {
  loop<false>(system, list);
  if (tangential_.b_t > 0.0) tangential_pass(system, list);
}

PairObservables ForceCompute::compute_observed(ParticleSystem& system,
                                               const NeighborList& list) const {
  PairObservables observed = loop<true>(system, list);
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
    const double v_t = TangentialDampedContact::tangential_velocity(
        contact, system.vx[i] - system.vx[j], system.vy[i] - system.vy[j], radius_i,
        system.omega[i], radius_j, system.omega[j]);
    const double f_t = tangential_.force(v_t);
    const double ftx = -f_t * contact.ny;  // f_t t, t = (-n_y, n_x)
    const double fty = f_t * contact.nx;
    system.fx[i] += ftx;
    system.fy[i] += fty;
    system.fx[j] -= ftx;
    system.fy[j] -= fty;
    system.torque[i] -= TangentialDampedContact::lever_arm(contact, radius_i) * f_t;
    system.torque[j] -= TangentialDampedContact::lever_arm(contact, radius_j) * f_t;
    virial_xy += contact.dx * fty;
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
