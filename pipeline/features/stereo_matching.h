// Stereo matching of a calibrated pair along the epipolar line (thesis §5.2-5.3: new map
// points are matched in the stereo image by SURF, or by patches in Stereo PTAM).
//
// Points must be undistorted first (UndistortPixels maps distorted pixels to the ideal
// pinhole of the same intrinsics; a rectified dataset such as KITTI needs nothing).
//  - rectified: a right candidate lies within `epipolar_band` rows of the left point and its
//    disparity x_left - x_right is in [min_disparity, max_disparity];
//  - general: within `epipolar_band` pixels of the epipolar line F x_left in the right image,
//    with |x_left - x_right| <= max_disparity (F from the calibration, Hartley & Zisserman
//    Eq. 9.2: F = K_r^-T [t]x R K_l^-1 for right_from_left = (R, t)).
// Among the candidates the best by descriptor distance (ratio test on the two best) or by
// ZMSSD (Eq. 3.7) wins; a right point claimed by several left points goes to the best one.
//
// API note:
//   StereoSide left, right;   // points (+ descriptors/laplacian or patches), same order
//   StereoGeometry g = StereoGeometry::Rectified();  // or ::FromCalibration(...)
//   std::vector<StereoMatch> m = MatchStereo(left, right, g, StereoMatchOptions());
// Output ordered by left index: deterministic.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "pipeline/core/camera.h"
#include "pipeline/core/geometry.h"
#include "pipeline/features/patch.h"

namespace vismap::features {

struct StereoGeometry {
  bool rectified = true;
  Eigen::Matrix3d fundamental = Eigen::Matrix3d::Zero();  // x_right^T F x_left = 0 (ideal pixels)

  static StereoGeometry Rectified();
  // From the ideal (undistorted) intrinsics of both cameras and the stereo extrinsic.
  static StereoGeometry FromCalibration(const PinholeCamera& left, const PinholeCamera& right,
                                        const Rigid3d& right_from_left);
  // Distance (pixels) of the right point to the epipolar line of the left point.
  double EpipolarDistance(const cv::Point2f& left, const cv::Point2f& right) const;
  // The same in two steps, so that a search computes each left point's line once: the line
  // F (x, y, 1) and its normal's length (0 for a degenerate line: every distance infinite).
  struct Line {
    Eigen::Vector3d coefficients = Eigen::Vector3d::Zero();
    double norm = 0.0;
    float left_y = 0.f;  // rectified: the line is y = left_y
  };
  Line EpipolarLine(const cv::Point2f& left) const;
  double Distance(const Line& line, const cv::Point2f& right) const;
};

enum class StereoCost { kDescriptor, kPatch };

struct StereoMatchOptions {
  StereoCost cost = StereoCost::kDescriptor;
  double epipolar_band = 1.5;       // pixels
  double min_disparity = 0.0;       // rectified: x_left - x_right >= this
  double max_disparity = 250.0;     // pixels
  double ratio = 0.8;               // descriptor: d1 / d2 below this (>= 1 disables)
  double max_descriptor_distance = 0.5;  // descriptor: d1 below this (unit-length SURF)
  bool laplacian = true;            // descriptor: same Laplacian sign only
  double max_mean_zmssd = 400.0;    // patch: ZMSSD / n^2 below this

  bool Check(std::string* error) const;
};

struct StereoSide {
  std::vector<cv::Point2f> points;   // undistorted pixels
  cv::Mat descriptors;               // CV_32F rows (kDescriptor)
  std::vector<int8_t> laplacian;     // per point, optional (kDescriptor)
  std::vector<Patch> patches;        // per point (kPatch); empty patches never match
};

struct StereoMatch {
  int left = -1, right = -1;
  float cost = 0.f;                // descriptor distance or ZMSSD
  float disparity = 0.f;           // x_left - x_right
  float epipolar_distance = 0.f;   // pixels
};

std::vector<StereoMatch> MatchStereo(const StereoSide& left, const StereoSide& right,
                                     const StereoGeometry& geometry, const StereoMatchOptions& options);

// Distorted pixels -> pixels of the ideal pinhole camera (camera.Ideal()).
std::vector<cv::Point2f> UndistortPixels(const std::vector<cv::Point2f>& pixels, const PinholeCamera& camera);

}  // namespace vismap::features
