// Detector/descriptor evaluation on image pairs related by a homography (the Oxford affine
// sets): repeatability and matching score as Mikolajczyk et al. (IJCV 2005) and Mikolajczyk
// & Schmid (PAMI 2005) define them.
//
// Criterion (the standard overlap criterion, for circular regions): a keypoint's region is
// a circle of radius 3 x its scale; the region of image 1 is mapped by the homography's
// local affine approximation at the keypoint, taken as the circle of equal area; both are
// scaled so that the mapped reference region has radius 30 px; two regions correspond when
// the overlap error 1 - intersection / union is below 0.4.
//   repeatability  = one-to-one correspondences / min(n1, n2)
//   matching score = correct mutual nearest-neighbour descriptor matches / min(n1, n2)
// with n1, n2 the keypoints in the part of the scene both images see.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "pipeline/features/any_detector.h"

namespace vismap::features {

struct HomographyEvalOptions {
  double max_overlap_error = 0.4;
  double region_factor = 3.0;         // region radius = factor x scale
  double normalized_radius = 30.0;    // px, the reference region after normalization
};

struct HomographyEvalResult {
  int n1 = 0, n2 = 0;              // keypoints in the common part
  int correspondences = 0;         // one-to-one by overlap
  int matches = 0;                 // mutual nearest neighbours
  int correct_matches = 0;
  double repeatability = 0.0;      // [0, 1]
  double matching_score = 0.0;     // [0, 1]
};

// `image2_from_image1`: the homography mapping image-1 pixels to image-2 pixels.
HomographyEvalResult EvaluateHomographyPair(const GenericFeatures& f1, const cv::Size& size1,
                                            const GenericFeatures& f2, const cv::Size& size2,
                                            const Eigen::Matrix3d& image2_from_image1,
                                            const HomographyEvalOptions& options = HomographyEvalOptions());

// Overlap error 1 - |A n B| / |A u B| of two discs of radii r1, r2 with centres d apart.
double CircleOverlapError(double r1, double r2, double d);

}  // namespace vismap::features
