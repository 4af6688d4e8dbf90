#include "pipeline/frontend/map.h"

#include <gtest/gtest.h>

#include "pipeline/frontend/test_scene.h"

namespace vismap::frontend {
namespace {

TEST(Map, KeyframeIdsAreSequentialAndRightPoseFollowsExtrinsic) {
  Map map(testing::MakeRig());
  Keyframe kf;
  kf.world_from_left = Rigid3d(So3Exp(Eigen::Vector3d(0.0, 0.3, 0.0)), Eigen::Vector3d(1.0, 0.0, 2.0));
  const KeyframeId a = map.AddKeyframe(kf);
  const KeyframeId b = map.AddKeyframe(kf);
  EXPECT_EQ(a.value, 0);
  EXPECT_EQ(b.value, 1);
  // A point in the left camera frame maps to the right camera frame through right_from_left.
  const Eigen::Vector3d p_in_left(0.5, -0.2, 4.0);
  const Eigen::Vector3d p_in_world = map.WorldFromCamera(a, CameraSide::kLeft) * p_in_left;
  const Eigen::Vector3d p_in_right = map.CameraFromWorld(a, CameraSide::kRight) * p_in_world;
  EXPECT_LT((p_in_right - (p_in_left + Eigen::Vector3d(-0.12, 0.0, 0.0))).norm(), 1e-12);
}

TEST(Map, ObservationsStaySortedUniqueAndIndexed) {
  Map map(testing::MakeRig());
  const KeyframeId k0 = map.AddKeyframe(Keyframe());
  const KeyframeId k1 = map.AddKeyframe(Keyframe());
  MapPoint p;
  p.observations = {{k1, CameraSide::kRight, {1, 2}}, {k0, CameraSide::kLeft, {3, 4}}};
  const MapPointId id = map.AddPoint(p);
  EXPECT_EQ(map.num_observations(), 2);
  EXPECT_FALSE(map.AddObservation(id, {k1, CameraSide::kRight, {5, 6}}));
  EXPECT_TRUE(map.AddObservation(id, {k1, CameraSide::kLeft, {5, 6}}));
  const auto& obs = map.point(id).observations;
  ASSERT_EQ(obs.size(), 3u);
  EXPECT_EQ(obs[0].keyframe, k0);
  EXPECT_EQ(obs[1].camera, CameraSide::kLeft);
  EXPECT_EQ(obs[2].camera, CameraSide::kRight);
  EXPECT_EQ(map.PointsObservedBy(k1).count(id), 1u);

  // The index forgets a keyframe only when both of its cameras stopped observing the point.
  EXPECT_TRUE(map.RemoveObservation(id, k1, CameraSide::kLeft));
  EXPECT_EQ(map.PointsObservedBy(k1).count(id), 1u);
  EXPECT_TRUE(map.RemoveObservation(id, k1, CameraSide::kRight));
  EXPECT_EQ(map.PointsObservedBy(k1).count(id), 0u);
  EXPECT_FALSE(map.RemoveObservation(id, k1, CameraSide::kRight));
  EXPECT_EQ(map.num_observations(), 1);

  EXPECT_THROW(map.RemoveKeyframe(k0), std::logic_error);  // still observed
  map.RemovePoint(id);
  EXPECT_FALSE(map.HasPoint(id));
  map.RemoveKeyframe(k1);
  EXPECT_FALSE(map.HasKeyframe(k1));
  EXPECT_EQ(map.num_observations(), 0);
  EXPECT_TRUE(map.PointsObservedBy(k0).empty());
}

// Each stored observation carries its pixel undistorted onto the ideal pinhole of its own
// camera (local BA reads it instead of undistorting every window again).
TEST(Map, ObservationsCarryTheirUndistortedPixel) {
  StereoRig rig = testing::MakeRig();
  rig.left.kc = {-0.28, 0.09, 0.001, -0.0005, 0.0};
  rig.right.kc = {0.12, -0.03, 0.0, 0.002, 0.0};
  Map map(rig);
  const KeyframeId k = map.AddKeyframe(Keyframe());
  MapPoint p;
  p.observations = {{k, CameraSide::kLeft, {40.5, 30.25}}, {k, CameraSide::kRight, {600.0, 410.0}}};
  const MapPointId id = map.AddPoint(p);
  for (const Observation& o : map.point(id).observations) {
    const PinholeCamera& camera = rig.camera(o.camera);
    const Eigen::Vector2d expected = camera.NormalizedToPixelIdeal(camera.PixelToNormalized(o.pixel));
    EXPECT_EQ(o.ideal_pixel, expected) << CameraSideName(o.camera);  // the same computation, bit for bit
    EXPECT_GT((o.ideal_pixel - o.pixel).norm(), 1.0);  // distortion moved it: not the raw pixel copied
    EXPECT_LT((camera.Project(camera.PixelToNormalized(o.pixel).homogeneous()) - o.pixel).norm(), 1e-9);
  }
}

TEST(Map, LastKeyframesOldestFirst) {
  Map map(testing::MakeRig());
  for (int i = 0; i < 5; ++i) map.AddKeyframe(Keyframe());
  const std::vector<KeyframeId> last = map.LastKeyframes(3);
  ASSERT_EQ(last.size(), 3u);
  EXPECT_EQ(last[0].value, 2);
  EXPECT_EQ(last[2].value, 4);
  EXPECT_EQ(map.LastKeyframes(10).size(), 5u);
}

// The id index points into the containers: a copy must look up its own elements, a moved-to
// map the moved ones, and removed or never-made ids are unknown.
TEST(Map, LookupsByIdSurviveCopiesMovesAndRemovals) {
  Map map(testing::MakeRig());
  const KeyframeId k0 = map.AddKeyframe(Keyframe());
  MapPoint p;
  p.position_in_world = Eigen::Vector3d(1, 2, 3);
  p.observations = {{k0, CameraSide::kLeft, {3, 4}}};
  const MapPointId a = map.AddPoint(p);
  const MapPointId b = map.AddPoint(p);
  Map copy = map;
  map.mutable_point(a).position_in_world.x() = 10;
  map.RemovePoint(b);
  EXPECT_EQ(copy.point(a).position_in_world.x(), 1);  // its own element, not the original's
  EXPECT_TRUE(copy.HasPoint(b));
  EXPECT_FALSE(map.HasPoint(b));
  EXPECT_THROW(map.point(b), std::logic_error);
  EXPECT_FALSE(map.HasPoint(MapPointId(2)));   // never made
  EXPECT_FALSE(map.HasPoint(MapPointId(-1)));  // invalid
  EXPECT_FALSE(map.HasKeyframe(KeyframeId(5)));
  Map assigned(testing::MakeRig());
  assigned = copy;
  copy.mutable_point(b).position_in_world.y() = 20;
  EXPECT_EQ(assigned.point(b).position_in_world.y(), 2);
  const Map moved = std::move(map);
  EXPECT_EQ(moved.point(a).position_in_world.x(), 10);
  EXPECT_EQ(&moved.keyframe(k0), &moved.keyframes().at(k0));
  // Ids keep counting after a copy.
  EXPECT_EQ(assigned.AddPoint(p).value, 2);
  EXPECT_EQ(assigned.point(MapPointId(2)).observations.size(), 1u);
}

TEST(Map, ObservationOfUnknownKeyframeIsAnInvariantViolation) {
  Map map(testing::MakeRig());
  MapPoint p;
  p.observations = {{KeyframeId(7), CameraSide::kLeft, {0, 0}}};
  EXPECT_THROW(map.AddPoint(p), std::logic_error);
}

}  // namespace
}  // namespace vismap::frontend
