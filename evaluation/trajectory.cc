#include "evaluation/trajectory.h"

namespace vismap {

Eigen::Quaterniond HeadingRotation(double heading) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
}

double PathLength(const std::vector<Eigen::Vector3d>& positions) {
  double length = 0.0;
  for (size_t i = 1; i < positions.size(); ++i) length += (positions[i] - positions[i - 1]).norm();
  return length;
}

}  // namespace vismap
