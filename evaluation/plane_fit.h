// Plane fit of the estimated camera centres (thesis §6.1): the total-least-squares plane
// through the centroid whose normal is the direction of least variance (SVD of the centred
// points). With 2-D ground truth the estimate is expressed in plane coordinates (x, y in the
// plane, z along the normal) and then projected (z dropped).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vismap {

struct PlaneFit {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  // plane_from_world: rotation taking world coordinates to plane coordinates (z = normal).
  Eigen::Matrix3d plane_from_world = Eigen::Matrix3d::Identity();
  double mean_squared_distance = 0.0;  // planarity as the thesis reports it (§6.4: "0.041 m")
  double rms_distance = 0.0;
  double max_distance = 0.0;
};

// Needs >= 3 points (InputError). `up_hint`, when non-zero, chooses the normal's sign
// (normal · up_hint > 0) so that projected trajectories are not mirrored.
PlaneFit FitPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& up_hint);

}  // namespace vismap
