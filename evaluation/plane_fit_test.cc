#include "evaluation/plane_fit.h"

#include <random>

#include <gtest/gtest.h>

#include "evaluation/evaluate.h"
#include "evaluation/test_util.h"

namespace vismap {
namespace {

// Points on a tilted plane with known out-of-plane noise: normal and planarity recovered.
TEST(PlaneFit, RecoversTiltedPlaneAndPlanarity) {
  const Eigen::Vector3d normal = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> in_plane(-20.0, 20.0);
  std::normal_distribution<double> off(0.0, 0.1);
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d origin(5, 6, 7);
  for (int i = 0; i < 20000; ++i) pts.push_back(origin + in_plane(rng) * u + in_plane(rng) * v + off(rng) * normal);
  const PlaneFit fit = FitPlane(pts, Eigen::Vector3d::UnitZ());
  EXPECT_GT(fit.normal.dot(normal), 1.0 - 1e-5);
  EXPECT_NEAR(fit.mean_squared_distance, 0.01, 0.01 * 0.05);  // E[d^2] = 0.1^2
  EXPECT_LT((fit.centroid - origin).norm(), 0.1);
  // Orientation hint flips the normal.
  EXPECT_LT(FitPlane(pts, -Eigen::Vector3d::UnitZ()).normal.dot(normal), -0.99);
}

// A camera trajectory (optical frame: y down, z forward) driven on a tilted floor, evaluated
// against its 2-D ground truth with --plane-fit: exact, and not mirrored.
TEST(PlaneFit, ProjectedCameraTrajectoryMatchesPlanarGroundTruth) {
  const Trajectory gt = testing::PlanarPath(800, 5.0);
  // world_from_robot(planar) -> some arbitrary tilted world: world_from_floor.
  const Eigen::Matrix3d world_from_floor =
      (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY())).toRotationMatrix();
  Eigen::Matrix3d robot_from_cam;  // optical axes in the robot frame (x fwd, y left, z up)
  robot_from_cam << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Trajectory est;
  for (const auto& g : gt.samples) {
    PoseSample s;
    s.t = g.t;
    s.position = world_from_floor * g.position + Eigen::Vector3d(1, 2, 3);
    s.rotation = Eigen::Quaterniond(world_from_floor * g.rotation.toRotationMatrix() * robot_from_cam);
    est.samples.push_back(s);
  }
  EvaluateOptions o;
  o.plane_fit = true;
  o.align = AlignmentMode::kSe2;
  const EvaluationResult r = Evaluate(est, gt, o);
  ASSERT_TRUE(r.plane.has_value());
  EXPECT_LT(r.plane->mean_squared_distance, 1e-20);
  EXPECT_LT(r.ate.max, 1e-9);
  for (const Match& m : r.association.matches) EXPECT_NEAR(m.est.heading, m.gt.heading, 1e-9);
}

}  // namespace
}  // namespace vismap
