// One stereo frame as the tracker sees it: the two grey images as recorded (distorted; the
// camera model undistorts measurements) and their corners, with their SURF descriptors when
// the features stage computed them (§5.3: Harris keypoints described by SURF).
#pragma once

#include <functional>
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
  // at scale corner_surf_scale x 2^level. Mutable: DescribeCorners (map_builder.h) keeps what it
  // computes here, so a frame's corners are described once (coarse pass, keyframe, loops).
  mutable cv::Mat corner_descriptors[2];
  mutable double corner_surf_scale = 0.0;
  bool corner_surf_upright = false;  // the features' "corner_surf_upright": how missing ones are made
  // Threads the tracker may use to describe corners itself (features stage without corner
  // descriptors): the same bytes for any count.
  int describe_threads = 1;
  // When image[1] is empty: loads the right image. The tracker reads it at keyframes only, so
  // a track stage reading cached features decodes one PNG a frame instead of two (issue 12).
  std::function<cv::Mat()> load_right_image;
};

// `frame` itself when its right image is there (or cannot be loaded); otherwise a copy in
// `storage` (image headers shared) with the right image loaded.
inline const StereoFrame& WithRightImage(const StereoFrame& frame, StereoFrame* storage) {
  if (!frame.image[1].empty() || !frame.load_right_image) return frame;
  *storage = frame;
  storage->image[1] = frame.load_right_image();
  return *storage;
}

}  // namespace vismap::frontend
