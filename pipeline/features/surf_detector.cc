// Fast-Hessian detector of SURF (Bay et al., CVIU 2008, §3): box-filter approximations of
// the Gaussian second derivatives evaluated on the integral image, det(H) = Dxx Dyy -
// (0.9 Dxy)^2 (Eq. 4), 3x3x3 non-maximum suppression over (x, y, scale) and quadratic
// interpolation of the maximum (Brown & Lowe, BMVC 2002). Two filter geometries
// (SurfGeometry): OpenCV 4.x contrib's and the papers'.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <tuple>

#include "pipeline/core/errors.h"
#include "pipeline/features/surf.h"

namespace vismap::features {
namespace {

// One layer of an octave: det on the octave's sample grid. Grid cell (r, c) holds the filter
// whose top-left pixel is (step c - offset, step r - offset):
//  - kOpenCv: offset = step m, m = (L / 2) / step (integer division), so the filter's centre
//    is (step c + (step - 1) / 2, ...) in every layer of the octave (OpenCV's layout);
//  - kPapers: offset = (L - 1) / 2 (odd L), the centre is the pixel (step c, step r).
// Either way the 3x3x3 neighbours of a cell are centred at the same point in all layers.
// Cells where the filter does not fit hold 0.
struct Layer {
  int filter_size = 0;
  int offset = 0;
  int c_min = 0, c_max = -1, r_min = 0, r_max = -1;  // where the filter fits
  std::vector<float> det;  // the Laplacian sign is recomputed at the few maxima only
};

int FilterOffset(SurfGeometry geometry, int filter_size, int step) {
  return geometry == SurfGeometry::kOpenCv ? step * ((filter_size / 2) / step) : (filter_size - 1) / 2;
}

// The papers' response (each box divided by the whole filter's area L^2) times this factor:
// threshold 1550 then finds exactly the keypoints the former detector found at its default
// 100 (the default SurfOptions::hessian_threshold was moved 100 -> 1550 for the same counts on
// the presets' frames with the OpenCV geometry). Applied to the threshold and the reported
// response, never to the layers, so the maxima are the former code's bit for bit.
constexpr double kPapersResponseScale = 15.5;

// Box sum of the rectangle whose four integral-image corners are the pointers, at column i.
struct BoxCorners {
  const uint32_t *top_left, *top_right, *bottom_left, *bottom_right;
  int32_t At(int i) const {
    return static_cast<int32_t>(bottom_right[i] - bottom_left[i] - top_right[i] + top_left[i]);
  }
};

// One grid row of a layer. kStep is the sample step when known at compile time (1 in the
// first octave, which is most of the work: the loop then vectorizes), or 0 for `step`.
template <int kStep>
void ComputeRow(const BoxCorners boxes[8], int c_min, int c_max, int step, const BoxFilterLobes& lobes,
                float* __restrict det_out) {
  const int st = kStep > 0 ? kStep : step;
  const float inv_second = lobes.inv_second_area, inv_mixed = lobes.inv_mixed_area;
  for (int c = c_min; c <= c_max; ++c) {
    const int i = c * st;
    // Dyy, Dxx: whole 3-lobe box minus 3 x the middle lobe (weights +1 -2 +1, three lobes of
    // one area); Dxy: 4 lobes of one area. Each lobe's sum times its weight.
    const float dyy = static_cast<float>(boxes[0].At(i) - 3 * boxes[1].At(i)) * inv_second;
    const float dxx = static_cast<float>(boxes[2].At(i) - 3 * boxes[3].At(i)) * inv_second;
    const float dxy =
        static_cast<float>(boxes[4].At(i) - boxes[5].At(i) - boxes[6].At(i) + boxes[7].At(i)) * inv_mixed;
    det_out[c] = dxx * dyy - 0.81f * dxy * dxy;
  }
}

void ComputeLayer(const IntegralImage& ii, SurfGeometry geometry, int step, int grid_w, int grid_h,
                  Layer* layer) {
  const int L = layer->filter_size;
  const BoxFilterLobes lobes = SurfFilterLobes(L, geometry);
  const int offset = FilterOffset(geometry, L, step);
  layer->offset = offset;
  layer->det.assign(static_cast<size_t>(grid_w) * grid_h, 0.f);
  // step c - offset >= 0 and step c - offset + L <= size.
  layer->c_min = layer->r_min = (offset + step - 1) / step;
  layer->c_max = ii.width() < L ? -1 : (ii.width() - L + offset) / step;
  layer->r_max = ii.height() < L ? -1 : (ii.height() - L + offset) / step;
  if (layer->c_min > layer->c_max || layer->r_min > layer->r_max) return;

  const uint32_t* base = ii.data();
  const size_t stride = ii.stride();
  const int third = L / 3, band0 = lobes.band_begin, band1 = lobes.band_end;
  const int a0 = lobes.mixed_begin, a1 = lobes.mixed_end, b0 = L - a1, b1 = L - a0;
  // Rectangle [x0 + dx0, x0 + dx1) x [y0 + dy0, y0 + dy1) relative to the filter's top-left
  // pixel (x0, y0), as corner pointers offset so that column index i = c * step gives x0.
  auto box = [&](int y0, int dx0, int dy0, int dx1, int dy1) {
    const uint32_t* top = base + static_cast<size_t>(y0 + dy0) * stride - offset;
    const uint32_t* bottom = base + static_cast<size_t>(y0 + dy1) * stride - offset;
    return BoxCorners{top + dx0, top + dx1, bottom + dx0, bottom + dx1};
  };
  for (int r = layer->r_min; r <= layer->r_max; ++r) {
    const int y0 = step * r - offset;
    const BoxCorners boxes[8] = {
        box(y0, band0, 0, band1, L),              // Dyy: all three lobes
        box(y0, band0, third, band1, 2 * third),  // Dyy: middle lobe
        box(y0, 0, band0, L, band1),              // Dxx: all three lobes
        box(y0, third, band0, 2 * third, band1),  // Dxx: middle lobe
        box(y0, a0, a0, a1, a1),                  // Dxy: top-left (+)
        box(y0, b0, a0, b1, a1),                  // Dxy: top-right (-)
        box(y0, a0, b0, a1, b1),                  // Dxy: bottom-left (-)
        box(y0, b0, b0, b1, b1),                  // Dxy: bottom-right (+)
    };
    float* det_out = layer->det.data() + static_cast<size_t>(r) * grid_w;
    if (step == 1)
      ComputeRow<1>(boxes, layer->c_min, layer->c_max, step, lobes, det_out);
    else if (step == 2)
      ComputeRow<2>(boxes, layer->c_min, layer->c_max, step, lobes, det_out);
    else if (step == 4)
      ComputeRow<4>(boxes, layer->c_min, layer->c_max, step, lobes, det_out);
    else
      ComputeRow<0>(boxes, layer->c_min, layer->c_max, step, lobes, det_out);
  }
}

// Quadratic fit of det around (r, c) in layers below/at/above (Brown & Lowe 2002, Eq. 2-3):
// offset = -H^-1 g. False when the fit is degenerate or the offset leaves the neighbourhood:
// OpenCV's interpolateKeypoint keeps |offset| <= 1 (and drops a zero offset), the former
// (papers') code |offset| < 1.
bool Interpolate(const Layer& below, const Layer& mid, const Layer& above, int grid_w, int r, int c,
                 SurfGeometry geometry, double offset[3]) {
  auto v = [&](const Layer& l, int dr, int dc) {
    return static_cast<double>(l.det[static_cast<size_t>(r + dr) * grid_w + (c + dc)]);
  };
  const double center = v(mid, 0, 0);
  const double gx = (v(mid, 0, 1) - v(mid, 0, -1)) / 2;
  const double gy = (v(mid, 1, 0) - v(mid, -1, 0)) / 2;
  const double gs = (v(above, 0, 0) - v(below, 0, 0)) / 2;
  const double hxx = v(mid, 0, 1) + v(mid, 0, -1) - 2 * center;
  const double hyy = v(mid, 1, 0) + v(mid, -1, 0) - 2 * center;
  const double hss = v(above, 0, 0) + v(below, 0, 0) - 2 * center;
  const double hxy = (v(mid, 1, 1) - v(mid, 1, -1) - v(mid, -1, 1) + v(mid, -1, -1)) / 4;
  const double hxs = (v(above, 0, 1) - v(above, 0, -1) - v(below, 0, 1) + v(below, 0, -1)) / 4;
  const double hys = (v(above, 1, 0) - v(above, -1, 0) - v(below, 1, 0) + v(below, -1, 0)) / 4;
  // Solve [hxx hxy hxs; hxy hyy hys; hxs hys hss] o = -g by Cramer's rule.
  const double a = hxx, b = hxy, d = hxs, e = hyy, f = hys, i = hss;
  const double det = a * (e * i - f * f) - b * (b * i - f * d) + d * (b * f - e * d);
  if (!(std::abs(det) > 1e-30)) return false;
  const double g[3] = {-gx, -gy, -gs};
  offset[0] = (g[0] * (e * i - f * f) - b * (g[1] * i - f * g[2]) + d * (g[1] * f - e * g[2])) / det;
  offset[1] = (a * (g[1] * i - f * g[2]) - g[0] * (b * i - f * d) + d * (b * g[2] - g[1] * d)) / det;
  offset[2] = (a * (e * g[2] - g[1] * f) - b * (b * g[2] - g[1] * d) + g[0] * (b * f - e * d)) / det;
  if (geometry == SurfGeometry::kPapers)
    return std::abs(offset[0]) < 1.0 && std::abs(offset[1]) < 1.0 && std::abs(offset[2]) < 1.0;
  if (offset[0] == 0.0 && offset[1] == 0.0 && offset[2] == 0.0) return false;
  return std::abs(offset[0]) <= 1.0 && std::abs(offset[1]) <= 1.0 && std::abs(offset[2]) <= 1.0;
}

bool IsStrictMaximum(const Layer* layers[3], int grid_w, int r, int c, float value) {
  for (int k = 0; k < 3; ++k) {
    for (int dr = -1; dr <= 1; ++dr) {
      const float* row = layers[k]->det.data() + static_cast<size_t>(r + dr) * grid_w;
      for (int dc = -1; dc <= 1; ++dc) {
        if (k == 1 && dr == 0 && dc == 0) continue;
        if (!(row[c + dc] < value)) return false;
      }
    }
  }
  return true;
}

// Candidate flags of grid row r, columns [c_begin, c_end): above the threshold and above the
// 4 in-layer and the 2 same-cell scale neighbours. Computed without branches (so the loop
// vectorizes); most cells fail, and a per-cell branch there mispredicted often enough to
// cost more than the whole 26-neighbour test of the few that pass.
void CandidateFlags(const Layer* layers[3], int grid_w, int r, int c_begin, int c_end, float threshold,
                    uint8_t* __restrict flags) {
  const size_t row = static_cast<size_t>(r) * grid_w;
  const float* __restrict mid = layers[1]->det.data() + row;
  const float* __restrict up = mid - grid_w;
  const float* __restrict down = mid + grid_w;
  const float* __restrict below = layers[0]->det.data() + row;
  const float* __restrict above = layers[2]->det.data() + row;
  for (int c = c_begin; c < c_end; ++c) {
    const float v = mid[c];
    flags[c] = static_cast<uint8_t>((v > threshold) & (v > mid[c - 1]) & (v > mid[c + 1]) & (v > up[c]) &
                                    (v > down[c]) & (v > below[c]) & (v > above[c]));
  }
}

}  // namespace

bool SurfOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(hessian_threshold >= 0.0) || !std::isfinite(hessian_threshold))
    return fail("surf.hessian_threshold must be a finite value >= 0");
  if (octaves < 1 || octaves > 6) return fail("surf.octaves must be in 1..6");
  if (octave_layers < 1 || octave_layers > 8) return fail("surf.octave_layers must be in 1..8");
  if (max_keypoints < 0) return fail("surf.max_keypoints must be >= 0");
  return true;
}

const char* SurfGeometryName(SurfGeometry geometry) {
  return geometry == SurfGeometry::kOpenCv ? "opencv" : "papers";
}

int SurfFilterSize(int octave, int layer, SurfGeometry geometry) {
  if (geometry == SurfGeometry::kPapers) return 3 * ((1 << (octave + 1)) * (layer + 1) + 1);
  return (9 + 6 * layer) << octave;
}

BoxFilterLobes SurfFilterLobes(int L, SurfGeometry geometry) {
  VISMAP_CHECK(L >= 9 && L % 3 == 0, "filter size " << L << " must be a multiple of 3, at least 9");
  BoxFilterLobes lobes;
  if (geometry == SurfGeometry::kPapers) {
    VISMAP_CHECK(L % 2 == 1, "filter size " << L << " of the papers' geometry must be odd");
    // Centre pixel h = (L - 1) / 2, lobe l = L / 3: the band is the 2 l - 1 pixels around the
    // centre, Dxy's lobes l x l squares beside the centre row and column (CVIU 2008, Fig. 1).
    const int h = (L - 1) / 2, l = L / 3;
    lobes.band_begin = h - l + 1;
    lobes.band_end = h + l;
    lobes.mixed_begin = h - l;
    lobes.mixed_end = h;
    lobes.inv_second_area = lobes.inv_mixed_area = 1.f / (static_cast<float>(L) * L);
    return lobes;
  }
  // round(L v / 9) for the 9x9 pattern's coordinate v, as (2 L v + 9) / 18. L v / 9 is never
  // k + 1/2 (2 L v is even, 9 (2k + 1) odd), so there is no tie and this is OpenCV's cvRound.
  auto scaled = [L](int v) { return (2 * L * v + 9) / 18; };
  lobes.band_begin = scaled(2);
  lobes.band_end = scaled(7);
  lobes.mixed_begin = scaled(1);
  lobes.mixed_end = scaled(4);
  lobes.inv_second_area = 1.f / (static_cast<float>(L / 3) * (lobes.band_end - lobes.band_begin));
  const float mixed = static_cast<float>(lobes.mixed_end - lobes.mixed_begin);
  lobes.inv_mixed_area = 1.f / (mixed * mixed);
  return lobes;
}

HessianResponse BoxHessianAt(const IntegralImage& ii, int left, int top, int L, SurfGeometry geometry) {
  const BoxFilterLobes lobes = SurfFilterLobes(L, geometry);
  VISMAP_CHECK(ii.BoxInside(left, top, L, L),
               "filter of size " << L << " at (" << left << ", " << top << ") leaves the image");
  const int third = L / 3, band = lobes.band_end - lobes.band_begin;
  const int a = lobes.mixed_begin, w = lobes.mixed_end - lobes.mixed_begin, b = L - lobes.mixed_end;
  auto sum = [&](int x0, int y0, int width, int height) {
    return ii.BoxSum(left + x0, top + y0, width, height);
  };
  HessianResponse h;
  h.dyy = (sum(lobes.band_begin, 0, band, L) - 3.f * sum(lobes.band_begin, third, band, third)) *
          lobes.inv_second_area;
  h.dxx = (sum(0, lobes.band_begin, L, band) - 3.f * sum(third, lobes.band_begin, third, band)) *
          lobes.inv_second_area;
  h.dxy = (sum(a, a, w, w) - sum(b, a, w, w) - sum(a, b, w, w) + sum(b, b, w, w)) * lobes.inv_mixed_area;
  return h;
}

std::vector<SurfKeypoint> DetectSurf(const cv::Mat& grey, const SurfOptions& options) {
  return DetectSurf(IntegralImage(grey), options);
}

std::vector<SurfKeypoint> DetectSurf(const IntegralImage& ii, const SurfOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw InputError("SURF options: " + error);
  std::vector<SurfKeypoint> keypoints;
  if (ii.empty()) return keypoints;
  const SurfGeometry geometry = options.geometry;
  const bool papers = geometry == SurfGeometry::kPapers;
  const int n_layers = options.octave_layers + 2;
  // The layers hold the geometry's own det; the papers' is compared (and reported) on the scale
  // of kPapersResponseScale. 1550 / 15.5 is exactly 100, the former code's default.
  const double response_scale = papers ? kPapersResponseScale : 1.0;
  const float threshold = static_cast<float>(options.hessian_threshold / response_scale);
  // Per-thread layer buffers reused between calls (fresh ones cost page faults every call).
  thread_local std::vector<Layer> layers;
  thread_local std::vector<uint8_t> flags;
  layers.resize(n_layers);
  for (int octave = 0; octave < options.octaves; ++octave) {
    const int step = 1 << octave;
    if (SurfFilterSize(octave, n_layers - 1, geometry) > std::min(ii.width(), ii.height())) break;
    const int grid_w = (ii.width() - 1) / step + 1;
    const int grid_h = (ii.height() - 1) / step + 1;
    flags.assign(static_cast<size_t>(grid_w), 0);
    for (int l = 0; l < n_layers; ++l) {
      layers[l].filter_size = SurfFilterSize(octave, l, geometry);
      ComputeLayer(ii, geometry, step, grid_w, grid_h, &layers[l]);
    }
    // Cell centre in pixels: step * cell + shift (see Layer).
    const double centre_shift = papers ? 0.0 : 0.5 * (step - 1);
    for (int l = 1; l + 1 < n_layers; ++l) {
      const Layer* trio[3] = {&layers[l - 1], &layers[l], &layers[l + 1]};
      const Layer& top = layers[l + 1];
      // Cells whose 3x3x3 neighbourhood exists in the largest filter: OpenCV's border is
      // [margin, image / step - margin) with margin = (L_above / 2) / step + 1; the papers'
      // code used the inner cells of the range where the layer above fits.
      int r_begin = top.r_min + 1, r_end = top.r_max, c_begin = top.c_min + 1, c_end = top.c_max;
      if (!papers) {
        const int margin = top.offset / step + 1;
        r_begin = c_begin = margin;
        r_end = ii.height() / step - margin;
        c_end = ii.width() / step - margin;
      }
      for (int r = r_begin; r < r_end; ++r) {
        if (c_begin >= c_end) break;
        CandidateFlags(trio, grid_w, r, c_begin, c_end, threshold, flags.data());
        // Scan the flags 8 at a time (almost all are 0), then test the candidates fully.
        for (int c = c_begin; c < c_end; ++c) {
          if (c + 8 <= c_end) {
            uint64_t word;
            std::memcpy(&word, flags.data() + c, sizeof(word));
            if (word == 0) {
              c += 7;
              continue;
            }
          }
          if (!flags[c]) continue;
          const float value = layers[l].det[static_cast<size_t>(r) * grid_w + c];
          if (!IsStrictMaximum(trio, grid_w, r, c, value)) continue;
          double offset[3];
          if (!Interpolate(layers[l - 1], layers[l], layers[l + 1], grid_w, r, c, geometry, offset)) continue;
          const int filter_size = layers[l].filter_size;
          const float size_step = static_cast<float>(filter_size - layers[l - 1].filter_size);
          SurfKeypoint kp;
          kp.x = static_cast<float>((c + offset[0]) * step + centre_shift);
          kp.y = static_cast<float>((r + offset[1]) * step + centre_shift);
          kp.size = static_cast<float>(filter_size + offset[2] * size_step);
          kp.scale = 1.2f * kp.size / 9.f;
          kp.response = value;  // on the papers' scale for the sort below, scaled after it
          const int left = step * c - layers[l].offset, top_y = step * r - layers[l].offset;
          const HessianResponse h = BoxHessianAt(ii, left, top_y, filter_size, geometry);
          kp.laplacian = (h.dxx + h.dyy) >= 0.f ? 1 : -1;
          kp.octave = static_cast<int8_t>(octave);
          kp.layer = static_cast<int8_t>(l);
          keypoints.push_back(kp);
        }
      }
    }
  }
  std::stable_sort(keypoints.begin(), keypoints.end(), [](const SurfKeypoint& a, const SurfKeypoint& b) {
    if (a.response != b.response) return a.response > b.response;
    return std::tie(a.octave, a.layer, a.y, a.x) < std::tie(b.octave, b.layer, b.y, b.x);
  });
  if (options.max_keypoints > 0 && static_cast<int>(keypoints.size()) > options.max_keypoints)
    keypoints.resize(options.max_keypoints);
  if (papers)  // after the sort, so the order is the former code's even where scaling rounds
    for (SurfKeypoint& kp : keypoints) kp.response = static_cast<float>(kp.response * response_scale);
  return keypoints;
}

}  // namespace vismap::features
