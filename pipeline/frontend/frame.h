// One stereo frame as the tracker sees it: the two grey images as recorded (distorted; the
// camera model undistorts measurements) and their corners. SURF descriptors are computed at
// the corners of keyframes only (§5.3: Harris keypoints described by SURF), by the builder.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "pipeline/features/corners.h"

namespace vismap::frontend {

struct StereoFrame {
  int index = 0;
  double timestamp = 0.0;
  cv::Mat image[2];                          // [kLeft], [kRight]: CV_8UC1
  std::vector<features::Corner> corners[2];  // level-0 pixel coordinates
};

}  // namespace vismap::frontend
