// SURF orientation and descriptor (Bay et al., CVIU 2008, §4.1-4.2):
//  - orientation: Haar responses of side 4s at samples of step s within radius 6s, weighted
//    by a Gaussian (sigma = 2s); the sum of responses in a sliding window of pi/3 (moved in
//    steps of 5 degrees, as OpenCV) with the longest vector gives the angle;
//  - descriptor: a 20s square window oriented along that angle, 4x4 sub-regions of 5x5
//    samples, Haar responses of side 2s taken on the integral image at the rotated sample
//    positions and rotated into the keypoint frame, Gaussian weight sigma = 3.3s; each
//    sub-region contributes (sum dx, sum |dx|, sum dy, sum |dy|); unit length.
//    Extended (128-d): the sums of dx, |dx| are split by the sign of dy and vice versa.
#include <array>
#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "pipeline/core/errors.h"
#include "pipeline/features/haar_response_map.h"
#include "pipeline/features/surf.h"
#include "pipeline/features/surf_orientation_bin.h"

// AssignOrientation compiled twice, for AVX2 and for any x86-64, the copy picked when the program
// loads (target_clones): the AVX2 one sums the 72 windows four at a time (and OrientationBins
// picks OrientationBinsAvx2). AVX2 without FMA, nothing reassociated: the same roundings, so the
// same bits (SurfDescriptorReference.*; corner SURF benchmark 4.28 -> 4.0 ms over the bins alone).
// VISMAP_AVX2_CLONES: surf_orientation_bin.h.

namespace vismap::features {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kOrientationRadius = 6;  // in units of s
constexpr int kWindowBins = 12;        // pi/3

struct OrientationSample {
  int dx, dy;  // offset in units of s
  float weight;
};

// The 109 samples inside the radius-6s circle with their Gaussian (sigma = 2s) weights.
const std::vector<OrientationSample>& OrientationSamples() {
  static const std::vector<OrientationSample> samples = [] {
    std::vector<OrientationSample> out;
    for (int j = -kOrientationRadius; j <= kOrientationRadius; ++j)
      for (int i = -kOrientationRadius; i <= kOrientationRadius; ++i)
        if (i * i + j * j < kOrientationRadius * kOrientationRadius)
          out.push_back({i, j, static_cast<float>(std::exp(-(i * i + j * j) / (2.0 * 2.0 * 2.0)))});
    return out;
  }();
  return samples;
}

// Gaussian weights (sigma = 3.3s) of the 20x20 descriptor samples at (k - 9.5) s.
const std::array<float, 400>& DescriptorWeights() {
  static const std::array<float, 400> weights = [] {
    std::array<float, 400> w{};
    for (int v = 0; v < 20; ++v)
      for (int u = 0; u < 20; ++u) {
        const double du = u - 9.5, dv = v - 9.5;
        w[v * 20 + u] = static_cast<float>(std::exp(-(du * du + dv * dv) / (2.0 * 3.3 * 3.3)));
      }
    return w;
  }();
  return weights;
}

int EvenHaarSize(double s, double factor) {
  const int size = 2 * static_cast<int>(std::lround(factor * s / 2.0));
  return size < 2 ? 2 : size;
}

// The even-sized Haar box whose centre line (between pixels x - 1 and x) is nearest to the
// continuous position p; choosing it this way keeps sampling symmetric under image
// rotation and mirroring (rounding p to a pixel would shift mirrored boxes by one pixel).
inline int HaarCentre(double p) { return static_cast<int>(std::floor(p)) + 1; }

// Haar responses without bounds checks; the caller guarantees the box is inside.
inline void HaarUnchecked(const IntegralImage& ii, int x, int y, int size, float* dx, float* dy) {
  const int h = size / 2;
  const uint32_t* base = ii.data();
  const size_t stride = ii.stride();
  const uint32_t* r0 = base + static_cast<size_t>(y - h) * stride;
  const uint32_t* r1 = r0 + static_cast<size_t>(h) * stride;
  const uint32_t* r2 = r1 + static_cast<size_t>(h) * stride;
  const int x0 = x - h, x1 = x, x2 = x + h;
  const float left = static_cast<float>(r2[x1] - r2[x0] - r0[x1] + r0[x0]);
  const float right = static_cast<float>(r2[x2] - r2[x1] - r0[x2] + r0[x1]);
  const float top = static_cast<float>(r1[x2] - r1[x0] - r0[x2] + r0[x0]);
  const float bottom = static_cast<float>(r2[x2] - r2[x0] - r1[x2] + r1[x0]);
  *dx = right - left;
  *dy = bottom - top;
}

// The same responses as HaarUnchecked from one integer sum per axis: while each half box sums
// to < 2^24 (half side h < 181: 2 h^2 pixels of <= 255) both halves and their difference are
// exact in float, so one conversion of the integer difference gives HaarUnchecked's bits.
constexpr int kExactHaarHalf = 181;
// The two integer differences (|value| < 2^24 for h < kExactHaarHalf: exact in float and double).
inline void HaarSmallInt(const IntegralImage& ii, int x, int y, int size, int32_t* dx, int32_t* dy) {
  const int h = size / 2;
  const size_t stride = ii.stride();
  const uint32_t* r0 = ii.data() + static_cast<size_t>(y - h) * stride;
  const uint32_t* r1 = r0 + static_cast<size_t>(h) * stride;
  const uint32_t* r2 = r1 + static_cast<size_t>(h) * stride;
  const int x0 = x - h, x1 = x, x2 = x + h;
  // right - left and bottom - top, in modular arithmetic: exact once cast to a signed value.
  *dx = static_cast<int32_t>((r2[x2] - r0[x2]) - 2u * (r2[x1] - r0[x1]) + (r2[x0] - r0[x0]));
  *dy = static_cast<int32_t>((r2[x2] - r2[x0]) - 2u * (r1[x2] - r1[x0]) + (r0[x2] - r0[x0]));
}
inline void HaarSmall(const IntegralImage& ii, int x, int y, int size, float* dx, float* dy) {
  int32_t gx, gy;
  HaarSmallInt(ii, x, y, size, &gx, &gy);
  *dx = static_cast<float>(gx);
  *dy = static_cast<float>(gy);
}

// HaarSmall where it is exact (`small`: h < kExactHaarHalf), HaarUnchecked otherwise; the box
// must be inside.
inline void HaarInside(const IntegralImage& ii, int x, int y, int size, bool small, float* dx, float* dy) {
  if (small) {
    HaarSmall(ii, x, y, size, dx, dy);
  } else {
    HaarUnchecked(ii, x, y, size, dx, dy);
  }
}

#if defined(VISMAP_AVX2_DISPATCH)
// OrientationSamples() eight at a time: each sample's column and row index (into the keypoint's
// 11 box centres) and weight, padded to whole groups with weight 0.
struct OrientationSampleLanes {
  static constexpr int kGroups = (kSurfOrientationSamples + 7) / 8;
  alignas(32) int column[8 * kGroups], row[8 * kGroups];
  alignas(32) float weight[8 * kGroups];
  // For every 8-bit mask of kept lanes, the lanes in order then the others: a permutation that
  // packs the kept responses to the front.
  alignas(32) int packing[256][8];
};
const OrientationSampleLanes& OrientationLanes() {
  static const OrientationSampleLanes lanes = [] {
    OrientationSampleLanes l{};
    const std::vector<OrientationSample>& samples = OrientationSamples();
    VISMAP_CHECK(samples.size() == kSurfOrientationSamples, "orientation samples: " << samples.size());
    for (int i = 0; i < 8 * OrientationSampleLanes::kGroups; ++i) {
      const bool real = i < static_cast<int>(samples.size());
      l.column[i] = real ? samples[i].dx + kOrientationRadius - 1 : kOrientationRadius - 1;
      l.row[i] = real ? samples[i].dy + kOrientationRadius - 1 : kOrientationRadius - 1;
      l.weight[i] = real ? samples[i].weight : 0.f;
    }
    for (int mask = 0; mask < 256; ++mask) {
      int k = 0;
      for (int lane = 0; lane < 8; ++lane)
        if (mask >> lane & 1) l.packing[mask][k++] = lane;
      for (int lane = 0; lane < 8; ++lane)
        if (!(mask >> lane & 1)) l.packing[mask][k++] = lane;
    }
    return l;
  }();
  return lanes;
}

// AssignOrientation's weighted responses of a keypoint whose boxes all lie inside, read from the
// map eight samples at a time: the integers converted (exact) and multiplied by the float weight,
// the responses that are not both zero packed in the samples' order, as the one-sample loop keeps
// them. `response_x`, `response_y` hold 8 more than the samples. Returns their count.
__attribute__((target("avx2"))) int WeightedOrientationResponsesAvx2(const HaarResponseMap& map,
                                                                     const int* column, const int* row,
                                                                     float* response_x, float* response_y) {
  const OrientationSampleLanes& lanes = OrientationLanes();
  alignas(32) int row_offset[2 * kOrientationRadius - 1];
  for (int k = 0; k < 2 * kOrientationRadius - 1; ++k) row_offset[k] = row[k] * map.stride();
  const int* table = reinterpret_cast<const int*>(map.data());
  const __m256 zero = _mm256_setzero_ps();
  int n = 0;
  for (int g = 0; g < OrientationSampleLanes::kGroups; ++g) {
    alignas(32) int values[8];
    for (int lane = 0; lane < 8; ++lane)
      values[lane] = table[row_offset[lanes.row[8 * g + lane]] + column[lanes.column[8 * g + lane]]];
    const __m256i packed = _mm256_load_si256(reinterpret_cast<const __m256i*>(values));
    const __m256 weight = _mm256_load_ps(lanes.weight + 8 * g);
    const __m256 dx = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(packed, 16), 16)), weight);
    const __m256 dy = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srai_epi32(packed, 16)), weight);
    // The padding's weight is 0: its responses are zero and never kept.
    const int keep = _mm256_movemask_ps(
        _mm256_or_ps(_mm256_cmp_ps(dx, zero, _CMP_NEQ_OQ), _mm256_cmp_ps(dy, zero, _CMP_NEQ_OQ)));
    const __m256i order = _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes.packing[keep]));
    _mm256_storeu_ps(response_x + n, _mm256_permutevar8x32_ps(dx, order));
    _mm256_storeu_ps(response_y + n, _mm256_permutevar8x32_ps(dy, order));
    n += __builtin_popcount(static_cast<unsigned>(keep));
  }
  return n;
}
#endif

VISMAP_AVX2_CLONES float AssignOrientation(const IntegralImage& ii, const SurfKeypoint& kp,
                                           const HaarResponseMaps* maps) {
  const double s = kp.scale;
  const int haar = EvenHaarSize(s, 4.0);
  const HaarResponseMap* map = maps != nullptr ? maps->Find(haar) : nullptr;
  // Samples lie on the integer offsets -5..5 (times s) on each axis: the 11 box centres of
  // each axis once per keypoint, not once per sample.
  std::array<int, 2 * kOrientationRadius - 1> column{}, row{};
  for (int k = 0; k < 2 * kOrientationRadius - 1; ++k) {
    const int offset = k - (kOrientationRadius - 1);
    column[k] = HaarCentre(kp.x + offset * s);
    row[k] = HaarCentre(kp.y + offset * s);
  }
  const int h = haar / 2;
  const bool small = h < kExactHaarHalf;
  const bool inside = column.front() - h >= 0 && row.front() - h >= 0 && column.back() + h <= ii.width() &&
                      row.back() + h <= ii.height();
  // The weighted responses first, then all their bins at once (OrientationBins), then the
  // sums in the samples' order: the bits of adding each response as it comes.
  constexpr int kMaxSamples = (2 * kOrientationRadius + 1) * (2 * kOrientationRadius + 1);
  std::array<float, kMaxSamples + 8> response_x, response_y;  // + 8: the AVX2 form's last store
  int n = 0;
#if defined(VISMAP_AVX2_DISPATCH)
  const bool lanes = map != nullptr && inside && maps->avx2 && CpuHasAvx2();
  if (lanes) n = WeightedOrientationResponsesAvx2(*map, column.data(), row.data(), response_x.data(), response_y.data());
#else
  const bool lanes = false;
#endif
  if (!lanes) {  // one sample at a time: no map, a box outside, or no AVX2
    for (const OrientationSample& sample : OrientationSamples()) {
      const int x = column[sample.dx + kOrientationRadius - 1];
      const int y = row[sample.dy + kOrientationRadius - 1];
      float dx, dy;
      if (map != nullptr && (inside || ii.BoxInside(x - h, y - h, haar, haar))) {
        int32_t gx, gy;
        map->At(x, y, &gx, &gy);  // HaarSmall's integers: the same floats
        dx = static_cast<float>(gx);
        dy = static_cast<float>(gy);
      } else if (inside) {
        HaarInside(ii, x, y, haar, small, &dx, &dy);
      } else if (!HaarResponse(ii, x, y, haar, &dx, &dy)) {
        continue;
      }
      dx *= sample.weight;
      dy *= sample.weight;
      if (dx == 0.f && dy == 0.f) continue;
      response_x[n] = dx;
      response_y[n] = dy;
      ++n;
    }
  }
  std::array<int, kMaxSamples> bins;
  OrientationBins(response_x.data(), response_y.data(), n, bins.data());
  // Bins kWindowBins - 1 beyond the last repeat the first ones: every window reads a run.
  std::array<float, kOrientationBins + kWindowBins - 1> bin_x{}, bin_y{};
  for (int i = 0; i < n; ++i) {
    bin_x[bins[i]] += response_x[i];
    bin_y[bins[i]] += response_y[i];
  }
  for (int k = 0; k < kWindowBins - 1; ++k) {
    bin_x[kOrientationBins + k] = bin_x[k];
    bin_y[kOrientationBins + k] = bin_y[k];
  }
  // Every window's sum in the order of its bins, all windows side by side (vectorizable).
  std::array<double, kOrientationBins> sum_x{}, sum_y{};
  for (int k = 0; k < kWindowBins; ++k)
    for (int start = 0; start < kOrientationBins; ++start) {
      sum_x[start] += bin_x[start + k];
      sum_y[start] += bin_y[start + k];
    }
  double best_norm = -1.0, best_x = 0.0, best_y = 0.0;
  for (int start = 0; start < kOrientationBins; ++start) {
    const double norm = sum_x[start] * sum_x[start] + sum_y[start] * sum_y[start];
    if (norm > best_norm) {
      best_norm = norm;
      best_x = sum_x[start];
      best_y = sum_y[start];
    }
  }
  if (best_norm <= 0.0) return 0.f;
  double degrees = std::atan2(best_y, best_x) * 180.0 / kPi;
  if (degrees < 0.0) degrees += 360.0;
  if (degrees >= 360.0) degrees -= 360.0;
  return static_cast<float>(degrees);
}

// One sample's response rotated into the keypoint frame and added to its sub-region's sums.
template <bool kExtended>
inline void Accumulate(float w, double co, double si, float gx, float gy, float* a) {
  // Along the orientation (rx) and across it (ry).
  const float rx = w * static_cast<float>(co * gx + si * gy);
  const float ry = w * static_cast<float>(-si * gx + co * gy);
  if (!kExtended) {
    a[0] += rx;
    a[1] += std::abs(rx);
    a[2] += ry;
    a[3] += std::abs(ry);
  } else {
    const int ox = ry >= 0.f ? 0 : 2;  // dx sums split by the sign of dy
    a[ox] += rx;
    a[ox + 1] += std::abs(rx);
    const int oy = rx >= 0.f ? 4 : 6;  // dy sums split by the sign of dx
    a[oy] += ry;
    a[oy + 1] += std::abs(ry);
  }
}

#if defined(__SSE2__)
// The running sums of one row of four sub-regions, a sub-region a lane: each sample's weighted
// response along and across the orientation added as the one-sample loop adds it.
struct SubRegionSums {
  __m128 rx = _mm_setzero_ps(), abs_rx = _mm_setzero_ps(), ry = _mm_setzero_ps(), abs_ry = _mm_setzero_ps();
  void Add(__m128 weight, __m128 along, __m128 across) {
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 wx = _mm_mul_ps(weight, along), wy = _mm_mul_ps(weight, across);
    rx = _mm_add_ps(rx, wx);
    abs_rx = _mm_add_ps(abs_rx, _mm_and_ps(wx, abs_mask));
    ry = _mm_add_ps(ry, wy);
    abs_ry = _mm_add_ps(abs_ry, _mm_and_ps(wy, abs_mask));
  }
  // As the descriptor holds them: each sub-region's (sum dx, sum |dx|, sum dy, sum |dy|) together.
  void Store(float* out) const {
    __m128 a = rx, b = abs_rx, c = ry, d = abs_ry;
    _MM_TRANSPOSE4_PS(a, b, c, d);
    _mm_storeu_ps(out + 0, a);
    _mm_storeu_ps(out + 4, b);
    _mm_storeu_ps(out + 8, c);
    _mm_storeu_ps(out + 12, d);
  }
};

// Unit length, as the scalar loop: the double sum of squares in order, one float scale.
inline void NormalizeDescriptor64(float* out) {
  double norm2 = 0.0;
  for (int k = 0; k < 64; ++k) norm2 += static_cast<double>(out[k]) * out[k];
  const float inv = norm2 > 0.0 ? static_cast<float>(1.0 / std::sqrt(norm2)) : 0.f;
  for (int k = 0; k < 64; ++k) out[k] *= inv;
}

// ComputeDescriptor<false> for a keypoint whose Haar boxes are exact (HaarSmall; kInside: its
// whole window inside the image, no checks), four sub-regions side by side: the k-th sample of
// each of a row's four sub-regions in the four lanes. Each lane's float sums take the same
// additions in the same order as the one-sample loop, the rotation the same double operations
// (the integer responses convert to double exactly, as through float), so the descriptor is the
// same bit for bit. co_v, si_v: ComputeDescriptor's co_d, si_d (co and si times (k - 9.5) s).
// kMap: the responses read from `map` (HaarResponseMap, the same integers) instead of the table.
template <bool kInside, bool kMap>
void ComputeDescriptor64(const IntegralImage& ii, const HaarResponseMap* map, const SurfKeypoint& kp,
                         int haar, double co, double si, const std::array<double, 20>& co_v,
                         const std::array<double, 20>& si_v, float* out) {
  const int h = haar / 2;
  const std::array<float, 400>& weights = DescriptorWeights();
  // Sample (u, v) at x = (x0 + co du) - si dv, y = (y0 + si du) + co dv, the scalar loop's order.
  std::array<double, 20> x_u, y_u;
  for (int k = 0; k < 20; ++k) {
    x_u[k] = static_cast<double>(kp.x) + co_v[k];
    y_u[k] = static_cast<double>(kp.y) + si_v[k];
  }
  const __m128d co2 = _mm_set1_pd(co), si2 = _mm_set1_pd(si), minus_si2 = _mm_set1_pd(-si);
  for (int block = 0; block < 4; ++block) {
    SubRegionSums sums;
    for (int v = 5 * block; v < 5 * block + 5; ++v) {
      for (int k = 0; k < 5; ++k) {
        int32_t gx[4], gy[4];
        for (int cell = 0; cell < 4; ++cell) {
          const int u = 5 * cell + k;
          if (kInside) {
            // Positions are > 0 here, so truncation is the floor of HaarCentre.
            const int x = static_cast<int>(x_u[u] - si_v[v]) + 1;
            const int y = static_cast<int>(y_u[u] + co_v[v]) + 1;
            if (kMap) {
              map->At(x, y, &gx[cell], &gy[cell]);
            } else {
              HaarSmallInt(ii, x, y, haar, &gx[cell], &gy[cell]);
            }
          } else {
            const int x = HaarCentre(x_u[u] - si_v[v]), y = HaarCentre(y_u[u] + co_v[v]);
            if (ii.BoxInside(x - h, y - h, haar, haar)) {
              if (kMap) {
                map->At(x, y, &gx[cell], &gy[cell]);
              } else {
                HaarSmallInt(ii, x, y, haar, &gx[cell], &gy[cell]);
              }
            } else {
              // Outside the image: the scalar loop skips the sample. A zero response adds a
              // signed zero to sums that start at +0 and so never are -0: the same bits.
              gx[cell] = gy[cell] = 0;
            }
          }
        }
        // Built from registers: four stores and a wide load would stall store forwarding.
        const __m128i gx4 = _mm_setr_epi32(gx[0], gx[1], gx[2], gx[3]);
        const __m128i gy4 = _mm_setr_epi32(gy[0], gy[1], gy[2], gy[3]);
        const __m128d gx_lo = _mm_cvtepi32_pd(gx4), gx_hi = _mm_cvtepi32_pd(_mm_shuffle_epi32(gx4, 0x0e));
        const __m128d gy_lo = _mm_cvtepi32_pd(gy4), gy_hi = _mm_cvtepi32_pd(_mm_shuffle_epi32(gy4, 0x0e));
        const __m128 along =
            _mm_movelh_ps(_mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(co2, gx_lo), _mm_mul_pd(si2, gy_lo))),
                          _mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(co2, gx_hi), _mm_mul_pd(si2, gy_hi))));
        const __m128 across =
            _mm_movelh_ps(_mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(minus_si2, gx_lo), _mm_mul_pd(co2, gy_lo))),
                          _mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(minus_si2, gx_hi), _mm_mul_pd(co2, gy_hi))));
        const float* w_row = &weights[v * 20];
        sums.Add(_mm_setr_ps(w_row[k], w_row[5 + k], w_row[10 + k], w_row[15 + k]), along, across);
      }
    }
    sums.Store(out + 16 * block);
  }
  NormalizeDescriptor64(out);
}
#endif

#if defined(VISMAP_AVX2_DISPATCH)
// DescriptorWeights() in the order ComputeDescriptor64 reads them: sample k of row v of the four
// sub-regions side by side, at (v * 5 + k) * 4 + sub-region.
const std::array<float, 400>& DescriptorWeightsByLane() {
  static const std::array<float, 400> by_lane = [] {
    std::array<float, 400> out{};
    const std::array<float, 400>& w = DescriptorWeights();
    for (int v = 0; v < 20; ++v)
      for (int k = 0; k < 5; ++k)
        for (int cell = 0; cell < 4; ++cell) out[(v * 5 + k) * 4 + cell] = w[v * 20 + 5 * cell + k];
    return out;
  }();
  return by_lane;
}

// ComputeDescriptor64<kInside, true> with the four sub-regions' samples in AVX2 lanes from the
// sample positions on: the positions' double subtraction and floor, one gather of the four
// packed responses from the map (zero where a box leaves the image, as ComputeDescriptor64), the
// rotation's double operations in 256-bit registers. Lane for lane the same operations in the
// same order, without FMA: the same bits.
__attribute__((target("avx2"))) void ComputeDescriptor64MappedAvx2(
    const HaarResponseMap& map, int width, int height, const SurfKeypoint& kp, double co, double si,
    const std::array<double, 20>& co_v, const std::array<double, 20>& si_v, float* out) {
  const std::array<float, 400>& weights = DescriptorWeightsByLane();
  // x_u and y_u (ComputeDescriptor64) of sample k of the four sub-regions, side by side.
  alignas(32) double x_k[5][4], y_k[5][4];
  for (int k = 0; k < 5; ++k)
    for (int cell = 0; cell < 4; ++cell) {
      x_k[k][cell] = static_cast<double>(kp.x) + co_v[5 * cell + k];
      y_k[k][cell] = static_cast<double>(kp.y) + si_v[5 * cell + k];
    }
  const __m256d co4 = _mm256_set1_pd(co), si4 = _mm256_set1_pd(si), minus_si4 = _mm256_set1_pd(-si);
  const __m128i one = _mm_set1_epi32(1), stride = _mm_set1_epi32(map.stride());
  // A box centred at x lies inside when h <= x <= width - h (and so for y): x - h > -1, x + h < width + 1.
  const int h = map.size() / 2;
  const __m128i x_low = _mm_set1_epi32(h - 1), x_high = _mm_set1_epi32(width - h + 1);
  const __m128i y_low = _mm_set1_epi32(h - 1), y_high = _mm_set1_epi32(height - h + 1);
  const int* table = reinterpret_cast<const int*>(map.data());
  for (int block = 0; block < 4; ++block) {
    SubRegionSums sums;
    for (int v = 5 * block; v < 5 * block + 5; ++v) {
      const __m256d si_dv = _mm256_set1_pd(si_v[v]), co_dv = _mm256_set1_pd(co_v[v]);
      for (int k = 0; k < 5; ++k) {
        // HaarCentre: the floor (exact in double) converted, plus one.
        const __m128i x = _mm_add_epi32(
            _mm256_cvttpd_epi32(_mm256_floor_pd(_mm256_sub_pd(_mm256_load_pd(x_k[k]), si_dv))), one);
        const __m128i y = _mm_add_epi32(
            _mm256_cvttpd_epi32(_mm256_floor_pd(_mm256_add_pd(_mm256_load_pd(y_k[k]), co_dv))), one);
        const __m128i inside =
            _mm_and_si128(_mm_and_si128(_mm_cmpgt_epi32(x, x_low), _mm_cmplt_epi32(x, x_high)),
                          _mm_and_si128(_mm_cmpgt_epi32(y, y_low), _mm_cmplt_epi32(y, y_high)));
        const __m128i packed = _mm_mask_i32gather_epi32(
            _mm_setzero_si128(), table, _mm_add_epi32(_mm_mullo_epi32(y, stride), x), inside, 4);
        const __m256d gx = _mm256_cvtepi32_pd(_mm_srai_epi32(_mm_slli_epi32(packed, 16), 16));
        const __m256d gy = _mm256_cvtepi32_pd(_mm_srai_epi32(packed, 16));
        const __m128 along = _mm256_cvtpd_ps(_mm256_add_pd(_mm256_mul_pd(co4, gx), _mm256_mul_pd(si4, gy)));
        const __m128 across =
            _mm256_cvtpd_ps(_mm256_add_pd(_mm256_mul_pd(minus_si4, gx), _mm256_mul_pd(co4, gy)));
        sums.Add(_mm_loadu_ps(&weights[(v * 5 + k) * 4]), along, across);
      }
    }
    sums.Store(out + 16 * block);
  }
  NormalizeDescriptor64(out);
}
#endif

template <bool kExtended>
void ComputeDescriptor(const IntegralImage& ii, const HaarResponseMaps* maps, const SurfKeypoint& kp,
                       float* out) {
  const double s = kp.scale;
  const int haar = EvenHaarSize(s, 2.0);
  const double theta = kp.angle * kPi / 180.0;
  const double co = std::cos(theta), si = std::sin(theta);
  const std::array<float, 400>& weights = DescriptorWeights();
  constexpr int kDims = kExtended ? 8 : 4;
  float acc[16][8] = {};
  // The grid rotated by theta about the keypoint: sample (u, v) at (x + co du - si dv,
  // y + si du + co dv), du = (u - 9.5) s, dv = (v - 9.5) s; the products once per keypoint.
  std::array<double, 20> co_d, si_d;
  for (int k = 0; k < 20; ++k) {
    const double d = (k - 9.5) * s;
    co_d[k] = co * d;
    si_d[k] = si * d;
  }
  const double x0 = kp.x, y0 = kp.y;
  // Every sample lies within 9.5 * sqrt(2) s of the centre; inside that margin no check is needed.
  const double reach = 9.5 * std::sqrt(2.0) * s + haar / 2 + 2;
  const bool small = haar / 2 < kExactHaarHalf;
  const bool inside = kp.x - reach >= 0 && kp.y - reach >= 0 && kp.x + reach < ii.width() &&
                      kp.y + reach < ii.height();
#if defined(__SSE2__)
  if (!kExtended && small) {
    const HaarResponseMap* map = maps != nullptr ? maps->Find(haar) : nullptr;
    if (map != nullptr) {
#if defined(VISMAP_AVX2_DISPATCH)
      if (maps->avx2 && CpuHasAvx2()) {
        ComputeDescriptor64MappedAvx2(*map, ii.width(), ii.height(), kp, co, si, co_d, si_d, out);
        return;
      }
#endif
      if (inside) {
        ComputeDescriptor64<true, true>(ii, map, kp, haar, co, si, co_d, si_d, out);
      } else {
        ComputeDescriptor64<false, true>(ii, map, kp, haar, co, si, co_d, si_d, out);
      }
    } else if (inside) {
      ComputeDescriptor64<true, false>(ii, nullptr, kp, haar, co, si, co_d, si_d, out);
    } else {
      ComputeDescriptor64<false, false>(ii, nullptr, kp, haar, co, si, co_d, si_d, out);
    }
    return;
  }
#endif
  for (int v = 0; v < 20; ++v) {
    const float* w_row = &weights[v * 20];
    // Each sub-region's five samples of this row summed in a local copy (registers, not a
    // store-load chain through `acc`), in the same order.
    for (int cell = 0; cell < 4; ++cell) {
      float* sums = acc[(v / 5) * 4 + cell];
      float a[kDims];
      for (int k = 0; k < kDims; ++k) a[k] = sums[k];
      for (int u = 5 * cell; u < 5 * cell + 5; ++u) {
        float gx, gy;
        if (inside) {
          // Positions are > 0 here, so truncation is the floor of HaarCentre.
          const int x = static_cast<int>(x0 + co_d[u] - si_d[v]) + 1;
          const int y = static_cast<int>(y0 + si_d[u] + co_d[v]) + 1;
          HaarInside(ii, x, y, haar, small, &gx, &gy);
        } else if (!HaarResponse(ii, HaarCentre(x0 + co_d[u] - si_d[v]), HaarCentre(y0 + si_d[u] + co_d[v]),
                                 haar, &gx, &gy)) {
          continue;  // outside the image: contributes zero
        }
        Accumulate<kExtended>(w_row[u], co, si, gx, gy, a);
      }
      for (int k = 0; k < kDims; ++k) sums[k] = a[k];
    }
  }
  double norm2 = 0.0;
  for (int r = 0; r < 16; ++r)
    for (int k = 0; k < kDims; ++k) norm2 += static_cast<double>(acc[r][k]) * acc[r][k];
  const float inv = norm2 > 0.0 ? static_cast<float>(1.0 / std::sqrt(norm2)) : 0.f;
  for (int r = 0; r < 16; ++r)
    for (int k = 0; k < kDims; ++k) out[r * kDims + k] = acc[r][k] * inv;
}

}  // namespace

bool HaarResponse(const IntegralImage& ii, int x, int y, int size, float* dx, float* dy) {
  const int h = size / 2;
  if (size < 2 || size % 2 != 0 || !ii.BoxInside(x - h, y - h, size, size)) {
    *dx = *dy = 0.f;
    return false;
  }
  HaarUnchecked(ii, x, y, size, dx, dy);
  return true;
}

int SurfDescriptorHaarSize(double scale) { return EvenHaarSize(scale, 2.0); }
int SurfOrientationHaarSize(double scale) { return EvenHaarSize(scale, 4.0); }

cv::Mat DescribeSurf(const cv::Mat& grey, std::vector<SurfKeypoint>* keypoints, const SurfOptions& options) {
  return DescribeSurf(IntegralImage(grey), keypoints, options);
}

cv::Mat DescribeSurf(const IntegralImage& ii, std::vector<SurfKeypoint>* keypoints,
                     const SurfOptions& options) {
  return DescribeSurf(ii, keypoints, options, nullptr);
}

cv::Mat DescribeSurf(const IntegralImage& ii, std::vector<SurfKeypoint>* keypoints,
                     const SurfOptions& options, const HaarResponseMaps* maps) {
  VISMAP_CHECK(keypoints != nullptr, "keypoints must not be null");
  if (maps != nullptr) {
    for (size_t half = 0; half < maps->by_half_size.size(); ++half) {
      const HaarResponseMap* map = maps->by_half_size[half];
      VISMAP_CHECK(map == nullptr || (map->size() == static_cast<int>(2 * half) && map->Fits(ii)),
                   "Haar response map " << half << " is not of size " << 2 * half << " over this image");
    }
  }
  const int dims = options.descriptor_size();
  // Every row is written below (ComputeDescriptor sets all dims): no zero fill but for an empty image.
  cv::Mat descriptors(static_cast<int>(keypoints->size()), dims, CV_32F);
  if (ii.empty()) {
    descriptors.setTo(cv::Scalar(0));
    return descriptors;
  }
  for (size_t i = 0; i < keypoints->size(); ++i) {
    SurfKeypoint& kp = (*keypoints)[i];
    VISMAP_CHECK(std::isfinite(kp.x) && std::isfinite(kp.y) && kp.scale > 0.f && std::isfinite(kp.scale),
                 "keypoint " << i << " has no finite position and positive scale");
    kp.angle = options.upright ? 0.f : AssignOrientation(ii, kp, maps);
    float* row = descriptors.ptr<float>(static_cast<int>(i));
    if (options.extended) {
      ComputeDescriptor<true>(ii, maps, kp, row);
    } else {
      ComputeDescriptor<false>(ii, maps, kp, row);
    }
  }
  return descriptors;
}

SurfFeatures DetectAndDescribeSurf(const cv::Mat& grey, const SurfOptions& options) {
  thread_local IntegralImage ii;  // reused: a fresh table each call costs page faults
  ii.Reset(grey);
  SurfFeatures features;
  features.keypoints = DetectSurf(ii, options);
  features.descriptors = DescribeSurf(ii, &features.keypoints, options);
  return features;
}

}  // namespace vismap::features
