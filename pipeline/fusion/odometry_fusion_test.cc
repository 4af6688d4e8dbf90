#include "pipeline/fusion/odometry_fusion.h"

#include <gtest/gtest.h>

#include "pipeline/frontend/test_scene.h"
#include "pipeline/fusion/test_calibration.h"

namespace vismap::fusion {
namespace {

StereoCalibration Calibration() { return testing::ForwardCamera(Eigen::Vector3d(0.2, 0.0, 0.8)); }

// 0.5 m/s straight ahead from t = 0 to t = 10 s.
OdometryTrack Straight() {
  std::vector<OdometrySample> samples;
  for (int i = 0; i <= 100; ++i) samples.push_back({0.1 * i, 0.05 * i, 0.0, 0.0});
  return OdometryTrack(samples, Calibration());
}

FusionOptions Enabled() {
  FusionOptions o;
  o.enabled = true;
  o.min_visual_inliers = 30;
  return o;
}

TEST(OdometryFusion, FallbackBelowTheThresholdShiftsTheLastPoseByOdometry) {
  OdometryFusion fusion(Enabled(), Straight());
  const Rigid3d last(So3Exp(Eigen::Vector3d(0, 0.3, 0)), Eigen::Vector3d(1, 2, 3));
  Rigid3d pose;
  EXPECT_FALSE(fusion.Fallback(1.0, last, 2.0, 30, &pose));  // enough visual inliers
  ASSERT_TRUE(fusion.Fallback(1.0, last, 2.0, 29, &pose));
  // 0.5 m along the camera's optical axis, in the world through the last pose.
  EXPECT_LT((pose.translation - (last * Eigen::Vector3d(0, 0, 0.5))).norm(), 1e-12);
  EXPECT_LT(RotationAngle((pose.rotation.inverse() * last.rotation).toRotationMatrix()), 1e-12);
  EXPECT_FALSE(fusion.Fallback(9.0, last, 11.0, 0, &pose));  // beyond the odometry: vision only
  EXPECT_EQ(fusion.summary().frames_on_odometry, 1);
}

TEST(OdometryFusion, PredictionFromOdometryOrLeftToTheVelocityModel) {
  const Rigid3d last;
  Rigid3d predicted(Eigen::Matrix3d::Identity(), Eigen::Vector3d(9, 9, 9));
  FusionOptions velocity = Enabled();
  velocity.prediction = "velocity";
  OdometryFusion by_velocity(velocity, Straight());
  by_velocity.Predict(1.0, last, 1.2, &predicted);
  EXPECT_EQ(predicted.translation, Eigen::Vector3d(9, 9, 9));
  OdometryFusion by_odometry(Enabled(), Straight());
  by_odometry.Predict(1.0, last, 1.2, &predicted);
  EXPECT_LT((predicted.translation - Eigen::Vector3d(0, 0, 0.1)).norm(), 1e-12);
}

// Consecutive keyframes get a factor measuring the odometry's relative pose; a keyframe
// with no real points is weak and gets synthetic points linking it to the previous one.
TEST(OdometryFusion, FactorsBetweenConsecutiveKeyframesAndSyntheticPointsForWeakOnes) {
  FusionOptions options = Enabled();
  options.odometry_factors = true;
  options.synthetic_points.enabled = true;
  OdometryFusion fusion(options, Straight());
  frontend::Map map(frontend::testing::MakeRig());
  std::vector<frontend::KeyframeId> k;
  for (int i = 0; i < 3; ++i) {
    frontend::Keyframe kf;
    kf.timestamp = 1.0 + i;
    kf.world_from_left = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.5 * i));
    k.push_back(map.AddKeyframe(kf));
    fusion.OnKeyframe(k.back(), &map);
  }
  ASSERT_EQ(fusion.factors().size(), 2u);
  EXPECT_EQ(fusion.factors()[0].a, k[0]);
  EXPECT_EQ(fusion.factors()[0].b, k[1]);
  EXPECT_LT((fusion.factors()[1].a_from_b.translation - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-12);
  // No keyframe has a real point: all weak; the first has no earlier keyframe to link to.
  EXPECT_EQ(fusion.summary().weak_keyframes, 3);
  EXPECT_GT(fusion.summary().synthetic_points, 0);
  for (const auto& [id, p] : map.points()) {
    EXPECT_TRUE(p.synthetic);
    EXPECT_NE(p.source_keyframe, k[0]);
  }
  // Only factors touching the window's free keyframes go to a local BA.
  frontend::LocalBaConfig config;
  config.free_keyframes = {k[2]};
  fusion.AddFactors(map, &config);
  ASSERT_EQ(config.relative_pose_factors.size(), 1u);
  EXPECT_EQ(config.relative_pose_factors[0].b, k[2]);
}

}  // namespace
}  // namespace vismap::fusion
