// The pair loop eight pairs at a time with AVX-512 (this file is compiled with
// -mavx512f, without FMA contraction; ForceCompute calls it only where the CPU has
// AVX-512F).
#include <immintrin.h>

#include "pair_kernel.hpp"

namespace shearflow {
namespace {

// Eight doubles, with the operators HarmonicDampedContact::force uses.
struct Vec8 {
  static constexpr int kWidth = 8;
  using Mask = __mmask8;
  __m512d v;

  Vec8() = default;
  Vec8(__m512d value) : v(value) {}
  explicit Vec8(double value) : v(_mm512_set1_pd(value)) {}
  // The x and y at offset[0..7] of an interleaved (x, y) array.
  static void load_pairs(const double* xy, const std::uint32_t* offset, Vec8& x, Vec8& y) {
    auto four = [&](int k) {
      const __m256d low =
          _mm256_set_m128d(_mm_loadu_pd(xy + offset[k + 1]), _mm_loadu_pd(xy + offset[k]));
      const __m256d high =
          _mm256_set_m128d(_mm_loadu_pd(xy + offset[k + 3]), _mm_loadu_pd(xy + offset[k + 2]));
      return _mm512_insertf64x4(_mm512_castpd256_pd512(low), high, 1);
    };
    const __m512d first = four(0), second = four(4);  // x0 y0 x1 y1 ... x3 y3, x4 ...
    x = _mm512_permutex2var_pd(first, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), second);
    y = _mm512_permutex2var_pd(first, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), second);
  }
  // x0 y0 x1 y1 ... x7 y7 into out[0..15].
  static void interleave(Vec8 x, Vec8 y, double* out) {
    _mm512_storeu_pd(out,
                     _mm512_permutex2var_pd(x.v, _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11), y.v));
    _mm512_storeu_pd(
        out + 8, _mm512_permutex2var_pd(x.v, _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15), y.v));
  }
  // Lane k's (fx, fy, -fx, -fy) into out[4k .. 4k + 3], k = 0 .. 7.
  static void store_signed(Vec8 fx, Vec8 fy, double* out) {
    const __m512d low = _mm512_permutex2var_pd(fx.v, _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11),
                                               fy.v);  // fx0 fy0 ... fx3 fy3
    const __m512d high = _mm512_permutex2var_pd(fx.v, _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15),
                                                fy.v);  // fx4 fy4 ... fx7 fy7
    const __m512i sign = _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ULL));
    const __m512d low_negated =
        _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(low), sign));
    const __m512d high_negated =
        _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(high), sign));
    const __m512i first_two = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
    const __m512i last_two = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
    _mm512_storeu_pd(out, _mm512_permutex2var_pd(low, first_two, low_negated));
    _mm512_storeu_pd(out + 8, _mm512_permutex2var_pd(low, last_two, low_negated));
    _mm512_storeu_pd(out + 16, _mm512_permutex2var_pd(high, first_two, high_negated));
    _mm512_storeu_pd(out + 24, _mm512_permutex2var_pd(high, last_two, high_negated));
  }
  // (x, y) pairs for the sums of signed forces: +0.0, sum + pair, and the two halves.
  using Pair = __m128d;
  static Pair pair_zero() { return _mm_setzero_pd(); }
  static Pair pair_add(Pair sum, const double* pair) { return _mm_add_pd(sum, _mm_loadu_pd(pair)); }
  static void pair_store(Pair sum, double* x, double* y) {
    _mm_storel_pd(x, sum);
    _mm_storeh_pd(y, sum);
  }
  static Vec8 load(const double* p) { return _mm512_loadu_pd(p); }
  void store(double* p) const { _mm512_store_pd(p, v); }
  static Mask less(Vec8 a, Vec8 b) { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ); }
  static unsigned bits(Mask mask) { return mask; }
  // a in the selected lanes, +0.0 in the others.
  static Vec8 zero_unless(Mask mask, Vec8 a) { return _mm512_maskz_mov_pd(mask, a.v); }
};

Vec8 operator+(Vec8 a, Vec8 b) {
  return _mm512_add_pd(a.v, b.v);
}
Vec8 operator-(Vec8 a, Vec8 b) {
  return _mm512_sub_pd(a.v, b.v);
}
Vec8 operator*(Vec8 a, Vec8 b) {
  return _mm512_mul_pd(a.v, b.v);
}
Vec8 operator/(Vec8 a, Vec8 b) {
  return _mm512_div_pd(a.v, b.v);
}
Vec8 sqrt(Vec8 a) {
  return _mm512_sqrt_pd(a.v);
}

}  // namespace

void pair_loop_avx512(const PairArrays& arrays, const HarmonicDampedContact& law, std::size_t begin,
                      std::size_t end, bool shifted, PairObservables* observed) {
  simd_pair_loop<Vec8>(arrays, law, begin, end, shifted, observed);
}

void interleave_avx512(const double* x, const double* y, std::size_t n, double* xy) {
  simd_interleave<Vec8>(x, y, n, xy);
}

void sum_signed_forces_avx512(const IncidenceArrays& incidence, const double* signed_forces,
                              double* fx, double* fy) {
  simd_sum_signed_forces<Vec8>(incidence, signed_forces, fx, fy);
}

}  // namespace shearflow
