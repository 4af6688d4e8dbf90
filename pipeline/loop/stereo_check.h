// What the right image adds to the localization of a single stereo pair (`vismap localize
// --right`): an independent check of the pose. The pose of a relocalization comes from the left
// image alone (P3P-RANSAC + Tukey against map points, relocalizer.h); a look-alike place or a
// wrong map can fit the left pixels, but not the depths the stereo pair measures. Each inlier
// keypoint is matched in the right image along its epipolar line (SURF, the map points' stereo
// options), triangulated (frontend/triangulation.h), and its measured disparity f b / z
// compared with the disparity of the map point it was matched to, seen from the localized pose.
//
//   StereoCheck c = CheckPoseWithStereo(rig, left_pixels, right_pixels, left_rows, right_rows,
//                                       map, relocalization, map_point_options, StereoCheckOptions());
//   c.passed: at least min_agreeing inliers with a stereo depth, and min_agreeing_fraction of
//   those, agree within max_disparity_error_px.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "pipeline/frontend/map.h"
#include "pipeline/frontend/tracker_options.h"
#include "pipeline/loop/relocalizer.h"

namespace vismap::loop {

struct StereoCheckOptions {
  // Disparity agreement: the epipolar band of the stereo matcher is 1.5 px and SURF keypoints at
  // corners are good to ~0.5 px in each image, so 2 px holds a correct match; a pose 10 % off in
  // depth shifts the disparity of a point 3 m away (26.8 px at the presets' f = 669 px,
  // b = 0.12 m) by 2.7 px.
  double max_disparity_error_px = 2.0;
  double min_agreeing_fraction = 0.5;
  int min_agreeing = 10;
};

struct StereoCheck {
  int with_depth = 0;  // inliers matched and triangulated in the right image
  int agreeing = 0;    // of those, within max_disparity_error_px
  double median_disparity_error_px = 0.0;
  bool passed = false;
};

// `left_pixels` / `left_rows` are the query's (the relocalization's keypoint indices refer to
// them); pixels distorted, rows unit SURF (CV_32F).
StereoCheck CheckPoseWithStereo(const frontend::StereoRig& rig,
                                const std::vector<Eigen::Vector2d>& left_pixels,
                                const std::vector<Eigen::Vector2d>& right_pixels, const cv::Mat& left_rows,
                                const cv::Mat& right_rows, const frontend::Map& map,
                                const Relocalization& relocalization,
                                const frontend::MapPointOptions& map_points,
                                const StereoCheckOptions& options);

}  // namespace vismap::loop
