#include "pipeline/fusion/odometry_factors.h"

#include <algorithm>
#include <cmath>

namespace vismap::fusion {

frontend::Matrix6d OdometrySqrtInformation(const Rigid3d& left_a_from_left_b, const Rigid3d& robot_from_left,
                                           const OdometryNoiseOptions& noise) {
  // The motion in the robot frame: robot_a_from_robot_b.
  const Rigid3d robot_motion = robot_from_left * left_a_from_left_b * robot_from_left.Inverse();
  const double d = robot_motion.translation.head<2>().norm();
  const Eigen::Matrix3d r = robot_motion.rotation.toRotationMatrix();
  const double dtheta = std::abs(std::atan2(r(1, 0), r(0, 0)));
  const double sigma_xy = std::max(noise.min_translation_sigma_m, noise.translation_sigma_per_m * d);
  const double sigma_yaw = std::max(noise.min_rotation_sigma_rad,
                                    noise.rotation_sigma_per_m * d + noise.rotation_sigma_per_rad * dtheta);
  const Eigen::Vector3d inv_sigma_t(1.0 / sigma_xy, 1.0 / sigma_xy, 1.0 / noise.out_of_plane_sigma_m);
  const Eigen::Vector3d inv_sigma_r(1.0 / noise.out_of_plane_sigma_rad, 1.0 / noise.out_of_plane_sigma_rad,
                                    1.0 / sigma_yaw);
  // R^T = robot_from_left's rotation (R = left_from_robot).
  const Eigen::Matrix3d robot_from_left_rotation = robot_from_left.rotation.toRotationMatrix();
  frontend::Matrix6d s = frontend::Matrix6d::Zero();
  s.topLeftCorner<3, 3>() = inv_sigma_t.asDiagonal() * robot_from_left_rotation;
  s.bottomRightCorner<3, 3>() = inv_sigma_r.asDiagonal() * robot_from_left_rotation;
  return s;
}

}  // namespace vismap::fusion
