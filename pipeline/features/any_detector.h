// One entry point over every detector we offer, for tools that pick a detector by name
// (`vismap detect`, `vismap feature-eval`): SURF (ours), FAST/Harris corners with patches
// (ours, on OpenCV's FAST and Harris), and OpenCV's SIFT as the reference.
//
//   AnyDetectorConfig c;  c.detector = "surf";  c.threshold = 100;
//   GenericFeatures f = DetectAndDescribeAny(grey, c);
//
// Descriptors: SURF 64/128 floats; corners: the 8x8 patch (64 grey values, level of the
// corner); SIFT: OpenCV's 128 floats. Unset numbers (NaN / 0) take each detector's default.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vismap::features {

struct AnyDetectorConfig {
  std::string detector = "surf";  // surf | harris | fast | sift
  double threshold = std::numeric_limits<double>::quiet_NaN();  // SURF hessian, FAST t, Harris quality, SIFT contrast
  int octaves = 0;                // SURF octaves / corner pyramid levels (SIFT: ignored, OpenCV picks)
  int layers = 0;                 // SURF octave layers / SIFT layers per octave
  bool upright = false;           // SURF only
  bool extended = false;          // SURF only
  int max_keypoints = 0;          // keep the strongest N by response (0: all)
  std::string surf_geometry = "opencv";  // SURF only: opencv | papers (surf.h)
};

struct GenericKeypoint {
  float x = 0.f, y = 0.f;
  float size = 0.f;       // OpenCV KeyPoint::size convention (diameter-like)
  float angle = 0.f;      // degrees, 0 when none
  float response = 0.f;
  int laplacian = 0;      // +1 / -1 for SURF, 0 otherwise
  float scale = 0.f;      // characteristic scale for evaluation: SURF s, SIFT size / 2, corner 2^level
};

struct GenericFeatures {
  std::vector<GenericKeypoint> keypoints;
  cv::Mat descriptors;  // CV_32F, one row per keypoint
};

// InputError for an unknown detector name or bad values.
GenericFeatures DetectAndDescribeAny(const cv::Mat& grey, const AnyDetectorConfig& config);

}  // namespace vismap::features
