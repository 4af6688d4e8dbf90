#include "pipeline/frontend/coarse_pose.h"

#include <opencv2/calib3d.hpp>

namespace vismap::frontend {

bool CoarsePoseRansac(const PinholeCamera& camera, const std::vector<Correspondence2d3d>& matches,
                      const CoarsePoseOptions& options, Rigid3d* cam_from_world, std::vector<bool>* inlier) {
  inlier->assign(matches.size(), false);
  if (static_cast<int>(matches.size()) < std::max(4, options.min_inliers)) return false;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (const Correspondence2d3d& m : matches) {
    object.emplace_back(m.point_in_world.x(), m.point_in_world.y(), m.point_in_world.z());
    // Undistorted observations on the ideal pinhole, so OpenCV needs no distortion model.
    const Eigen::Vector2d ideal = camera.NormalizedToPixelIdeal(camera.PixelToNormalized(m.pixel));
    image.emplace_back(ideal.x(), ideal.y());
  }
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  cv::setRNGSeed(0x5eed);  // the RANSAC samples come from OpenCV's thread-local generator
  const bool ok =
      cv::solvePnPRansac(object, image, k, cv::noArray(), rvec, tvec, false, options.iterations,
                         static_cast<float>(options.threshold_px), 0.999, inliers, cv::SOLVEPNP_AP3P);
  if (!ok || static_cast<int>(inliers.size()) < options.min_inliers) return false;
  const Eigen::Vector3d omega(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (!omega.allFinite() || !t.allFinite()) return false;
  *cam_from_world = Rigid3d(So3Exp(omega), t);
  for (int i : inliers) (*inlier)[i] = true;
  return true;
}

}  // namespace vismap::frontend
