// Corners on an image pyramid, as PTAM and the thesis use them (§3.2.1, "Patch-based
// Descriptors"): FAST (Rosten & Drummond 2006) or Harris (Harris & Stephens 1988) on each
// level of a half-sampling pyramid, spread over the image by a grid (the strongest few per
// cell, after 3x3 non-maximum suppression).
//
// API note:
//   ImagePyramid pyr = BuildPyramid(grey, 4);            // level 0 = the image, 2x2 averaging
//   std::vector<Corner> c = DetectCorners(pyr, CornerOptions());
//   c[i].level_x, c[i].level_y: integer pixel on pyramid level c[i].level;
//   c[i].x, c[i].y: the same point in level-0 pixels ((v + 0.5) 2^level - 0.5).
// Output order: by level, then by cell (row-major), then by score (strongest first):
// deterministic. Empty images give no corners; a wrong image type throws InputError.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vismap::features {

struct ImagePyramid {
  std::vector<cv::Mat> levels;  // CV_8UC1; level k is 2^-k of level 0
  int size() const { return static_cast<int>(levels.size()); }
};
// Builds up to `levels` levels, stopping before a level would be smaller than 16x16.
ImagePyramid BuildPyramid(const cv::Mat& grey, int levels);

enum class CornerDetector { kFast, kHarris };

struct CornerOptions {
  CornerDetector detector = CornerDetector::kFast;
  int pyramid_levels = 4;          // PTAM's four levels
  int fast_threshold = 20;         // intensity difference of the FAST-9 segment test
  double harris_k = 0.04;          // det - k trace^2
  int harris_block = 3;            // window of the structure tensor
  double harris_quality = 0.01;    // keep responses above this fraction of the level's maximum
  int grid_cell = 32;              // grid cell side in level pixels
  int max_per_cell = 3;            // strongest corners kept per cell and level
  int border = 5;                  // ignore corners this close to the border (patch must fit)

  bool Check(std::string* error) const;
};

struct Corner {
  float x = 0.f, y = 0.f;  // level-0 pixels
  int level_x = 0, level_y = 0;
  int level = 0;
  float score = 0.f;       // FAST score or Harris response
};

std::vector<Corner> DetectCorners(const ImagePyramid& pyramid, const CornerOptions& options);
// Convenience: builds the pyramid of options.pyramid_levels levels first.
std::vector<Corner> DetectCorners(const cv::Mat& grey, const CornerOptions& options);

}  // namespace vismap::features
