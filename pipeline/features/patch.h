// Image patches and the zero-mean sum of squared differences (thesis Eq. 3.7):
//   ZMSSD = sum_W ((I - mean(I)) - (J - mean(J)))^2,
// invariant to a brightness offset. A patch is the n x n (default 8 x 8, PTAM's size)
// neighbourhood of an integer pixel; for even n it spans [x - n/2, x + n/2) and likewise in y.
//
// API note:
//   Patch p;  if (ExtractPatch(level_image, x, y, 8, &p)) ...   // false near the border
//   float d = Zmssd(p, q);
//   PatchMatch m = SearchPatch(level_image, p, predicted_x, predicted_y, PatchSearchOptions());
//     // the best ZMSSD position within `radius` of the prediction (dense, or only at the
//     // given candidate pixels, e.g. FAST corners as PTAM), found when below the threshold.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace vismap::features {

struct Patch {
  int size = 0;               // side n
  std::vector<float> values;  // n * n, row-major; grey levels (integers 0-255)
  float mean = 0.f;
  bool empty() const { return size == 0; }
};

// False (and an empty patch) when the patch does not fit in the image or the image is not
// CV_8UC1 / empty.
bool ExtractPatch(const cv::Mat& grey, int x, int y, int size, Patch* patch);
// Whether ExtractPatch would succeed (without cutting the patch).
bool PatchFits(const cv::Mat& grey, int x, int y, int size);

// Eq. 3.7. Both patches must have the same size (VISMAP_CHECK).
float Zmssd(const Patch& a, const Patch& b);
// The same against the image patch at (x, y) without extracting it; +inf when it does not fit.
float ZmssdAt(const cv::Mat& grey, const Patch& templ, int x, int y);

struct PatchSearchOptions {
  int radius = 8;                  // search window half-side around the prediction, pixels
  double max_mean_zmssd = 400.0;   // accept when ZMSSD / n^2 is below this (RMS 20 grey levels)
};

struct PatchMatch {
  bool found = false;
  int x = 0, y = 0;        // best position (pixel of the image searched)
  float zmssd = 0.f;       // its ZMSSD (+inf when nothing could be compared)
};

// Dense search over every pixel within the radius (candidates == nullptr) or only at the
// candidate pixels within the radius (e.g. the level's corners). Ties keep the first in
// row-major / candidate order: deterministic.
PatchMatch SearchPatch(const cv::Mat& grey, const Patch& templ, double predicted_x, double predicted_y,
                       const PatchSearchOptions& options, const std::vector<cv::Point>* candidates = nullptr);

}  // namespace vismap::features
