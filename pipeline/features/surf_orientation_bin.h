// The orientation bin of one weighted Haar response in SURF's orientation assignment (Bay et
// al., CVIU 2008, §4.1; surf_descriptor.cc): the 72 bins of 5 degrees over atan2(dy, dx) + pi.
//
//   int bin = OrientationBin(dx, dy);   // == ExactOrientationBin(dx, dy), not both zero
//   OrientationBins(dx, dy, n, bins);   // the same for n responses, four at a time where the
//                                       // CPU has AVX2 (two with SSE2)
//
// ExactOrientationBin is the definition (float atan2, as the code always computed it).
// OrientationBin gives the same bin from a polynomial arctangent (Abramowitz & Stegun 4.4.49,
// |error| <= 2e-8 rad on [0, 1]) wherever the angle is farther than kOrientationBinMargin (1e-4 bins,
// 8.7e-6 rad: > 30 float ulps of pi, so also beyond atan2f's own error) from a bin boundary,
// and falls back to the definition near one (2 in 10,000 responses of uniform direction; every
// response on an axis): the bins, so the angles and descriptors, are the definition's bit for
// bit. atan2f was a quarter of the corner SURF benchmark's time (12.9 -> 10.2 ms without it).
#pragma once

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define VISMAP_AVX2_DISPATCH 1  // AVX2 paths picked at run time (OrientationBinsAvx2, surf_descriptor.cc)
#endif
// A function compiled for AVX2 and for any x86-64, the copy picked when the program loads
// (target_clones). Left out under ThreadSanitizer (VISMAP_NO_TARGET_CLONES, `make tsan`): the
// clones' resolver runs instrumented before the sanitizer's runtime is up, and crashes.
#if defined(VISMAP_AVX2_DISPATCH) && !defined(VISMAP_NO_TARGET_CLONES)
#define VISMAP_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define VISMAP_AVX2_CLONES
#endif

namespace vismap::features {

#if defined(VISMAP_AVX2_DISPATCH)
// Whether this CPU runs the AVX2 paths (asked once).
inline bool CpuHasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}
#endif

constexpr int kOrientationBins = 72;
// The polynomial's bin is taken only farther than this (in bins) from a boundary.
constexpr double kOrientationBinMargin = 1e-4;

inline int ExactOrientationBin(float dx, float dy) {
  constexpr double kPi = 3.14159265358979323846;
  const double angle = std::atan2(dy, dx) + kPi;  // [0, 2 pi]
  const int bin = static_cast<int>(angle * kOrientationBins / (2 * kPi));
  return bin >= kOrientationBins ? bin - kOrientationBins : bin;
}

// arctan(x) for x in [0, 1] (Abramowitz & Stegun 4.4.49).
// Its coefficients, highest power of x^2 first (a - c and a + (-c) are the same double).
constexpr double kAtanUnitCoefficients[] = {0.0028662257,  -0.0161657367, 0.0429096138,
                                            -0.0752896400, 0.1065626393,  -0.1420889944,
                                            0.1999355085,  -0.3333314528, 1.0};
inline double AtanUnit(double x) {
  const double x2 = x * x;
  double p = kAtanUnitCoefficients[0];
  for (int k = 1; k < 9; ++k) p = p * x2 + kAtanUnitCoefficients[k];  // Horner
  return x * p;
}

inline int OrientationBin(float dx, float dy) {
  constexpr double kPi = 3.14159265358979323846;
  const double ax = std::abs(static_cast<double>(dx)), ay = std::abs(static_cast<double>(dy));
  // Octant reduction: atan2 of the first octant's ratio, then reflected into place.
  double angle = ay > ax ? 0.5 * kPi - AtanUnit(ax / ay) : AtanUnit(ay / ax);
  if (dx < 0.f) angle = kPi - angle;
  if (dy < 0.f) angle = -angle;
  const double t = (angle + kPi) * (kOrientationBins / (2 * kPi));
  const double floor_t = std::floor(t);
  const double frac = t - floor_t;
  // Away from every boundary (0 and 72 included, and the signed zeros on them) t's floor is
  // the definition's bin; near one only the definition decides.
  if (frac > kOrientationBinMargin && frac < 1.0 - kOrientationBinMargin) return static_cast<int>(floor_t);
  return ExactOrientationBin(dx, dy);
}

// The batched forms' last step: the responses they left at -1 (within the margin of a boundary)
// get the definition's bin.
inline void BinsNearBoundariesByDefinition(const float* dx, const float* dy, int n, int* bins) {
  for (int i = 0; i < n; ++i)
    if (bins[i] < 0) bins[i] = ExactOrientationBin(dx[i], dy[i]);
}

// OrientationBin of n responses at once, none with both components zero: bins[i] ==
// OrientationBin(dx[i], dy[i]), by the same double operations in the same order, two responses
// per SSE2 instruction with selects for the octant's reflections. One response at a time, the
// octant's coin-toss branches and the polynomial's latency were half of describing a corner.
// Responses within the margin of a boundary are left to the definition afterwards.
// (Without SSE2: OrientationBin one at a time.)
inline void OrientationBinsSse2(const float* dx, const float* dy, int n, int* bins) {
#if defined(__SSE2__)
  constexpr double kPi = 3.14159265358979323846;
  const __m128d sign = _mm_set1_pd(-0.0), zero = _mm_setzero_pd();
  const auto select = [](__m128d mask, __m128d if_set, __m128d if_clear) {
    return _mm_or_pd(_mm_and_pd(mask, if_set), _mm_andnot_pd(mask, if_clear));
  };
  // Two floats as doubles; an odd last response is paired with (1, 0), whose bin is dropped.
  const auto load2 = [](const float* p, int count, float pad) {
    const __m128 two = count == 2 ? _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(p)))
                                  : _mm_setr_ps(p[0], pad, 0.f, 0.f);
    return _mm_cvtps_pd(two);
  };
  for (int i = 0; i < n; i += 2) {
    const int count = n - i < 2 ? 1 : 2;
    const __m128d x = load2(dx + i, count, 1.f), y = load2(dy + i, count, 0.f);
    const __m128d ax = _mm_andnot_pd(sign, x), ay = _mm_andnot_pd(sign, y);
    const __m128d steep = _mm_cmpgt_pd(ay, ax);
    const __m128d r = _mm_div_pd(select(steep, ax, ay), select(steep, ay, ax));
    // AtanUnit, operation for operation.
    const __m128d r2 = _mm_mul_pd(r, r);
    __m128d p = _mm_set1_pd(kAtanUnitCoefficients[0]);
    for (int k = 1; k < 9; ++k) p = _mm_add_pd(_mm_mul_pd(p, r2), _mm_set1_pd(kAtanUnitCoefficients[k]));
    const __m128d octant = _mm_mul_pd(r, p);
    __m128d angle = select(steep, _mm_sub_pd(_mm_set1_pd(0.5 * kPi), octant), octant);
    angle = select(_mm_cmplt_pd(x, zero), _mm_sub_pd(_mm_set1_pd(kPi), angle), angle);
    angle = select(_mm_cmplt_pd(y, zero), _mm_xor_pd(angle, sign), angle);
    const __m128d t =
        _mm_mul_pd(_mm_add_pd(angle, _mm_set1_pd(kPi)), _mm_set1_pd(kOrientationBins / (2 * kPi)));
    const __m128i floor_t = _mm_cvttpd_epi32(t);  // t in [0, 72]: truncation is the floor
    const __m128d frac = _mm_sub_pd(t, _mm_cvtepi32_pd(floor_t));
    const __m128d clear = _mm_and_pd(_mm_cmpgt_pd(frac, _mm_set1_pd(kOrientationBinMargin)),
                                     _mm_cmplt_pd(frac, _mm_set1_pd(1.0 - kOrientationBinMargin)));
    const __m128i clear32 = _mm_shuffle_epi32(_mm_castpd_si128(clear), _MM_SHUFFLE(2, 0, 2, 0));
    const __m128i out =
        _mm_or_si128(_mm_and_si128(clear32, floor_t), _mm_andnot_si128(clear32, _mm_set1_epi32(-1)));
    bins[i] = _mm_cvtsi128_si32(out);
    if (count == 2) bins[i + 1] = _mm_cvtsi128_si32(_mm_shuffle_epi32(out, _MM_SHUFFLE(1, 1, 1, 1)));
  }
  BinsNearBoundariesByDefinition(dx, dy, n, bins);
#else
  for (int i = 0; i < n; ++i) bins[i] = OrientationBin(dx[i], dy[i]);
#endif
}

#if defined(VISMAP_AVX2_DISPATCH)
// OrientationBinsSse2 four responses per instruction: the same double operations in the same
// order, lane for lane, so the same bins. AVX2 without FMA: no multiply and add is contracted
// into one rounding. (Helpers are functions, not lambdas: a lambda would not take the target.)
__attribute__((target("avx2"))) inline __m256d SelectAvx2(__m256d mask, __m256d if_set, __m256d if_clear) {
  return _mm256_blendv_pd(if_clear, if_set, mask);
}
__attribute__((target("avx2"))) inline void OrientationBinsAvx2(const float* dx, const float* dy, int n,
                                                                int* bins) {
  constexpr double kPi = 3.14159265358979323846;
  const __m256d sign = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
  for (int i = 0; i < n; i += 4) {
    const int count = n - i < 4 ? n - i : 4;
    // Four floats as doubles; in a last short group the lanes past the end hold (1, 0), whose
    // bins are dropped (a copy only there: four stores and a wide load would stall forwarding).
    __m128 x4, y4;
    if (count == 4) {
      x4 = _mm_loadu_ps(dx + i);
      y4 = _mm_loadu_ps(dy + i);
    } else {
      alignas(16) float px[4] = {1.f, 1.f, 1.f, 1.f}, py[4] = {0.f, 0.f, 0.f, 0.f};
      for (int k = 0; k < count; ++k) {
        px[k] = dx[i + k];
        py[k] = dy[i + k];
      }
      x4 = _mm_load_ps(px);
      y4 = _mm_load_ps(py);
    }
    const __m256d x = _mm256_cvtps_pd(x4), y = _mm256_cvtps_pd(y4);
    const __m256d ax = _mm256_andnot_pd(sign, x), ay = _mm256_andnot_pd(sign, y);
    const __m256d steep = _mm256_cmp_pd(ay, ax, _CMP_GT_OQ);
    const __m256d r = _mm256_div_pd(SelectAvx2(steep, ax, ay), SelectAvx2(steep, ay, ax));
    const __m256d r2 = _mm256_mul_pd(r, r);
    __m256d p = _mm256_set1_pd(kAtanUnitCoefficients[0]);
    for (int k = 1; k < 9; ++k)
      p = _mm256_add_pd(_mm256_mul_pd(p, r2), _mm256_set1_pd(kAtanUnitCoefficients[k]));
    const __m256d octant = _mm256_mul_pd(r, p);
    __m256d angle = SelectAvx2(steep, _mm256_sub_pd(_mm256_set1_pd(0.5 * kPi), octant), octant);
    angle = SelectAvx2(_mm256_cmp_pd(x, zero, _CMP_LT_OQ), _mm256_sub_pd(_mm256_set1_pd(kPi), angle), angle);
    angle = SelectAvx2(_mm256_cmp_pd(y, zero, _CMP_LT_OQ), _mm256_xor_pd(angle, sign), angle);
    const __m256d t = _mm256_mul_pd(_mm256_add_pd(angle, _mm256_set1_pd(kPi)),
                                    _mm256_set1_pd(kOrientationBins / (2 * kPi)));
    const __m128i floor_t = _mm256_cvttpd_epi32(t);  // t in [0, 72]: truncation is the floor
    const __m256d frac = _mm256_sub_pd(t, _mm256_cvtepi32_pd(floor_t));
    const int clear = _mm256_movemask_pd(
        _mm256_and_pd(_mm256_cmp_pd(frac, _mm256_set1_pd(kOrientationBinMargin), _CMP_GT_OQ),
                      _mm256_cmp_pd(frac, _mm256_set1_pd(1.0 - kOrientationBinMargin), _CMP_LT_OQ)));
    alignas(16) int floors[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(floors), floor_t);
    for (int k = 0; k < count; ++k) bins[i + k] = (clear >> k) & 1 ? floors[k] : -1;
  }
  BinsNearBoundariesByDefinition(dx, dy, n, bins);
}
#endif

// OrientationBinsAvx2 where the CPU has AVX2, OrientationBinsSse2 otherwise: the same bins.
inline void OrientationBins(const float* dx, const float* dy, int n, int* bins) {
#if defined(VISMAP_AVX2_DISPATCH)
  if (CpuHasAvx2()) {
    OrientationBinsAvx2(dx, dy, n, bins);
    return;
  }
#endif
  OrientationBinsSse2(dx, dy, n, bins);
}

}  // namespace vismap::features
