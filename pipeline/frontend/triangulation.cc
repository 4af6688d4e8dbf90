#include "pipeline/frontend/triangulation.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace vismap::frontend {

Eigen::Vector3d TriangulateLinear(const Eigen::Matrix<double, 3, 4>& p1, const Eigen::Vector2d& x1,
                                  const Eigen::Matrix<double, 3, 4>& p2, const Eigen::Vector2d& x2,
                                  bool* ok) {
  // Eq. 3.8: rows P3^T u - P1^T and P3^T v - P2^T of both views.
  Eigen::Matrix4d a;
  a.row(0) = x1.x() * p1.row(2) - p1.row(0);
  a.row(1) = x1.y() * p1.row(2) - p1.row(1);
  a.row(2) = x2.x() * p2.row(2) - p2.row(0);
  a.row(3) = x2.y() * p2.row(2) - p2.row(1);
  for (int r = 0; r < 4; ++r) a.row(r).normalize();  // equal weight per equation
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d x = svd.matrixV().col(3);
  const bool finite = std::abs(x(3)) > 1e-12 * x.head<3>().norm();
  if (ok) *ok = finite;
  if (!finite) return Eigen::Vector3d::Zero();
  return x.head<3>() / x(3);
}

Eigen::Vector3d RefineTriangulation(const Rigid3d& cam1_from_world, const Eigen::Vector2d& x1, double f1,
                                    const Rigid3d& cam2_from_world, const Eigen::Vector2d& x2, double f2,
                                    const Eigen::Vector3d& initial_point, int iterations) {
  Eigen::Vector3d point = initial_point;
  const Rigid3d* poses[2] = {&cam1_from_world, &cam2_from_world};
  const Eigen::Vector2d* obs[2] = {&x1, &x2};
  const double focal[2] = {f1, f2};
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int v = 0; v < 2; ++v) {
      const Eigen::Vector3d pc = (*poses[v]) * point;
      if (pc.z() <= 1e-9) return point;
      const Eigen::Vector2d r = focal[v] * (pc.head<2>() / pc.z() - *obs[v]);
      Eigen::Matrix<double, 2, 3> d_proj;
      d_proj << 1.0 / pc.z(), 0.0, -pc.x() / (pc.z() * pc.z()), 0.0, 1.0 / pc.z(),
          -pc.y() / (pc.z() * pc.z());
      const Eigen::Matrix<double, 2, 3> j = focal[v] * d_proj * poses[v]->rotation.toRotationMatrix();
      h += j.transpose() * j;
      g += j.transpose() * r;
    }
    const Eigen::Vector3d step = h.ldlt().solve(-g);
    if (!step.allFinite()) break;
    point += step;
    if (step.norm() < 1e-10 * (1.0 + point.norm())) break;
  }
  return point;
}

bool TriangulationOptions::Check(std::string* error) const {
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m)) {
    *error = "triangulation: need 0 < min_depth_m < max_depth_m";
    return false;
  }
  if (!(min_parallax_deg >= 0.0) || !(max_reprojection_px > 0.0) || refine_iterations < 0) {
    *error = "triangulation: min_parallax_deg >= 0, max_reprojection_px > 0, refine_iterations >= 0";
    return false;
  }
  return true;
}

StereoTriangulation TriangulateStereo(const StereoRig& rig, const Eigen::Vector2d& pixel_left,
                                      const Eigen::Vector2d& pixel_right,
                                      const TriangulationOptions& options) {
  StereoTriangulation out;
  const Eigen::Vector2d x_left = rig.left.PixelToNormalized(pixel_left);
  const Eigen::Vector2d x_right = rig.right.PixelToNormalized(pixel_right);
  const Rigid3d identity;
  bool finite = false;
  Eigen::Vector3d point =
      TriangulateLinear(identity.ToMatrix3x4(), x_left, rig.right_from_left.ToMatrix3x4(), x_right, &finite);
  if (!finite) {
    out.reject_reason = "at infinity";
    return out;
  }
  point = RefineTriangulation(identity, x_left, rig.left.fx, rig.right_from_left, x_right, rig.right.fx,
                              point, options.refine_iterations);
  const Eigen::Vector3d in_right = rig.right_from_left * point;
  out.point_in_left = point;
  out.depth_m = point.z();
  if (point.z() < options.min_depth_m || in_right.z() < options.min_depth_m) {
    out.reject_reason = "behind or too close to a camera";
    return out;
  }
  if (point.z() > options.max_depth_m) {
    out.reject_reason = "too far";
    return out;
  }
  // Parallax: the angle between the rays from both camera centres to the point.
  const Eigen::Vector3d right_centre_in_left = rig.right_from_left.Inverse().translation;
  const Eigen::Vector3d ray_left = point.normalized();
  const Eigen::Vector3d ray_right = (point - right_centre_in_left).normalized();
  out.parallax_deg = std::acos(std::clamp(ray_left.dot(ray_right), -1.0, 1.0)) * 180.0 / M_PI;
  if (out.parallax_deg < options.min_parallax_deg) {
    out.reject_reason = "too little parallax";
    return out;
  }
  const double err_left = (rig.left.Project(point) - pixel_left).norm();
  const double err_right = (rig.right.Project(in_right) - pixel_right).norm();
  out.reprojection_px = std::max(err_left, err_right);
  if (!(out.reprojection_px <= options.max_reprojection_px)) {
    out.reject_reason = "reprojection error";
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace vismap::frontend
