#include "pipeline/loop/stereo_check.h"

#include <algorithm>
#include <cmath>

#include "pipeline/features/stereo_matching.h"
#include "pipeline/frontend/triangulation.h"

namespace vismap::loop {

StereoCheck CheckPoseWithStereo(const frontend::StereoRig& rig,
                                const std::vector<Eigen::Vector2d>& left_pixels,
                                const std::vector<Eigen::Vector2d>& right_pixels, const cv::Mat& left_rows,
                                const cv::Mat& right_rows, const frontend::Map& map,
                                const Relocalization& relocalization,
                                const frontend::MapPointOptions& map_points,
                                const StereoCheckOptions& options) {
  StereoCheck out;
  if (!relocalization.localized || right_pixels.empty() ||
      right_rows.rows != static_cast<int>(right_pixels.size()))
    return out;
  // Left side: the inlier keypoints only, in the relocalization's order.
  features::StereoSide left, right;
  std::vector<cv::Point2f> left_px, right_px;
  left.descriptors.create(static_cast<int>(relocalization.inlier_matches.size()), left_rows.cols, CV_32F);
  for (size_t i = 0; i < relocalization.inlier_matches.size(); ++i) {
    const int k = relocalization.inlier_matches[i].first;
    left_px.emplace_back(left_pixels[k].x(), left_pixels[k].y());
    left_rows.row(k).copyTo(left.descriptors.row(static_cast<int>(i)));
  }
  for (const Eigen::Vector2d& p : right_pixels) right_px.emplace_back(p.x(), p.y());
  left.points = features::UndistortPixels(left_px, rig.left);
  right.points = features::UndistortPixels(right_px, rig.right);
  right.descriptors = right_rows;
  features::StereoMatchOptions stereo = map_points.stereo;
  stereo.cost = features::StereoCost::kDescriptor;
  stereo.laplacian = false;  // descriptors at corners carry no Laplacian sign
  const features::StereoGeometry geometry =
      features::StereoGeometry::FromCalibration(rig.left.Ideal(), rig.right.Ideal(), rig.right_from_left);
  const double f_times_b = rig.left.fx * rig.baseline();
  const Rigid3d cam_from_world = relocalization.world_from_left.Inverse();
  std::vector<double> errors;
  for (const features::StereoMatch& m : features::MatchStereo(left, right, geometry, stereo)) {
    const auto& [k, point] = relocalization.inlier_matches[m.left];
    const frontend::StereoTriangulation t =
        frontend::TriangulateStereo(rig, left_pixels[k], right_pixels[m.right], map_points.triangulation);
    const double map_depth = (cam_from_world * map.point(point).position_in_world).z();
    if (!t.ok || !(map_depth > 0.0)) continue;
    errors.push_back(std::abs(f_times_b / t.depth_m - f_times_b / map_depth));
  }
  out.with_depth = static_cast<int>(errors.size());
  for (double e : errors) out.agreeing += e <= options.max_disparity_error_px;
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    out.median_disparity_error_px = errors[errors.size() / 2];
  }
  out.passed = out.agreeing >= options.min_agreeing &&
               out.agreeing >= options.min_agreeing_fraction * static_cast<double>(out.with_depth);
  return out;
}

}  // namespace vismap::loop
