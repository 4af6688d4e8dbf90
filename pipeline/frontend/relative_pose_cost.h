// The SE(3) relative-pose ("between") factor of two keyframes, for the bundle adjustments
// (local_ba.h): a measured a_from_b (e.g. wheel odometry between consecutive keyframes,
// thesis §5.5's "how to model the uncertainty" answered with a covariance instead of
// synthetic points) pulls the two keyframes' poses towards it.
//
// Parameters: the keyframes' left_from_world as local BA stores them (reprojection_cost.h):
// a unit quaternion q = (x, y, z, w) in Eigen's storage order, then the translation t.
//   a_from_b    = a_from_world * b_from_world^-1
//   error       = measured_a_from_b^-1 * a_from_b          (identity when they agree)
//   residual    = sqrt_information * Log(error)             (6-vector, tangent (rho, omega))
// Log is the SE(3) logarithm of Rigid3d::Log (geometry.h): omega the axis-angle of the
// rotation, rho = J_l(omega)^-1 t with the left Jacobian of SO(3) (Barfoot, "State Estimation
// for Robotics", Eq. 7.77 and its inverse, Eq. 7.78). sqrt_information is the upper
// Cholesky factor L^T of the inverse covariance of that tangent error, so that
// |residual|^2 = Log^T Sigma^-1 Log, the Mahalanobis distance.
//
// Derivatives are automatic (Ceres Jets; a handful of factors per window costs nothing next
// to thousands of reprojections) and checked against central differences along the pose
// manifold in relative_pose_cost_test.cc.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <memory>

#include "pipeline/core/geometry.h"

namespace vismap::frontend {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// A new cost with parameter blocks {a_from_world (7), b_from_world (7)} and 6 residuals.
std::unique_ptr<ceres::CostFunction> MakeRelativePoseCost(const Rigid3d& measured_a_from_b,
                                                          const Matrix6d& sqrt_information);

// The residual for given poses (what the cost evaluates, in double; for tests and summaries).
Vector6d RelativePoseResidual(const Rigid3d& a_from_world, const Rigid3d& b_from_world,
                              const Rigid3d& measured_a_from_b, const Matrix6d& sqrt_information);

// The square-root information of a diagonal covariance: translation standard deviation
// sigma_t [m] on each axis of rho, rotation sigma_r [rad] on each axis of omega.
Matrix6d SqrtInformationFromSigmas(double sigma_t_m, double sigma_r_rad);

}  // namespace vismap::frontend
