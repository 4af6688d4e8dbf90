#include "pipeline/frontend/motion_model.h"

#include <gtest/gtest.h>

namespace vismap::frontend {
namespace {

Rigid3d PoseAt(double t) {  // constant body twist: 1 m/s forward, 0.2 rad/s yaw
  Eigen::Matrix<double, 6, 1> xi;
  xi << 0.0, 0.0, 1.0, 0.0, 0.2, 0.0;
  return Rigid3d::Exp(xi * t);
}

TEST(MotionModel, VelocityDecaysTowardsTheMeasurementByHalves) {
  DecayingVelocityModel model;
  model.Update(0.0, PoseAt(0.0));
  model.Update(0.1, PoseAt(0.1));
  // v_1 = 0.5 * 0 + 0.5 * v: half the true speed after one step, 3/4 after two, 7/8 ...
  EXPECT_NEAR(model.velocity()(2), 0.5, 1e-9);
  model.Update(0.2, PoseAt(0.2));
  EXPECT_NEAR(model.velocity()(2), 0.75, 1e-9);
  EXPECT_NEAR(model.velocity()(4), 0.15, 1e-9);
  for (int i = 3; i < 30; ++i) model.Update(0.1 * i, PoseAt(0.1 * i));
  const Rigid3d predicted = model.Predict(3.0);
  const Rigid3d error = predicted.Inverse() * PoseAt(3.0);
  EXPECT_LT(error.translation.norm(), 1e-6);
  EXPECT_LT(RotationAngle(error.rotation.toRotationMatrix()), 1e-6);
}

TEST(MotionModel, UsesTimestampsAcrossDroppedFrames) {
  DecayingVelocityModel model;
  for (int i = 0; i < 40; ++i) model.Update(0.1 * i, PoseAt(0.1 * i));
  // Frames 40-42 dropped: predicting frame 43 extrapolates over 0.4 s, not one frame.
  const Rigid3d predicted = model.Predict(4.3);
  EXPECT_LT((predicted.translation - PoseAt(4.3).translation).norm(), 1e-6);
  // A long gap is capped at max_extrapolation_s (1 s by default).
  EXPECT_LT((model.Predict(13.9).translation - model.Predict(4.9).translation).norm(), 1e-9);
}

TEST(MotionModel, OutOfOrderFrameDoesNotCorruptVelocity) {
  DecayingVelocityModel model;
  for (int i = 0; i < 20; ++i) model.Update(0.1 * i, PoseAt(0.1 * i));
  const Eigen::Matrix<double, 6, 1> before = model.velocity();
  EXPECT_FALSE(model.Update(1.85, PoseAt(1.85)));
  EXPECT_EQ(model.velocity(), before);
  EXPECT_DOUBLE_EQ(model.last_timestamp(), 1.9);
  EXPECT_TRUE(model.Update(2.0, PoseAt(2.0)));
}

TEST(MotionModel, ResetForgetsEverything) {
  DecayingVelocityModel model;
  model.Update(0.0, PoseAt(0.0));
  model.Update(0.1, PoseAt(0.1));
  model.Reset();
  EXPECT_FALSE(model.has_pose());
  EXPECT_TRUE(model.velocity().isZero());
}

}  // namespace
}  // namespace vismap::frontend
