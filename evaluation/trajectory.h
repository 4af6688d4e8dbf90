// A trajectory as the evaluator sees it: timestamped poses, either full 3-D
// (world_from_body rotation + position) or planar (x, y, heading θ about z).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pipeline/core/geometry.h"

namespace vismap {

struct PoseSample {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();                  // body centre in world
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();        // world_from_body
  double heading = 0.0;  // planar trajectories: θ [rad] about world z (unwrapped on read)
};

struct Trajectory {
  std::vector<PoseSample> samples;
  bool planar = false;  // true: only x, y, heading carry information (z = 0)
  std::string source;   // file it came from, for messages

  size_t size() const { return samples.size(); }
  bool empty() const { return samples.empty(); }
  double t_begin() const { return samples.front().t; }
  double t_end() const { return samples.back().t; }
};

// Rotation of a planar heading about z.
Eigen::Quaterniond HeadingRotation(double heading);
// The same motion seen from another point of the body: world_from_body(t) =
// world_from_est(t) * est_from_body (e.g. the left camera's poses moved to the robot centre with
// est_from_body = left_from_robot). Only for 3-D trajectories (VISMAP_CHECK).
Trajectory ComposeBody(const Trajectory& estimate, const Rigid3d& est_from_body);
// Path length: the sum of distances between consecutive positions.
double PathLength(const std::vector<Eigen::Vector3d>& positions);

}  // namespace vismap
