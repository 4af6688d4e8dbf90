#include "evaluation/trajectory.h"

#include "pipeline/core/errors.h"

namespace vismap {

Eigen::Quaterniond HeadingRotation(double heading) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
}

Trajectory ComposeBody(const Trajectory& estimate, const Rigid3d& est_from_body) {
  VISMAP_CHECK(!estimate.planar, estimate.source << ": a planar trajectory has no body offset to compose");
  Trajectory out = estimate;
  for (PoseSample& s : out.samples) {
    s.position += s.rotation * est_from_body.translation;
    s.rotation = (s.rotation * est_from_body.rotation).normalized();
  }
  return out;
}

double PathLength(const std::vector<Eigen::Vector3d>& positions) {
  double length = 0.0;
  for (size_t i = 1; i < positions.size(); ++i) length += (positions[i] - positions[i - 1]).norm();
  return length;
}

}  // namespace vismap
