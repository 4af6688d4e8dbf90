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

// One layer of an octave: det and trace sign on the octave's sample grid. Grid cell (r, c)
// is the pixel (c * step, r * step); cells where the filter does not fit hold 0.
struct Layer {
  int filter_size = 0;
  int c_min = 0, c_max = -1, r_min = 0, r_max = -1;  // where the filter fits
  std::vector<float> det;
  std::vector<int8_t> laplacian;
};

int CeilDiv(int a, int b) { return (a + b - 1) / b; }

void ComputeLayer(const IntegralImage& ii, int step, int grid_w, int grid_h, Layer* layer) {
  const int L = layer->filter_size;
  const int half = (L - 1) / 2;
  const int lobe = L / 3;
  layer->det.assign(static_cast<size_t>(grid_w) * grid_h, 0.f);
  layer->laplacian.assign(static_cast<size_t>(grid_w) * grid_h, 1);
  layer->c_min = CeilDiv(half, step);
  layer->r_min = CeilDiv(half, step);
  layer->c_max = ii.width() - 1 - half < 0 ? -1 : (ii.width() - 1 - half) / step;
  layer->r_max = ii.height() - 1 - half < 0 ? -1 : (ii.height() - 1 - half) / step;
  if (layer->c_min > layer->c_max || layer->r_min > layer->r_max) return;

  const float inv_area = 1.f / (static_cast<float>(L) * L);
  const uint32_t* base = ii.data();
  const size_t stride = ii.stride();
  auto row = [&](int y) { return base + static_cast<size_t>(y) * stride; };
  for (int r = layer->r_min; r <= layer->r_max; ++r) {
    const int y = r * step;
    // Dyy: three lobes stacked vertically, 2*lobe-1 wide (weights +1 -2 +1 = whole - 3 middle).
    const uint32_t* yy0 = row(y - half);
    const uint32_t* yy1 = row(y - half + lobe);
    const uint32_t* yy2 = row(y - half + 2 * lobe);
    const uint32_t* yy3 = row(y + half + 1);
    // Dxx: the same, transposed.
    const uint32_t* xx0 = row(y - lobe + 1);
    const uint32_t* xx1 = row(y + lobe);
    // Dxy: four lobe x lobe boxes around the centre pixel, one pixel apart.
    const uint32_t* xy0 = row(y - lobe);
    const uint32_t* xy1 = row(y);
    const uint32_t* xy2 = row(y + 1);
    const uint32_t* xy3 = row(y + lobe + 1);
    float* det_out = layer->det.data() + static_cast<size_t>(r) * grid_w;
    int8_t* lap_out = layer->laplacian.data() + static_cast<size_t>(r) * grid_w;
    for (int c = layer->c_min; c <= layer->c_max; ++c) {
      const int x = c * step;
      const int ya = x - lobe + 1, yb = x + lobe;  // columns of the Dyy lobes
      const int32_t yy_all = static_cast<int32_t>(yy3[yb] - yy3[ya] - yy0[yb] + yy0[ya]);
      const int32_t yy_mid = static_cast<int32_t>(yy2[yb] - yy2[ya] - yy1[yb] + yy1[ya]);
      const int x0 = x - half, x1 = x0 + lobe, x2 = x0 + 2 * lobe, x3 = x + half + 1;
      const int32_t xx_all = static_cast<int32_t>(xx1[x3] - xx1[x0] - xx0[x3] + xx0[x0]);
      const int32_t xx_mid = static_cast<int32_t>(xx1[x2] - xx1[x1] - xx0[x2] + xx0[x1]);
      const int u0 = x - lobe, u1 = x, u2 = x + 1, u3 = x + lobe + 1;
      const int32_t tl = static_cast<int32_t>(xy1[u1] - xy1[u0] - xy0[u1] + xy0[u0]);
      const int32_t tr = static_cast<int32_t>(xy1[u3] - xy1[u2] - xy0[u3] + xy0[u2]);
      const int32_t bl = static_cast<int32_t>(xy3[u1] - xy3[u0] - xy2[u1] + xy2[u0]);
      const int32_t br = static_cast<int32_t>(xy3[u3] - xy3[u2] - xy2[u3] + xy2[u2]);
      const float dyy = static_cast<float>(yy_all - 3 * yy_mid) * inv_area;
      const float dxx = static_cast<float>(xx_all - 3 * xx_mid) * inv_area;
      const float dxy = static_cast<float>(tl - tr - bl + br) * inv_area;
      det_out[c] = dxx * dyy - 0.81f * dxy * dxy;
      lap_out[c] = (dxx + dyy) >= 0.f ? 1 : -1;
    }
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
          kp.laplacian = layers[l].laplacian[static_cast<size_t>(r) * grid_w + c];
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
