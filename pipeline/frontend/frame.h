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
  // Threads the tracker may use for this frame's work that splits exactly: describing corners
  // itself (features stage without corner descriptors), the coarse pass's descriptor search.
  // The same bytes for any count. (Local BA solves on one: tracker.cc says why.)
  int threads = 1;
  // When image[1] is empty: loads the right image. The tracker reads it at keyframes only, so
  // a track stage reading cached features decodes one PNG a frame instead of two (issue 12).
  std::function<cv::Mat()> load_right_image;
  // When set and corners[1] is empty: detects the right corners in the right image, as the
  // features stage would have (features "right_camera": "keyframes"): keyframes only again.
  std::function<std::vector<features::Corner>(const cv::Mat& right)> detect_right_corners;
  // When set: the keyframe inputs being made ahead on another thread (keyframe_inputs_ahead.h).
  // WithRightImage calls it on its copy: it waits for them and moves in what the copy lacks.
  std::function<void(StereoFrame* copy)> take_keyframe_inputs;
};

// `frame` itself when its right image and corners are there (or cannot be made) and nothing is
// made ahead; otherwise a copy in `storage` (image headers shared) with what was made ahead taken
// in, then the right image loaded and its corners detected where they are still missing.
inline const StereoFrame& WithRightImage(const StereoFrame& frame, StereoFrame* storage) {
  const bool load = frame.image[1].empty() && frame.load_right_image;
  const bool detect = frame.corners[1].empty() && frame.detect_right_corners;
  if (!load && !detect && !frame.take_keyframe_inputs) return frame;
  *storage = frame;
  storage->take_keyframe_inputs = nullptr;
  if (frame.take_keyframe_inputs) frame.take_keyframe_inputs(storage);
  if (storage->image[1].empty() && frame.load_right_image) storage->image[1] = frame.load_right_image();
  if (storage->corners[1].empty() && frame.detect_right_corners && !storage->image[1].empty())
    storage->corners[1] = frame.detect_right_corners(storage->image[1]);
  return *storage;
}

}  // namespace vismap::frontend
