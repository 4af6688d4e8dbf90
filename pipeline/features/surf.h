// SURF: Speeded-Up Robust Features, written here (Debian's OpenCV has no xfeatures2d).
// Bay, Tuytelaars, Van Gool, "SURF: Speeded Up Robust Features", ECCV 2006, and
// Bay, Ess, Tuytelaars, Van Gool, "Speeded-Up Robust Features (SURF)", CVIU 110(3), 2008.
//
// API note (for the front-end and stages):
//   SurfOptions opt;                              // 4 octaves, 2 layers (threshold: see below)
//   SurfFeatures f = DetectAndDescribeSurf(grey, opt);   // grey: CV_8UC1
//   f.keypoints[i]  <->  f.descriptors.row(i)     // CV_32F, 64 (or 128 if extended) columns
// or DetectSurf() then DescribeSurf() when the keypoints come from elsewhere.
// Empty images and images smaller than the first filter give zero keypoints; a wrong type
// throws InputError. Single-threaded and deterministic: keypoints are ordered by response
// (strongest first), ties by octave, layer, y, x.
//
// Two filter geometries (SurfOptions::geometry, docs/features.md "Two geometries"):
//
// kOpenCv (default): OpenCV 4.x contrib's SURF (xfeatures2d/src/surf.cpp), so its thresholds
// carry over: on img1.png of the four Oxford sets the keypoint counts equal OpenCV 4.6's
// exactly at thresholds 100 / 400 / 1000 (3 layers) and 400 (2 layers),
// tests/features_surf_opencv_counts_test.cc):
//  - responses on intensities 0..255; the box filters are the 9x9 pattern of the papers
//    scaled to side L with rounded lobe edges (round(L v / 9) for the pattern's coordinates
//    v, OpenCV's resizeHaarPattern), each lobe divided by its own area;
//  - filter sizes L = (9 + 6 l) 2^o for octave o and layer l (0-based), i.e.
//    9,15,21,27 | 18,30,42,54 | 36,60,84,108 | 72,120,168,216 with 2 layers (octave_layers + 2
//    filters an octave), sample step 2^o: each octave doubles the first one's sizes;
//  - sample cell c of an octave is centred at pixel step c + (step - 1) / 2 in every layer;
//    a maximum must have its cell index in [M, image_size / step - M) with
//    M = (L_above / 2) / step + 1 (integer division; L_above: the next layer's filter), and
//    its quadratic fit must move it by at most one cell in x, y and layer (else it is dropped).
// kPapers: the papers' table (Bay et al. 2008, Fig. 2/3), this code's detector before issue 11:
//  - sizes 3 (2^(o+1) (l+1) + 1): 9,15,21,27 | 15,27,39,51 | 27,51,75,99 | 51,99,147,195;
//  - Dxx's band 2 L/3 - 1 pixels across (5, 9, 13, 17 at L = 9..27; OpenCV's 5, 9, 11, 15),
//    Dxy's lobes L/3 squares beside the centre row and column; every box divided by L^2, and
//    det multiplied by 15.5, so that threshold 1550 finds the former default's keypoints
//    (former threshold 100); OpenCV's thresholds do not carry over (at OpenCV's 100 / 400 /
//    1000 on the Oxford img1: -14 to +13 % of OpenCV's counts on boat, bikes, leuven, +37 to
//    +58 % on graf);
//  - cell c centred at pixel step c; a fit moving a maximum by >= 1 cell is dropped.
// Both:
//  - pixel (0, 0) is the centre of the top-left pixel (as pipeline/core/camera.h);
//  - det = Dxx Dyy - (0.9 Dxy)^2 (CVIU 2008, Eq. 4); a maximum must exceed its 26 neighbours
//    in (x, y, layer) and the threshold;
//  - scale s = 1.2 L / 9; `size` = L interpolated between layers (OpenCV's KeyPoint::size,
//    which OpenCV rounds to an integer and we do not);
//  - angle in degrees [0, 360) in the image frame (x right, y down), as OpenCV.
// The default threshold is not OpenCV's 100 (see SurfOptions).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipeline/features/haar_response_map.h"
#include "pipeline/features/integral_image.h"

namespace vismap::features {

// The Fast-Hessian's filter sizes, lobes and response scale (see the top of this file).
enum class SurfGeometry { kOpenCv, kPapers };
// "opencv" / "papers": the names of the JSON option features.surf.geometry.
const char* SurfGeometryName(SurfGeometry geometry);

struct SurfOptions {
  // On det(H_approx), OpenCV's convention (see above). Not OpenCV's default 100: 1550 keeps
  // the keypoint counts of this detector's former default (100 on the whole-filter scale)
  // on the presets' frames: 47 icg frames 24,007 vs 24,074, 47 bicocca frames 17,446 vs
  // 17,503 (docs/features.md). OpenCV's 100 finds about 5x as many.
  double hessian_threshold = 1550.0;
  int octaves = 4;        // 1..6
  int octave_layers = 2;  // layers searched per octave; each octave has layers + 2 filters
  bool upright = false;   // U-SURF: no orientation (angle 0)
  bool extended = false;  // 128-d descriptor (sums split by the sign of the other gradient)
  int max_keypoints = 0;  // keep the strongest N after detection (0: all)
  // kOpenCv: OpenCV's counts and thresholds; kPapers: more repeatable under large viewpoint
  // and zoom changes at equal counts, less under blur (docs/features.md).
  SurfGeometry geometry = SurfGeometry::kOpenCv;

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

// Box filter side of (octave, layer), both 0-based: (9 + 6 layer) 2^octave (OpenCV's) or
// 3 (2^(octave+1) (layer+1) + 1) (the papers').
int SurfFilterSize(int octave, int layer, SurfGeometry geometry = SurfGeometry::kOpenCv);

// Fast-Hessian detector: box-filter Hessian determinant per layer, 3x3x3 non-maximum
// suppression, sub-pixel and sub-scale quadratic interpolation (Brown & Lowe 2002).
std::vector<SurfKeypoint> DetectSurf(const cv::Mat& grey, const SurfOptions& options);
std::vector<SurfKeypoint> DetectSurf(const IntegralImage& integral, const SurfOptions& options);

// Assigns orientation (unless options.upright) and computes descriptors, one row per
// keypoint. Samples falling outside the image contribute zero (no out-of-bounds reads).
cv::Mat DescribeSurf(const cv::Mat& grey, std::vector<SurfKeypoint>* keypoints, const SurfOptions& options);
cv::Mat DescribeSurf(const IntegralImage& integral, std::vector<SurfKeypoint>* keypoints,
                     const SurfOptions& options);
// The same, reading each Haar response of a size `maps` holds from its map (the same bits,
// faster where many keypoints share a scale: corner SURF).
cv::Mat DescribeSurf(const IntegralImage& integral, std::vector<SurfKeypoint>* keypoints,
                     const SurfOptions& options, const HaarResponseMaps* maps);

SurfFeatures DetectAndDescribeSurf(const cv::Mat& grey, const SurfOptions& options);

// Building blocks, exposed for tests. The lobes of the filter of side L (a multiple of 3,
// >= 9), relative to its top-left pixel: Dxx's lobes are columns [0, L/3), [L/3, 2L/3),
// [2L/3, L) (weights +1 -2 +1) over rows [band_begin, band_end); Dyy is its transpose; Dxy's
// four lobes are [mixed_begin, mixed_end) and [L - mixed_end, L - mixed_begin) on each axis
// (weights + - - +). At L = 9: band [2, 7), mixed [1, 4) in both geometries.
struct BoxFilterLobes {
  int band_begin = 0, band_end = 0;
  int mixed_begin = 0, mixed_end = 0;
  float inv_second_area = 0.f;  // weight of a Dxx (Dyy) lobe's sum: 1 / its area (papers: 1 / L^2)
  float inv_mixed_area = 0.f;   // weight of a Dxy lobe's sum: 1 / its area (papers: 1 / L^2)
};
BoxFilterLobes SurfFilterLobes(int filter_size, SurfGeometry geometry = SurfGeometry::kOpenCv);
// Box-filter second derivatives of the filter of side L covering [left, left + L) x
// [top, top + L) (centre (left + (L - 1) / 2, top + (L - 1) / 2)), each lobe's sum divided by
// that lobe's area (papers: by L^2). The filter must fit inside the image.
struct HessianResponse {
  float dxx = 0.f, dyy = 0.f, dxy = 0.f;
  float det() const { return dxx * dyy - 0.81f * dxy * dxy; }
};
HessianResponse BoxHessianAt(const IntegralImage& integral, int left, int top, int filter_size,
                             SurfGeometry geometry = SurfGeometry::kOpenCv);
// Haar wavelet responses (right minus left, bottom minus top) of side `size` (even) centred
// between pixels at (x, y): the box [x - size/2, x + size/2) x [y - size/2, y + size/2).
// Returns false (and zeros) when the box leaves the image.
bool HaarResponse(const IntegralImage& integral, int x, int y, int size, float* dx, float* dy);
// The Haar box sizes DescribeSurf reads for a keypoint of scale s: the descriptor's (2s, at 400
// samples) and the orientation's (4s, at 109 samples), each rounded to an even size >= 2.
int SurfDescriptorHaarSize(double scale);
int SurfOrientationHaarSize(double scale);
constexpr int kSurfDescriptorSamples = 400;
constexpr int kSurfOrientationSamples = 109;

}  // namespace vismap::features
