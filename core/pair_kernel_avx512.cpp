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

  Vec8(__m512d value) : v(value) {}
  explicit Vec8(double value) : v(_mm512_set1_pd(value)) {}
  // base[index[k]] in lane k, by scalar loads (faster than vgatherdpd on AMD's cores).
  static Vec8 gather(const double* base, const std::int32_t* index) {
    return _mm512_set_pd(base[index[7]], base[index[6]], base[index[5]], base[index[4]],
                         base[index[3]], base[index[2]], base[index[1]], base[index[0]]);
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

std::size_t pair_loop_avx512(const PairArrays& arrays, const HarmonicDampedContact& law,
                             std::size_t begin, std::size_t end, bool shifted,
                             PairObservables* observed) {
  return simd_pair_loop<Vec8>(arrays, law, begin, end, shifted, observed);
}

}  // namespace shearflow
