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

  Vec4(__m256d value) : v(value) {}
  explicit Vec4(double value) : v(_mm256_set1_pd(value)) {}
  // base[index[k]] in lane k, by scalar loads (faster than vgatherdpd on AMD's cores).
  static Vec4 gather(const double* base, const std::int32_t* index) {
    return _mm256_set_pd(base[index[3]], base[index[2]], base[index[1]], base[index[0]]);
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

std::size_t pair_loop_avx2(const PairArrays& arrays, const HarmonicDampedContact& law,
                           std::size_t begin, std::size_t end, bool shifted,
                           PairObservables* observed) {
  return simd_pair_loop<Vec4>(arrays, law, begin, end, shifted, observed);
}

}  // namespace shearflow
