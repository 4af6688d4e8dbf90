// Quality figures of stereo matching.
// On a rectified pair (e.g. KITTI), where true matches lie on the same row:
//  - unconstrained SURF matching (ratio + mutual, no epipolar constraint): the fraction of
//    matches within 1 px of the epipolar line (row) measures the descriptor alone; a match
//    more than 2 px off the row or with a negative disparity is an outlier;
//  - epipolar-constrained matching (MatchStereo, by SURF descriptor and by 8x8 patch on
//    FAST corners): every match is on the line by construction, so its outliers are counted
//    against an independent dense reference, OpenCV's semi-global block matching (SGBM):
//    a match is an outlier when |d - d_SGBM| > 2 px where SGBM gives a disparity.
//
// On a calibrated, distorted, unrectified pair whose truth is known (the synthetic world:
// the renderer's exact rays give the true right pixel of any left pixel), by SURF
// descriptor and by 8x8 patch on FAST corners, through MatchStereo's general
// (fundamental-matrix) path on undistorted points: the error of a match is the distance, in
// the distorted right image, between the matched right point and the true right pixel of
// its left point.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <optional>

#include "pipeline/core/camera.h"
#include "pipeline/core/geometry.h"
#include "pipeline/features/corners.h"
#include "pipeline/features/matching.h"
#include "pipeline/features/stereo_matching.h"
#include "pipeline/features/surf.h"

namespace vismap::features {

struct ConstrainedStereoFigures {
  int matches = 0;
  int checked = 0;        // matches where SGBM has a valid disparity
  int sgbm_outliers = 0;  // |d - d_SGBM| > 2 px among the checked
};

struct RectifiedStereoEval {
  int left_keypoints = 0, right_keypoints = 0;
  int unconstrained_matches = 0;
  int unconstrained_within_1px = 0;
  int unconstrained_outliers = 0;
  ConstrainedStereoFigures surf;   // MatchStereo by SURF descriptor
  ConstrainedStereoFigures patch;  // MatchStereo by ZMSSD on FAST corners (level 0)
};

struct RectifiedStereoEvalOptions {
  SurfOptions surf;
  MatchOptions unconstrained;
  StereoMatchOptions stereo;
  CornerOptions corners;
  int sgbm_disparities = 128;   // multiple of 16
  double sgbm_tolerance = 2.0;  // px
};

RectifiedStereoEval EvaluateRectifiedStereo(const cv::Mat& left, const cv::Mat& right,
                                            const RectifiedStereoEvalOptions& options);

struct TruthStereoFigures {
  int matches = 0;
  int with_truth = 0;         // matches whose left point has a true right pixel (visible in both)
  int within_1px = 0;         // error <= 1 px, among with_truth
  int outliers = 0;           // error > outlier_px, among with_truth
  double median_error = 0.0;  // px, among with_truth
};

struct CalibratedStereoEval {
  int left_keypoints = 0, right_keypoints = 0;
  int left_corners = 0, right_corners = 0;
  TruthStereoFigures surf;   // MatchStereo by SURF descriptor
  TruthStereoFigures patch;  // MatchStereo by ZMSSD on FAST corners (level 0)
};

struct CalibratedStereoEvalOptions {
  SurfOptions surf;
  StereoMatchOptions stereo;
  CornerOptions corners;
  double outlier_px = 3.0;
};

// The true right pixel (distorted) of a left pixel (distorted), or nothing when the point is
// not seen by the right camera (occluded, behind it or outside the image).
using TrueRightPixel = std::function<std::optional<cv::Point2d>(const cv::Point2d& left_pixel)>;

CalibratedStereoEval EvaluateCalibratedStereo(const cv::Mat& left, const cv::Mat& right,
                                              const PinholeCamera& left_camera,
                                              const PinholeCamera& right_camera,
                                              const Rigid3d& right_from_left, const TrueRightPixel& truth,
                                              const CalibratedStereoEvalOptions& options);

}  // namespace vismap::features
