// Odometry factors: the relative pose of two consecutive keyframes' left cameras as the wheel
// odometry measured it, weighted by a covariance from the odometry error model (the
// principled answer to §5.5's "how to model the uncertainty of the sensor"; the factor itself
// is frontend/relative_pose_cost.h).
//
// Covariance, in the robot frame of keyframe b (x forward, y left, z up), for a motion of
// d metres and |dtheta| radians of heading:
//   sigma_x = sigma_y = max(min_translation_sigma_m, translation_sigma_per_m * d)
//   sigma_yaw         = max(min_rotation_sigma_rad, rotation_sigma_per_m * d
//                                                   + rotation_sigma_per_rad * |dtheta|)
//   sigma_z = out_of_plane_sigma_m, sigma_roll = sigma_pitch = out_of_plane_sigma_rad
// (planar odometry measures nothing out of the plane). The factor's tangent error is that of
// a_from_b = measured * Exp(xi), expressed in the left camera b; we rotate the diagonal
// covariance D into it with R = left_from_robot (translation and rotation blocks alike,
// ignoring the lever arm's coupling): Sigma = R D R^T, so sqrt_information =
// blockdiag(D_t^-1/2 R^T, D_r^-1/2 R^T).
#pragma once

#include "pipeline/frontend/relative_pose_cost.h"
#include "pipeline/fusion/fusion_options.h"

namespace vismap::fusion {

frontend::Matrix6d OdometrySqrtInformation(const Rigid3d& left_a_from_left_b, const Rigid3d& robot_from_left,
                                           const OdometryNoiseOptions& noise);

}  // namespace vismap::fusion
