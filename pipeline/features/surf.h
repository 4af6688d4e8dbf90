// SURF: Speeded-Up Robust Features, written here (Debian's OpenCV has no xfeatures2d).
// Bay, Tuytelaars, Van Gool, "SURF: Speeded Up Robust Features", ECCV 2006, and
// Bay, Ess, Tuytelaars, Van Gool, "Speeded-Up Robust Features (SURF)", CVIU 110(3), 2008.
//
// API note (for the front-end and stages):
//   SurfOptions opt;                              // threshold 100 as in OpenCV, 4 octaves, 2 layers
//   SurfFeatures f = DetectAndDescribeSurf(grey, opt);   // grey: CV_8UC1
//   f.keypoints[i]  <->  f.descriptors.row(i)     // CV_32F, 64 (or 128 if extended) columns
// or DetectSurf() then DescribeSurf() when the keypoints come from elsewhere.
// Empty images and images smaller than the first filter give zero keypoints; a wrong type
// throws InputError. Single-threaded and deterministic: keypoints are ordered by response
// (strongest first), ties by octave, layer, y, x.
//
// Conventions:
//  - pixel (0, 0) is the centre of the top-left pixel (as pipeline/core/camera.h);
//  - responses on intensities 0..255, each box-filter response divided by the whole filter's
//    area, det = Dxx Dyy - (0.9 Dxy)^2. This is NOT OpenCV's scale (OpenCV normalizes each lobe
//    by its own area and sizes lobes differently): OpenCV thresholds do not carry over
//    (docs/features.md);
//  - filter sizes per the papers: octave o (0-based), layer l: L = 3 (2^(o+1) (l+1) + 1),
//    i.e. 9,15,21,27 | 15,27,39,51 | 27,51,75,99 | 51,99,147,195, sample step 2^o;
//  - scale s = 1.2 L / 9; `size` = L (OpenCV KeyPoint::size convention);
//  - angle in degrees [0, 360) in the image frame (x right, y down), as OpenCV.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/features/integral_image.h"

namespace vismap::features {

struct SurfOptions {
  double hessian_threshold = 100.0;  // on det(H_approx), OpenCV convention (see above)
  int octaves = 4;                   // 1..6
  int octave_layers = 2;             // layers searched per octave; each octave has layers + 2 filters
  bool upright = false;              // U-SURF: no orientation (angle 0)
  bool extended = false;             // 128-d descriptor (sums split by the sign of the other gradient)
  int max_keypoints = 0;             // keep the strongest N after detection (0: all)

  // False with *error naming the field when a value is unusable.
  bool Check(std::string* error) const;
  int descriptor_size() const { return extended ? 128 : 64; }
};

struct SurfKeypoint {
  float x = 0.f, y = 0.f;  // pixels
  float size = 0.f;        // interpolated filter side L
  float scale = 0.f;       // s = 1.2 L / 9
  float angle = 0.f;       // degrees [0, 360), 0 when upright
  float response = 0.f;    // det(H_approx) at the detected maximum
  int8_t laplacian = 1;    // sign of Dxx + Dyy (+1 or -1): bright/dark blob, matching prefilter
  int8_t octave = 0;
  int8_t layer = 0;
};

struct SurfFeatures {
  std::vector<SurfKeypoint> keypoints;
  cv::Mat descriptors;  // CV_32F, keypoints.size() x descriptor_size(), unit rows
};

// Box filter side of (octave, layer), both 0-based (the papers' table).
int SurfFilterSize(int octave, int layer);

// Fast-Hessian detector: box-filter Hessian determinant per layer, 3x3x3 non-maximum
// suppression, sub-pixel and sub-scale quadratic interpolation (Brown & Lowe 2002).
std::vector<SurfKeypoint> DetectSurf(const cv::Mat& grey, const SurfOptions& options);
std::vector<SurfKeypoint> DetectSurf(const IntegralImage& integral, const SurfOptions& options);

// Assigns orientation (unless options.upright) and computes descriptors, one row per
// keypoint. Samples falling outside the image contribute zero (no out-of-bounds reads).
cv::Mat DescribeSurf(const cv::Mat& grey, std::vector<SurfKeypoint>* keypoints,
                     const SurfOptions& options);
cv::Mat DescribeSurf(const IntegralImage& integral, std::vector<SurfKeypoint>* keypoints,
                     const SurfOptions& options);

SurfFeatures DetectAndDescribeSurf(const cv::Mat& grey, const SurfOptions& options);

// Building blocks, exposed for tests: box-filter second derivatives at pixel centre (x, y)
// for filter side L, each divided by L^2. The filter must fit inside the image.
struct HessianResponse {
  float dxx = 0.f, dyy = 0.f, dxy = 0.f;
  float det() const { return dxx * dyy - 0.81f * dxy * dxy; }
};
HessianResponse BoxHessian(const IntegralImage& integral, int x, int y, int filter_size);
// Haar wavelet responses (right minus left, bottom minus top) of side `size` (even) centred
// between pixels at (x, y): the box [x - size/2, x + size/2) x [y - size/2, y + size/2).
// Returns false (and zeros) when the box leaves the image.
bool HaarResponse(const IntegralImage& integral, int x, int y, int size, float* dx, float* dy);

}  // namespace vismap::features
