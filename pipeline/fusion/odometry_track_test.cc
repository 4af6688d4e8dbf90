#include "pipeline/fusion/odometry_track.h"

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"
#include "pipeline/fusion/test_calibration.h"

namespace vismap::fusion {
namespace {

StereoCalibration Calibration() { return testing::ForwardCamera(Eigen::Vector3d(0.2, 0.1, 0.8)); }

// The robot drives 1 m/s along x for 1 s, then turns 90 degrees left on the spot in 1 s.
std::vector<OdometrySample> Samples() {
  return {{10.0, 0.0, 0.0, 0.0}, {11.0, 1.0, 0.0, 0.0}, {12.0, 1.0, 0.0, M_PI / 2}};
}

TEST(OdometryTrack, LeftCameraMotionThroughRobotFromLeft) {
  const OdometryTrack track(Samples(), Calibration());
  EXPECT_TRUE(track.Covers(10.0));
  EXPECT_TRUE(track.Covers(12.0));
  EXPECT_FALSE(track.Covers(9.99));
  EXPECT_FALSE(track.Covers(12.01));
  Rigid3d a_from_b;
  EXPECT_FALSE(track.LeftFromLeft(9.0, 10.5, &a_from_b));
  // Half a metre forward: the optical z axis.
  ASSERT_TRUE(track.LeftFromLeft(10.0, 10.5, &a_from_b));
  EXPECT_LT((a_from_b.translation - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_LT(RotationAngle(a_from_b.rotation.toRotationMatrix()), 1e-12);
  // The 90-degree left turn on the spot: the camera 0.2 m ahead of and 0.1 m left of the
  // wheel axis swings around it; a yaw left is a rotation about the optical -y axis.
  ASSERT_TRUE(track.LeftFromLeft(11.0, 12.0, &a_from_b));
  const Rigid3d robot_from_left = Calibration().robot_from_left;
  const Rigid3d expected = robot_from_left.Inverse() *
                           Rigid3d(So3Exp(Eigen::Vector3d(0, 0, M_PI / 2)), Eigen::Vector3d::Zero()) *
                           robot_from_left;
  EXPECT_LT((a_from_b.translation - expected.translation).norm(), 1e-12);
  EXPECT_LT((a_from_b.rotation.toRotationMatrix() - So3Exp(Eigen::Vector3d(0, -M_PI / 2, 0))).norm(), 1e-12);
}

TEST(OdometryTrack, NoOverlapWithTheImagesIsOneClearError) {
  const OdometryTrack track(Samples(), Calibration());
  EXPECT_EQ(CheckOverlap(track, {9.0, 10.0, 11.5, 13.0}, "d.json"), 2);
  EXPECT_EQ(CheckOverlap(OdometryTrack(), {1.0}, "d.json"), 0);  // no odometry: vision only
  try {
    CheckOverlap(track, {100.0, 101.0}, "d.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("d.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not overlap the images"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vismap::fusion
