#include "pipeline/features/stereo_eval.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "pipeline/features/patch.h"

namespace vismap::features {
namespace {

StereoSide SurfSide(const SurfFeatures& f) {
  StereoSide side;
  for (const SurfKeypoint& k : f.keypoints) {
    side.points.emplace_back(k.x, k.y);
    side.laplacian.push_back(k.laplacian);
  }
  side.descriptors = f.descriptors;
  return side;
}

StereoSide PatchSide(const cv::Mat& image, const CornerOptions& options) {
  CornerOptions level0 = options;
  level0.pyramid_levels = 1;
  StereoSide side;
  for (const Corner& c : DetectCorners(image, level0)) {
    Patch p;
    if (!ExtractPatch(image, c.level_x, c.level_y, 8, &p)) continue;
    side.points.emplace_back(c.x, c.y);
    side.patches.push_back(std::move(p));
  }
  return side;
}

void CheckAgainstSgbm(const std::vector<StereoMatch>& matches, const StereoSide& left,
                      const cv::Mat& disparity16, double tolerance, ConstrainedStereoFigures* figures) {
  figures->matches = static_cast<int>(matches.size());
  for (const StereoMatch& m : matches) {
    const cv::Point2f& p = left.points[m.left];
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    if (x < 0 || y < 0 || x >= disparity16.cols || y >= disparity16.rows) continue;
    const int16_t d = disparity16.at<int16_t>(y, x);
    if (d <= 0) continue;  // SGBM has no (or an invalid) disparity here
    ++figures->checked;
    if (std::abs(m.disparity - d / 16.0) > tolerance) ++figures->sgbm_outliers;
  }
}

// Error of every match against the truth; `distorted_*` are the points as detected.
TruthStereoFigures CheckAgainstTruth(const std::vector<StereoMatch>& matches,
                                     const std::vector<cv::Point2f>& distorted_left,
                                     const std::vector<cv::Point2f>& distorted_right,
                                     const TrueRightPixel& truth, double outlier_px) {
  TruthStereoFigures figures;
  figures.matches = static_cast<int>(matches.size());
  std::vector<double> errors;
  for (const StereoMatch& m : matches) {
    const cv::Point2f& l = distorted_left[m.left];
    const std::optional<cv::Point2d> expected = truth(cv::Point2d(l.x, l.y));
    if (!expected) continue;
    const cv::Point2f& r = distorted_right[m.right];
    const double error = std::hypot(r.x - expected->x, r.y - expected->y);
    errors.push_back(error);
    if (error <= 1.0) ++figures.within_1px;
    if (error > outlier_px) ++figures.outliers;
  }
  figures.with_truth = static_cast<int>(errors.size());
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    figures.median_error = errors[errors.size() / 2];
  }
  return figures;
}

}  // namespace

CalibratedStereoEval EvaluateCalibratedStereo(const cv::Mat& left, const cv::Mat& right,
                                              const PinholeCamera& left_camera,
                                              const PinholeCamera& right_camera,
                                              const Rigid3d& right_from_left, const TrueRightPixel& truth,
                                              const CalibratedStereoEvalOptions& options) {
  CalibratedStereoEval eval;
  const StereoGeometry geometry =
      StereoGeometry::FromCalibration(left_camera.Ideal(), right_camera.Ideal(), right_from_left);
  // Matching runs on undistorted points; the truth is checked on the points as detected.
  auto undistorted = [](StereoSide side, const PinholeCamera& camera) {
    side.points = UndistortPixels(side.points, camera);
    return side;
  };
  const SurfFeatures fl = DetectAndDescribeSurf(left, options.surf);
  const SurfFeatures fr = DetectAndDescribeSurf(right, options.surf);
  eval.left_keypoints = static_cast<int>(fl.keypoints.size());
  eval.right_keypoints = static_cast<int>(fr.keypoints.size());
  const StereoSide sl = SurfSide(fl), sr = SurfSide(fr);
  StereoMatchOptions by_descriptor = options.stereo;
  by_descriptor.cost = StereoCost::kDescriptor;
  eval.surf = CheckAgainstTruth(
      MatchStereo(undistorted(sl, left_camera), undistorted(sr, right_camera), geometry, by_descriptor),
      sl.points, sr.points, truth, options.outlier_px);

  const StereoSide pl = PatchSide(left, options.corners), pr = PatchSide(right, options.corners);
  eval.left_corners = static_cast<int>(pl.points.size());
  eval.right_corners = static_cast<int>(pr.points.size());
  StereoMatchOptions by_patch = options.stereo;
  by_patch.cost = StereoCost::kPatch;
  eval.patch = CheckAgainstTruth(
      MatchStereo(undistorted(pl, left_camera), undistorted(pr, right_camera), geometry, by_patch), pl.points,
      pr.points, truth, options.outlier_px);
  return eval;
}

RectifiedStereoEval EvaluateRectifiedStereo(const cv::Mat& left, const cv::Mat& right,
                                            const RectifiedStereoEvalOptions& options) {
  RectifiedStereoEval eval;
  const SurfFeatures fl = DetectAndDescribeSurf(left, options.surf);
  const SurfFeatures fr = DetectAndDescribeSurf(right, options.surf);
  eval.left_keypoints = static_cast<int>(fl.keypoints.size());
  eval.right_keypoints = static_cast<int>(fr.keypoints.size());
  std::vector<int8_t> ll, lr;
  for (const SurfKeypoint& k : fl.keypoints) ll.push_back(k.laplacian);
  for (const SurfKeypoint& k : fr.keypoints) lr.push_back(k.laplacian);
  for (const DescriptorMatch& m :
       MatchDescriptors(fl.descriptors, fr.descriptors, options.unconstrained, &ll, &lr)) {
    const SurfKeypoint& a = fl.keypoints[m.query];
    const SurfKeypoint& b = fr.keypoints[m.train];
    const double dy = std::abs(a.y - b.y), d = a.x - b.x;
    ++eval.unconstrained_matches;
    if (dy <= 1.0) ++eval.unconstrained_within_1px;
    if (dy > 2.0 || d < 0.0) ++eval.unconstrained_outliers;
  }

  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, options.sgbm_disparities, 5, 8 * 25, 32 * 25, 1, 0,
                                                        10, 100, 2, cv::StereoSGBM::MODE_SGBM);
  cv::Mat disparity16;
  sgbm->compute(left, right, disparity16);

  const StereoGeometry rectified = StereoGeometry::Rectified();
  StereoMatchOptions by_descriptor = options.stereo;
  by_descriptor.cost = StereoCost::kDescriptor;
  const StereoSide sl = SurfSide(fl), sr = SurfSide(fr);
  CheckAgainstSgbm(MatchStereo(sl, sr, rectified, by_descriptor), sl, disparity16, options.sgbm_tolerance,
                   &eval.surf);

  StereoMatchOptions by_patch = options.stereo;
  by_patch.cost = StereoCost::kPatch;
  const StereoSide pl = PatchSide(left, options.corners), pr = PatchSide(right, options.corners);
  CheckAgainstSgbm(MatchStereo(pl, pr, rectified, by_patch), pl, disparity16, options.sgbm_tolerance,
                   &eval.patch);
  return eval;
}

}  // namespace vismap::features
