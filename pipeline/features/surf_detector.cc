// Fast-Hessian detector of SURF (Bay et al., CVIU 2008, §3): box-filter approximations of
// the Gaussian second derivatives evaluated on the integral image, det(H) = Dxx Dyy -
// (0.9 Dxy)^2 (Eq. 4), 3x3x3 non-maximum suppression over (x, y, scale) and quadratic
// interpolation of the maximum (Brown & Lowe, BMVC 2002).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <tuple>

#include "pipeline/core/errors.h"
#include "pipeline/features/surf.h"

namespace vismap::features {
namespace {

// One layer of an octave: det on the octave's sample grid. Grid cell (r, c)
// is the pixel (c * step, r * step); cells where the filter does not fit hold 0.
struct Layer {
  int filter_size = 0;
  int c_min = 0, c_max = -1, r_min = 0, r_max = -1;  // where the filter fits
  std::vector<float> det;  // the Laplacian sign is recomputed at the few maxima only
};

int CeilDiv(int a, int b) { return (a + b - 1) / b; }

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
void ComputeRow(const BoxCorners boxes[8], int c_min, int c_max, int step, float inv_area,
                float* __restrict det_out) {
  const int st = kStep > 0 ? kStep : step;
  for (int c = c_min; c <= c_max; ++c) {
    const int i = c * st;
    // Dyy, Dxx: whole 3-lobe box minus 3 x the middle lobe (weights +1 -2 +1); Dxy: 4 lobes.
    const float dyy = static_cast<float>(boxes[0].At(i) - 3 * boxes[1].At(i)) * inv_area;
    const float dxx = static_cast<float>(boxes[2].At(i) - 3 * boxes[3].At(i)) * inv_area;
    const float dxy = static_cast<float>(boxes[4].At(i) - boxes[5].At(i) - boxes[6].At(i) + boxes[7].At(i)) * inv_area;
    det_out[c] = dxx * dyy - 0.81f * dxy * dxy;
  }
}

void ComputeLayer(const IntegralImage& ii, int step, int grid_w, int grid_h, Layer* layer) {
  const int L = layer->filter_size;
  const int half = (L - 1) / 2;
  const int lobe = L / 3;
  layer->det.assign(static_cast<size_t>(grid_w) * grid_h, 0.f);
  layer->c_min = CeilDiv(half, step);
  layer->r_min = CeilDiv(half, step);
  layer->c_max = ii.width() - 1 - half < 0 ? -1 : (ii.width() - 1 - half) / step;
  layer->r_max = ii.height() - 1 - half < 0 ? -1 : (ii.height() - 1 - half) / step;
  if (layer->c_min > layer->c_max || layer->r_min > layer->r_max) return;

  const float inv_area = 1.f / (static_cast<float>(L) * L);
  const uint32_t* base = ii.data();
  const size_t stride = ii.stride();
  // Rectangle [x + dx0, x + dx1) x [y + dy0, y + dy1) relative to the filter centre (x, y),
  // as corner pointers already offset for x = 0 so that column i is simply index i.
  auto box = [&](int y, int dx0, int dy0, int dx1, int dy1) {
    const uint32_t* top = base + static_cast<size_t>(y + dy0) * stride;
    const uint32_t* bottom = base + static_cast<size_t>(y + dy1) * stride;
    return BoxCorners{top + dx0, top + dx1, bottom + dx0, bottom + dx1};
  };
  for (int r = layer->r_min; r <= layer->r_max; ++r) {
    const int y = r * step;
    const BoxCorners boxes[8] = {
        box(y, -lobe + 1, -half, lobe, half + 1),                // Dyy: all three lobes
        box(y, -lobe + 1, -half + lobe, lobe, -half + 2 * lobe),  // Dyy: middle lobe
        box(y, -half, -lobe + 1, half + 1, lobe),                 // Dxx: all three lobes
        box(y, -half + lobe, -lobe + 1, -half + 2 * lobe, lobe),  // Dxx: middle lobe
        box(y, -lobe, -lobe, 0, 0),                               // Dxy: top-left (+)
        box(y, 1, -lobe, lobe + 1, 0),                            // Dxy: top-right (-)
        box(y, -lobe, 1, 0, lobe + 1),                            // Dxy: bottom-left (-)
        box(y, 1, 1, lobe + 1, lobe + 1),                         // Dxy: bottom-right (+)
    };
    float* det_out = layer->det.data() + static_cast<size_t>(r) * grid_w;
    if (step == 1)
      ComputeRow<1>(boxes, layer->c_min, layer->c_max, step, inv_area, det_out);
    else
      ComputeRow<0>(boxes, layer->c_min, layer->c_max, step, inv_area, det_out);
  }
}

// Quadratic fit of det around (r, c) in layers below/at/above (Brown & Lowe 2002, Eq. 2-3):
// offset = -H^-1 g. False when the fit is degenerate or the offset leaves the cell's
// neighbourhood (|offset| >= 1 in any dimension, as OpenCV).
bool Interpolate(const Layer& below, const Layer& mid, const Layer& above, int grid_w, int r, int c,
                 double offset[3]) {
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
  return std::abs(offset[0]) < 1.0 && std::abs(offset[1]) < 1.0 && std::abs(offset[2]) < 1.0;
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

int SurfFilterSize(int octave, int layer) { return 3 * ((1 << (octave + 1)) * (layer + 1) + 1); }

HessianResponse BoxHessian(const IntegralImage& ii, int x, int y, int L) {
  const int half = (L - 1) / 2, lobe = L / 3;
  VISMAP_CHECK(L % 3 == 0 && L % 2 == 1, "filter size " << L << " must be an odd multiple of 3");
  VISMAP_CHECK(x - half >= 0 && y - half >= 0 && x + half < ii.width() && y + half < ii.height(),
               "filter of size " << L << " at (" << x << ", " << y << ") leaves the image");
  const float inv_area = 1.f / (static_cast<float>(L) * L);
  HessianResponse h;
  h.dyy = (ii.BoxSum(x - lobe + 1, y - half, 2 * lobe - 1, L) -
           3.f * ii.BoxSum(x - lobe + 1, y - half + lobe, 2 * lobe - 1, lobe)) * inv_area;
  h.dxx = (ii.BoxSum(x - half, y - lobe + 1, L, 2 * lobe - 1) -
           3.f * ii.BoxSum(x - half + lobe, y - lobe + 1, lobe, 2 * lobe - 1)) * inv_area;
  h.dxy = (ii.BoxSum(x - lobe, y - lobe, lobe, lobe) - ii.BoxSum(x + 1, y - lobe, lobe, lobe) -
           ii.BoxSum(x - lobe, y + 1, lobe, lobe) + ii.BoxSum(x + 1, y + 1, lobe, lobe)) * inv_area;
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
  const int n_layers = options.octave_layers + 2;
  const float threshold = static_cast<float>(options.hessian_threshold);
  std::vector<Layer> layers(n_layers);
  for (int octave = 0; octave < options.octaves; ++octave) {
    const int step = 1 << octave;
    if (SurfFilterSize(octave, n_layers - 1) > std::min(ii.width(), ii.height())) break;
    const int grid_w = (ii.width() - 1) / step + 1;
    const int grid_h = (ii.height() - 1) / step + 1;
    for (int l = 0; l < n_layers; ++l) {
      layers[l].filter_size = SurfFilterSize(octave, l);
      ComputeLayer(ii, step, grid_w, grid_h, &layers[l]);
    }
    for (int l = 1; l + 1 < n_layers; ++l) {
      const Layer* trio[3] = {&layers[l - 1], &layers[l], &layers[l + 1]};
      const Layer& top = layers[l + 1];  // the largest filter bounds where all 27 values exist
      for (int r = top.r_min + 1; r <= top.r_max - 1; ++r) {
        const float* det_row = layers[l].det.data() + static_cast<size_t>(r) * grid_w;
        for (int c = top.c_min + 1; c <= top.c_max - 1; ++c) {
          const float value = det_row[c];
          if (!(value > threshold) || !IsStrictMaximum(trio, grid_w, r, c, value)) continue;
          double offset[3];
          if (!Interpolate(layers[l - 1], layers[l], layers[l + 1], grid_w, r, c, offset)) continue;
          const float size_step = static_cast<float>(layers[l + 1].filter_size - layers[l].filter_size);
          SurfKeypoint kp;
          kp.x = static_cast<float>((c + offset[0]) * step);
          kp.y = static_cast<float>((r + offset[1]) * step);
          kp.size = static_cast<float>(layers[l].filter_size + offset[2] * size_step);
          kp.scale = 1.2f * kp.size / 9.f;
          kp.response = value;
          const HessianResponse h = BoxHessian(ii, c * step, r * step, layers[l].filter_size);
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
  return keypoints;
}

}  // namespace vismap::features
