#include "pipeline/frontend/triangulation.h"

#include <gtest/gtest.h>

#include <random>

#include "pipeline/frontend/test_scene.h"

namespace vismap::frontend {
namespace {

TEST(Triangulation, LinearIsExactWithoutNoise) {
  std::mt19937 rng(11);
  const Rigid3d cam1_from_world(So3Exp(Eigen::Vector3d(0.1, -0.2, 0.05)), Eigen::Vector3d(0.3, 0.1, -0.2));
  const Rigid3d cam2_from_world(So3Exp(Eigen::Vector3d(-0.1, 0.1, 0.0)), Eigen::Vector3d(-0.5, 0.0, 0.1));
  for (const Eigen::Vector3d& p : testing::CorridorPoints(&rng, 50, 3.0, 15.0)) {
    const Eigen::Vector3d a = cam1_from_world * p, b = cam2_from_world * p;
    bool ok = false;
    const Eigen::Vector3d x = TriangulateLinear(cam1_from_world.ToMatrix3x4(), a.head<2>() / a.z(),
                                                cam2_from_world.ToMatrix3x4(), b.head<2>() / b.z(), &ok);
    ASSERT_TRUE(ok);
    EXPECT_LT((x - p).norm(), 1e-8 * p.norm());
  }
}

TEST(Triangulation, StereoWithDistortionAndNoiseRecoversDepth) {
  const StereoRig rig = testing::MakeRig(/*distorted=*/true);
  std::mt19937 rng(12);
  std::normal_distribution<double> noise(0.0, 0.3);
  TriangulationOptions options;
  int accepted = 0;
  double sum_rel_err = 0.0;
  double sum_expected = 0.0;
  for (const Eigen::Vector3d& p : testing::CorridorPoints(&rng, 300, 2.0, 8.0)) {
    const Eigen::Vector2d l = rig.left.Project(p), r = rig.right.Project(rig.right_from_left * p);
    if (!rig.left.InImage(l) || !rig.right.InImage(r)) continue;
    const Eigen::Vector2d nl(noise(rng), noise(rng)), nr(noise(rng), noise(rng));
    const StereoTriangulation t = TriangulateStereo(rig, l + nl, r + nr, options);
    if (!t.ok) continue;
    ++accepted;
    // Depth error of stereo grows as z^2 / (f b) per pixel of disparity error: 0.3 px noise
    // on both sides (sqrt(2) * 0.3 px disparity) gives sigma_z/z = z * 0.42 / 60 <= 6 % at 8 m.
    const double rel = (t.point_in_left - p).norm() / p.z();
    EXPECT_LT(rel, 5.0 * p.z() * 0.42 / 60.0) << p.transpose();
    sum_rel_err += rel;
    // First-order expectation: the error lies along the ray, |dp| = |dz| |p| / z, with
    // E|dz| = sqrt(2/pi) z^2 sigma_d / (f b) and sigma_d = sqrt(2) * 0.3 px.
    sum_expected += std::sqrt(2.0 / M_PI) * p.z() * std::sqrt(2.0) * 0.3 / 60.0 * p.norm() / p.z();
    EXPECT_LT(t.reprojection_px, options.max_reprojection_px);
  }
  EXPECT_GT(accepted, 100);
  // Within 20 % of the first-order prediction (the rest is sampling: ~250 points).
  EXPECT_LT(sum_rel_err / accepted, 1.2 * sum_expected / accepted);
  EXPECT_GT(sum_rel_err / accepted, 0.8 * sum_expected / accepted);
}

TEST(Triangulation, RefinementReducesReprojectionError) {
  const StereoRig rig = testing::MakeRig();
  const Eigen::Vector3d p(0.4, -0.3, 5.0);
  // One image wrong by 1.5 px: the linear solution splits the error unevenly; refinement makes
  // the two residuals equal in size (the ML solution for equal noise).
  const Eigen::Vector2d l = rig.left.Project(p) + Eigen::Vector2d(0.0, 1.5);
  const Eigen::Vector2d r = rig.right.Project(rig.right_from_left * p);
  const Rigid3d identity;
  bool ok = false;
  const Eigen::Vector2d xl = rig.left.PixelToNormalized(l), xr = rig.right.PixelToNormalized(r);
  const Eigen::Vector3d linear =
      TriangulateLinear(identity.ToMatrix3x4(), xl, rig.right_from_left.ToMatrix3x4(), xr, &ok);
  const Eigen::Vector3d refined =
      RefineTriangulation(identity, xl, 500.0, rig.right_from_left, xr, 500.0, linear, 10);
  auto cost = [&](const Eigen::Vector3d& x) {
    return (rig.left.Project(x) - l).squaredNorm() +
           (rig.right.Project(rig.right_from_left * x) - r).squaredNorm();
  };
  EXPECT_LE(cost(refined), cost(linear) + 1e-12);
  EXPECT_NEAR(cost(refined), 0.5 * 1.5 * 1.5, 1e-3);  // the error shared equally by both views
}

TEST(Triangulation, RejectsFarBehindAndMismatched) {
  const StereoRig rig = testing::MakeRig();
  TriangulationOptions options;
  // Zero disparity: at infinity or too little parallax.
  const Eigen::Vector2d c(300.0, 200.0);
  EXPECT_FALSE(TriangulateStereo(rig, c, c, options).ok);
  // Negative disparity: the point would lie behind the rig.
  EXPECT_FALSE(TriangulateStereo(rig, c, c + Eigen::Vector2d(5.0, 0.0), options).ok);
  // 100 m away: beyond max_depth_m (parallax 0.07 deg is also below the limit).
  const Eigen::Vector3d far(1.0, 0.0, 100.0);
  EXPECT_FALSE(
      TriangulateStereo(rig, rig.left.Project(far), rig.right.Project(rig.right_from_left * far), options)
          .ok);
  // Vertical mismatch of 6 px: the rays do not meet, the reprojection check fails.
  const Eigen::Vector3d p(0.0, 0.0, 4.0);
  const StereoTriangulation bad = TriangulateStereo(
      rig, rig.left.Project(p), rig.right.Project(rig.right_from_left * p) + Eigen::Vector2d(0, 6), options);
  EXPECT_FALSE(bad.ok);
  EXPECT_STREQ(bad.reject_reason, "reprojection error");
  // The same point without the mismatch is accepted at the right depth.
  const StereoTriangulation good =
      TriangulateStereo(rig, rig.left.Project(p), rig.right.Project(rig.right_from_left * p), options);
  ASSERT_TRUE(good.ok);
  EXPECT_NEAR(good.depth_m, 4.0, 1e-9);
}

}  // namespace
}  // namespace vismap::frontend
