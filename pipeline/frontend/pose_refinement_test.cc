#include "pipeline/frontend/pose_refinement.h"

#include <gtest/gtest.h>

#include <random>

#include "pipeline/frontend/test_scene.h"
#include "pipeline/frontend/tracking_quality.h"

namespace vismap::frontend {
namespace {

TEST(PoseRefinement, AnalyticJacobianMatchesNumeric) {
  std::mt19937 rng(21);
  const PinholeCamera cam = testing::MakeRig().left;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d p(2.0 * u(rng), 1.5 * u(rng), 4.0 + 2.0 * u(rng));
    const Eigen::Matrix<double, 2, 6> analytic = ProjectionJacobian(cam.fx, cam.fy, p);
    Eigen::Matrix<double, 2, 6> numeric;
    const double h = 1e-6;
    for (int d = 0; d < 6; ++d) {
      Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
      xi(d) = h;
      const Eigen::Vector2d plus = cam.ProjectIdeal(Rigid3d::Exp(xi) * p);
      const Eigen::Vector2d minus = cam.ProjectIdeal(Rigid3d::Exp(-xi) * p);
      numeric.col(d) = (plus - minus) / (2.0 * h);
    }
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + analytic.cwiseAbs().maxCoeff()))
        << "analytic\n"
        << analytic << "\nnumeric\n"
        << numeric;
  }
}

struct Scene {
  std::vector<Correspondence2d3d> matches;
  std::vector<bool> is_outlier;
};

Scene MakeScene(const PinholeCamera& cam, const Rigid3d& cam_from_world, int n, double noise_px,
                double outlier_fraction, std::mt19937* rng) {
  Scene s;
  std::normal_distribution<double> noise(0.0, noise_px);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Rigid3d world_from_cam = cam_from_world.Inverse();
  for (const Eigen::Vector3d& p_cam : testing::CorridorPoints(rng, 4 * n, 1.0, 20.0)) {
    if (static_cast<int>(s.matches.size()) == n) break;
    const Eigen::Vector2d px = cam.Project(p_cam);
    if (!cam.InImage(px, 5.0)) continue;
    const bool outlier = u(*rng) < outlier_fraction;
    Eigen::Vector2d measured = px + Eigen::Vector2d(noise(*rng), noise(*rng));
    // Outliers: a wrong association 15-60 px away (what a bad ZMSSD match looks like).
    if (outlier) {
      const double angle = 2.0 * M_PI * u(*rng);
      measured += (15.0 + 45.0 * u(*rng)) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    s.matches.push_back({world_from_cam * p_cam, measured});
    s.is_outlier.push_back(outlier);
  }
  return s;
}

TEST(PoseRefinement, RecoversPoseDespiteNoiseAndOutliers) {
  std::mt19937 rng(22);
  const PinholeCamera cam = testing::MakeRig(/*distorted=*/true).left;
  const Rigid3d truth(So3Exp(Eigen::Vector3d(0.05, 0.4, -0.02)), Eigen::Vector3d(0.2, -0.1, 1.5));
  const Scene scene = MakeScene(cam, truth, 200, 0.5, 0.2, &rng);
  ASSERT_EQ(scene.matches.size(), 200u);
  // Start 8 cm and ~2 degrees off, what the motion model leaves after a sharp turn.
  Rigid3d estimate = Rigid3d::Exp(testing::RandomTwist(&rng, 0.05, 0.02)) * truth;
  const PoseRefinementSummary summary = RefinePose(cam, scene.matches, PoseRefinementOptions(), &estimate);
  ASSERT_TRUE(summary.success);
  EXPECT_LE(summary.iterations, 10);
  const Rigid3d error = estimate * truth.Inverse();
  EXPECT_LT(error.translation.norm(), 0.01);
  EXPECT_LT(RotationAngle(error.rotation.toRotationMatrix()) * 180.0 / M_PI, 0.1);
  // Sigma estimates the 0.5 px noise per axis: the 2-D norm's median is 1.18 sigma, which
  // Eq. 3.27 scales by 1.4826 -> about 0.87 px.
  EXPECT_GT(summary.sigma_px, 0.6);
  EXPECT_LT(summary.sigma_px, 1.2);
  int missed_outliers = 0, rejected_inliers = 0, outliers = 0;
  for (size_t i = 0; i < scene.matches.size(); ++i) {
    outliers += scene.is_outlier[i];
    missed_outliers += scene.is_outlier[i] && summary.inlier[i];
    rejected_inliers += !scene.is_outlier[i] && !summary.inlier[i];
  }
  EXPECT_GT(outliers, 20);
  EXPECT_EQ(missed_outliers, 0);   // 15 px and more is far beyond k ~ 4 px
  EXPECT_LE(rejected_inliers, 2);  // Gaussian tail past 4.7 sigma-of-Eq.-3.27
  EXPECT_EQ(summary.num_inliers, 200 - outliers - rejected_inliers);
}

TEST(PoseRefinement, TooFewPointsFailsAndLeavesPoseUnchanged) {
  std::mt19937 rng(23);
  const PinholeCamera cam = testing::MakeRig().left;
  const Rigid3d truth;
  const Scene scene = MakeScene(cam, truth, 4, 0.5, 0.0, &rng);
  Rigid3d estimate(So3Exp(Eigen::Vector3d(0.0, 0.1, 0.0)), Eigen::Vector3d(0.1, 0.0, 0.0));
  const Rigid3d before = estimate;
  EXPECT_FALSE(RefinePose(cam, scene.matches, PoseRefinementOptions(), &estimate).success);
  EXPECT_EQ(estimate.translation, before.translation);
}

TEST(PoseRefinement, AllGarbageIsNotReportedAsSuccess) {
  std::mt19937 rng(24);
  const PinholeCamera cam = testing::MakeRig().left;
  std::uniform_real_distribution<double> ux(0.0, 639.0), uy(0.0, 479.0);
  Scene scene = MakeScene(cam, Rigid3d(), 100, 0.5, 0.0, &rng);
  for (auto& m : scene.matches) m.pixel = Eigen::Vector2d(ux(rng), uy(rng));  // no true match at all
  Rigid3d estimate;
  const PoseRefinementSummary summary = RefinePose(cam, scene.matches, PoseRefinementOptions(), &estimate);
  EXPECT_FALSE(summary.success);
  EXPECT_GT(summary.sigma_px, 3.0);
  const TrackingQuality quality =
      AssessTracking(100, summary.success ? summary.num_inliers : 0, TrackingQualityOptions());
  EXPECT_EQ(quality, TrackingQuality::kLost);
}

TEST(TrackingQuality, Thresholds) {
  const TrackingQualityOptions o;
  EXPECT_EQ(AssessTracking(200, 150, o), TrackingQuality::kGood);
  EXPECT_EQ(AssessTracking(200, 30, o), TrackingQuality::kPoor);   // below min_inliers_good
  EXPECT_EQ(AssessTracking(1000, 50, o), TrackingQuality::kLost);  // 5 % < min_ratio_tracked
  EXPECT_EQ(AssessTracking(20, 11, o), TrackingQuality::kLost);    // below min_inliers_tracked
  EXPECT_EQ(AssessTracking(0, 0, o), TrackingQuality::kLost);
  std::string error;
  EXPECT_TRUE(o.Check(&error));
  TrackingQualityOptions bad;
  bad.min_ratio_good = 0.05;
  EXPECT_FALSE(bad.Check(&error));
}

}  // namespace
}  // namespace vismap::frontend
