#include "evaluation/plane_fit.h"

#include <Eigen/SVD>

#include "pipeline/core/errors.h"

namespace vismap {

PlaneFit FitPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& up_hint) {
  if (points.size() < 3) throw InputError("plane fit needs at least 3 points, got " + std::to_string(points.size()));
  PlaneFit fit;
  for (const auto& p : points) fit.centroid += p;
  fit.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - fit.centroid) * (p - fit.centroid).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(scatter, Eigen::ComputeFullU);
  Eigen::Vector3d axis_x = svd.matrixU().col(0);  // largest spread
  Eigen::Vector3d normal = svd.matrixU().col(2);  // least spread
  if (up_hint.squaredNorm() > 0 && normal.dot(up_hint) < 0) normal = -normal;
  const Eigen::Vector3d axis_y = normal.cross(axis_x);  // right-handed: x, y, normal
  fit.normal = normal;
  fit.plane_from_world.row(0) = axis_x.transpose();
  fit.plane_from_world.row(1) = axis_y.transpose();
  fit.plane_from_world.row(2) = normal.transpose();
  double sum_sq = 0.0;
  for (const auto& p : points) {
    const double d = std::abs(normal.dot(p - fit.centroid));
    sum_sq += d * d;
    fit.max_distance = std::max(fit.max_distance, d);
  }
  fit.mean_squared_distance = sum_sq / static_cast<double>(points.size());
  fit.rms_distance = std::sqrt(fit.mean_squared_distance);
  return fit;
}

}  // namespace vismap
