// Quality figures of stereo matching on a rectified pair (e.g. KITTI), where true matches
// lie on the same row:
//  - unconstrained SURF matching (ratio + mutual, no epipolar constraint): the fraction of
//    matches within 1 px of the epipolar line (row) measures the descriptor alone; a match
//    more than 2 px off the row or with a negative disparity is an outlier;
//  - epipolar-constrained matching (MatchStereo, by SURF descriptor and by 8x8 patch on
//    FAST corners): every match is on the line by construction, so its outliers are counted
//    against an independent dense reference, OpenCV's semi-global block matching (SGBM):
//    a match is an outlier when |d - d_SGBM| > 2 px where SGBM gives a disparity.
#pragma once

#include <opencv2/core.hpp>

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

}  // namespace vismap::features
