// One stereo frame as the tracker sees it: the two grey images as recorded (distorted; the
// camera model undistorts measurements) and their corners, with their SURF descriptors when
// the features stage computed them (§5.3: Harris keypoints described by SURF).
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
  // SURF descriptors at the corners when the features stage computed them (empty otherwise),
  // at scale corner_surf_scale x 2^level.
  cv::Mat corner_descriptors[2];
  double corner_surf_scale = 0.0;
};

}  // namespace vismap::frontend
