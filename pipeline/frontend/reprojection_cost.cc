#include "pipeline/frontend/reprojection_cost.h"

#include <Eigen/Geometry>

namespace vismap::frontend {

namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

}  // namespace

StereoReprojectionCost::StereoReprojectionCost(const Eigen::Vector2d& observed_ideal,
                                               const PinholeCamera& camera, bool right,
                                               const Rigid3d& right_from_left)
    : observed_ideal_(observed_ideal),
      fx_(camera.fx),
      fy_(camera.fy),
      cx_(camera.cx),
      cy_(camera.cy),
      right_(right),
      rotation_rl_(right_from_left.rotation.toRotationMatrix()),
      translation_rl_(right_from_left.translation) {}

bool StereoReprojectionCost::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  const Eigen::Map<const Eigen::Quaterniond> rotation(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> translation(parameters[0] + 4);
  const Eigen::Map<const Eigen::Vector3d> point_in_world(parameters[1]);
  const Eigen::Vector3d point_in_left = rotation * point_in_world + translation;
  const Eigen::Vector3d p =
      right_ ? Eigen::Vector3d(rotation_rl_ * point_in_left + translation_rl_) : point_in_left;
  residuals[0] = fx_ * p.x() / p.z() + cx_ - observed_ideal_.x();
  residuals[1] = fy_ * p.y() / p.z() + cy_ - observed_ideal_.y();
  if (jacobians == nullptr) return true;

  // d(residual)/d(point_in_left): the pinhole derivative [fx/Z 0 -fx X/Z^2; 0 fy/Z -fy Y/Z^2],
  // times R_rl for the right camera (p = R_rl p_left + t_rl).
  const double inv_z = 1.0 / p.z();
  Eigen::Matrix<double, 2, 3> d_proj;
  d_proj << fx_ * inv_z, 0.0, -fx_ * p.x() * inv_z * inv_z, 0.0, fy_ * inv_z, -fy_ * p.y() * inv_z * inv_z;
  const Eigen::Matrix<double, 2, 3> d_left =
      right_ ? Eigen::Matrix<double, 2, 3>(d_proj * rotation_rl_) : d_proj;

  if (jacobians[0] != nullptr) {
    // Row-major 2x7: [d/dq (2x4) | d/dt (2x3)].
    // f(u, w) = v + 2w (u x v) + 2 u x (u x v), v = point_in_world. With s = 2 u x v:
    //   df/dw = s,   df/du = -2w [v]x - [s]x - 2 [u]x [v]x;   d p_left / dt = I.
    const Eigen::Vector3d u = rotation.vec();
    const double w = rotation.w();
    const Eigen::Vector3d s = 2.0 * u.cross(point_in_world);
    const Eigen::Matrix3d skew_v = Skew(point_in_world);
    Eigen::Matrix<double, 3, 4> d_rotated;
    d_rotated.leftCols<3>() = -2.0 * w * skew_v - Skew(s) - 2.0 * Skew(u) * skew_v;
    d_rotated.col(3) = s;
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> d_pose(jacobians[0]);
    d_pose.leftCols<4>() = d_left * d_rotated;
    d_pose.rightCols<3>() = d_left;
  }
  if (jacobians[1] != nullptr) {
    // d/dv of the same formula: I + 2w [u]x + 2 [u]x^2, which is Eigen's toRotationMatrix() formula.
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> d_point(jacobians[1]);
    d_point = d_left * rotation.toRotationMatrix();
  }
  return true;
}

void StereoReprojectionCost::EvaluateTangent(const double* pose, const double* point, double* residual,
                                             double* pose_jacobian, double* point_jacobian) const {
  EvaluateTangent(Eigen::Map<const Eigen::Quaterniond>(pose).toRotationMatrix(), pose, point, residual,
                  pose_jacobian, point_jacobian);
}

void StereoReprojectionCost::EvaluateTangent(const Eigen::Matrix3d& r, const double* pose,
                                             const double* point, double* residual, double* pose_jacobian,
                                             double* point_jacobian) const {
  const Eigen::Map<const Eigen::Vector3d> translation(pose + 4);
  const Eigen::Map<const Eigen::Vector3d> point_in_world(point);
  const Eigen::Vector3d rotated = r * point_in_world;
  const Eigen::Vector3d point_in_left = rotated + translation;
  const Eigen::Vector3d p =
      right_ ? Eigen::Vector3d(rotation_rl_ * point_in_left + translation_rl_) : point_in_left;
  const double inv_z = 1.0 / p.z();
  residual[0] = fx_ * p.x() * inv_z + cx_ - observed_ideal_.x();
  residual[1] = fy_ * p.y() * inv_z + cy_ - observed_ideal_.y();
  if (pose_jacobian == nullptr && point_jacobian == nullptr) return;
  Eigen::Matrix<double, 2, 3> d_proj;
  d_proj << fx_ * inv_z, 0.0, -fx_ * p.x() * inv_z * inv_z, 0.0, fy_ * inv_z, -fy_ * p.y() * inv_z * inv_z;
  const Eigen::Matrix<double, 2, 3> d_left =
      right_ ? Eigen::Matrix<double, 2, 3>(d_proj * rotation_rl_) : d_proj;
  if (pose_jacobian != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> d_pose(pose_jacobian);
    d_pose.leftCols<3>() = -2.0 * d_left * Skew(rotated);
    d_pose.rightCols<3>() = d_left;
  }
  if (point_jacobian != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> d_point(point_jacobian);
    d_point = d_left * r;
  }
}

}  // namespace vismap::frontend
