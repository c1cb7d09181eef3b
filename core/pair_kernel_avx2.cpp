// The pair loop four pairs at a time with AVX2 (this file is compiled with -mavx2,
// without FMA contraction; ForceCompute calls it only where the CPU has AVX2).
#include <immintrin.h>

#include "pair_kernel.hpp"

namespace shearflow {
namespace {

// Four doubles, with the operators HarmonicDampedContact::force uses.
struct Vec4 {
  static constexpr int kWidth = 4;
  using Mask = __m256d;  // all ones in a selected lane
  __m256d v;

  Vec4() = default;
  Vec4(__m256d value) : v(value) {}
  explicit Vec4(double value) : v(_mm256_set1_pd(value)) {}
  // The x and y at offset[0..3] of an interleaved (x, y) array.
  static void load_pairs(const double* xy, const std::uint32_t* offset, Vec4& x, Vec4& y) {
    const __m256d first = _mm256_set_m128d(_mm_loadu_pd(xy + offset[1]),
                                           _mm_loadu_pd(xy + offset[0]));  // x0 y0 x1 y1
    const __m256d second = _mm256_set_m128d(_mm_loadu_pd(xy + offset[3]),
                                            _mm_loadu_pd(xy + offset[2]));  // x2 y2 x3 y3
    // unpacklo: x0 x2 x1 x3; the permutation puts the lanes in order.
    x = _mm256_permute4x64_pd(_mm256_unpacklo_pd(first, second), 0xD8);
    y = _mm256_permute4x64_pd(_mm256_unpackhi_pd(first, second), 0xD8);
  }
  // x0 y0 x1 y1 x2 y2 x3 y3 into out[0..7].
  static void interleave(Vec4 x, Vec4 y, double* out) {
    const __m256d low = _mm256_unpacklo_pd(x.v, y.v);   // x0 y0 x2 y2
    const __m256d high = _mm256_unpackhi_pd(x.v, y.v);  // x1 y1 x3 y3
    _mm256_storeu_pd(out, _mm256_permute2f128_pd(low, high, 0x20));
    _mm256_storeu_pd(out + 4, _mm256_permute2f128_pd(low, high, 0x31));
  }
  // Lane k's (fx, fy, -fx, -fy) into out[4k .. 4k + 3], k = 0 .. 3.
  static void store_signed(Vec4 fx, Vec4 fy, double* out) {
    const __m256d low = _mm256_unpacklo_pd(fx.v, fy.v);   // fx0 fy0 fx2 fy2
    const __m256d high = _mm256_unpackhi_pd(fx.v, fy.v);  // fx1 fy1 fx3 fy3
    const __m256d sign = _mm256_set1_pd(-0.0);
    const __m256d low_negated = _mm256_xor_pd(low, sign);
    const __m256d high_negated = _mm256_xor_pd(high, sign);
    _mm256_storeu_pd(out, _mm256_permute2f128_pd(low, low_negated, 0x20));
    _mm256_storeu_pd(out + 4, _mm256_permute2f128_pd(high, high_negated, 0x20));
    _mm256_storeu_pd(out + 8, _mm256_permute2f128_pd(low, low_negated, 0x31));
    _mm256_storeu_pd(out + 12, _mm256_permute2f128_pd(high, high_negated, 0x31));
  }
  // (x, y) pairs for the sums of signed forces: +0.0, sum + pair, and the two halves.
  using Pair = __m128d;
  static Pair pair_zero() { return _mm_setzero_pd(); }
  static Pair pair_add(Pair sum, const double* pair) { return _mm_add_pd(sum, _mm_loadu_pd(pair)); }
  static void pair_store(Pair sum, double* x, double* y) {
    _mm_storel_pd(x, sum);
    _mm_storeh_pd(y, sum);
  }
  static Vec4 load(const double* p) { return _mm256_loadu_pd(p); }
  void store(double* p) const { _mm256_store_pd(p, v); }
  static Mask less(Vec4 a, Vec4 b) { return _mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ); }
  static unsigned bits(Mask mask) { return static_cast<unsigned>(_mm256_movemask_pd(mask)); }
  // a in the selected lanes, +0.0 in the others.
  static Vec4 zero_unless(Mask mask, Vec4 a) { return _mm256_and_pd(mask, a.v); }
};

Vec4 operator+(Vec4 a, Vec4 b) {
  return _mm256_add_pd(a.v, b.v);
}
Vec4 operator-(Vec4 a, Vec4 b) {
  return _mm256_sub_pd(a.v, b.v);
}
Vec4 operator*(Vec4 a, Vec4 b) {
  return _mm256_mul_pd(a.v, b.v);
}
Vec4 operator/(Vec4 a, Vec4 b) {
  return _mm256_div_pd(a.v, b.v);
}
Vec4 sqrt(Vec4 a) {
  return _mm256_sqrt_pd(a.v);
}

}  // namespace

void pair_loop_avx2(const PairArrays& arrays, const HarmonicDampedContact& law, std::size_t begin,
                    std::size_t end, bool shifted, PairObservables* observed) {
  simd_pair_loop<Vec4>(arrays, law, begin, end, shifted, observed);
}

void interleave_avx2(const double* x, const double* y, std::size_t n, double* xy) {
  simd_interleave<Vec4>(x, y, n, xy);
}

void sum_signed_forces_avx2(const IncidenceArrays& incidence, const double* signed_forces,
                            double* fx, double* fy) {
  simd_sum_signed_forces<Vec4>(incidence, signed_forces, fx, fy);
}

}  // namespace shearflow
