#include "pipeline/fusion/odometry_factors.h"

#include <gtest/gtest.h>

namespace vismap::fusion {
namespace {

// A forward-looking camera on the robot: optical z = robot x, optical x = robot -y, optical
// y = robot -z, 0.3 m ahead and 1 m up.
Rigid3d RobotFromLeft() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Rigid3d(r, Eigen::Vector3d(0.3, 0.0, 1.0));
}

// The weights land on the right axes: after 2 m straight ahead, an error of 1 cm along the
// robot's forward axis costs 1 cm / (1 % of 2 m) = 0.5 sigma, one along the robot's vertical
// 1 cm / 5 cm = 0.2 sigma, a heading error of 0.01 rad 0.01 / (0.005 * 2) = 1 sigma and a roll
// of 0.01 rad 0.01 / 0.02 = 0.5 sigma. A factor in the wrong frame (the camera's axes taken as
// the robot's) swaps these.
TEST(OdometryFactors, CovarianceFollowsTheErrorModelInTheRobotFrame) {
  const Rigid3d robot_from_left = RobotFromLeft();
  const Rigid3d left_from_robot = robot_from_left.Inverse();
  const Rigid3d robot_motion(Eigen::Matrix3d::Identity(), Eigen::Vector3d(2.0, 0.0, 0.0));
  const Rigid3d left_a_from_left_b = left_from_robot * robot_motion * robot_from_left;
  const OdometryNoiseOptions noise;
  const frontend::Matrix6d s = OdometrySqrtInformation(left_a_from_left_b, robot_from_left, noise);
  const Eigen::Matrix3d r = left_from_robot.rotation.toRotationMatrix();
  auto sigmas = [&](const Eigen::Vector3d& t_robot, const Eigen::Vector3d& r_robot) {
    frontend::Vector6d xi;
    xi << r * t_robot, r * r_robot;  // the error in the left camera's tangent
    return (s * xi).norm();
  };
  EXPECT_NEAR(sigmas({0.01, 0, 0}, {0, 0, 0}), 0.5, 1e-9);
  EXPECT_NEAR(sigmas({0, 0.01, 0}, {0, 0, 0}), 0.5, 1e-9);
  EXPECT_NEAR(sigmas({0, 0, 0.01}, {0, 0, 0}), 0.2, 1e-9);
  EXPECT_NEAR(sigmas({0, 0, 0}, {0, 0, 0.01}), 1.0, 1e-9);
  EXPECT_NEAR(sigmas({0, 0, 0}, {0.01, 0, 0}), 0.5, 1e-9);
  // Short motions hit the floors: 1 cm driven, sigma_xy = 2 mm.
  const Rigid3d small =
      left_from_robot * Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.01, 0, 0)) * robot_from_left;
  const frontend::Matrix6d s_small = OdometrySqrtInformation(small, robot_from_left, noise);
  frontend::Vector6d xi = frontend::Vector6d::Zero();
  xi.head<3>() = r * Eigen::Vector3d(0.002, 0, 0);
  EXPECT_NEAR((s_small * xi).norm(), 1.0, 1e-9);
  // A turn of 1 rad on the spot: heading sigma 1 % of it.
  const Rigid3d turn = left_from_robot *
                       Rigid3d(So3Exp(Eigen::Vector3d(0, 0, 1.0)), Eigen::Vector3d::Zero()) * robot_from_left;
  xi.setZero();
  xi.tail<3>() = r * Eigen::Vector3d(0, 0, 0.01);
  EXPECT_NEAR((OdometrySqrtInformation(turn, robot_from_left, noise) * xi).norm(), 1.0, 1e-9);
}

}  // namespace
}  // namespace vismap::fusion
