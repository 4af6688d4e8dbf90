#include "pipeline/fusion/synthetic_points.h"

#include <gtest/gtest.h>

#include <random>

#include "pipeline/frontend/local_ba.h"
#include "pipeline/frontend/test_scene.h"

namespace vismap::fusion {
namespace {

using frontend::CameraSide;
using frontend::KeyframeId;

// Five keyframes 0.4 m apart along a gentle curve (a robot in a corridor); the last is weak.
// The odometry says where the others are relative to it, a few centimetres off their current
// poses, so measurements through the odometry poses and through the current ones differ.
struct Scene {
  frontend::Map map{frontend::testing::MakeRig(true)};
  std::vector<KeyframeId> k;
  std::vector<Rigid3d> truth;
  std::map<KeyframeId, Rigid3d> weak_from_keyframe;  // the odometry's
  Scene() {
    truth = frontend::testing::PathPoses(5, 0.4, 0.03);
    std::mt19937 rng(4);
    for (const Rigid3d& pose : truth) {
      frontend::Keyframe kf;
      kf.world_from_left = pose;
      k.push_back(map.AddKeyframe(kf));
    }
    for (size_t i = 0; i + 1 < k.size(); ++i) {
      weak_from_keyframe[k[i]] =
          truth.back().Inverse() * truth[i] * Rigid3d::Exp(frontend::testing::RandomTwist(&rng, 0.03, 0.01));
    }
  }
  KeyframeId weak() const { return k.back(); }
};

TEST(SyntheticPoints, InFrontOfTheWeakKeyframeAndExactThroughTheOdometryPoses) {
  Scene s;
  SyntheticPointOptions options;
  options.enabled = true;
  const SyntheticPointsSummary summary = AddSyntheticPoints(s.weak(), s.weak_from_keyframe, options, &s.map);
  // Forward motion: most random points in front of the weak keyframe are seen by the one 0.4 m
  // behind it, so the 80 are found well within the draw budget.
  EXPECT_EQ(summary.points, options.max_points);
  EXPECT_EQ(static_cast<int>(s.map.points().size()), summary.points);
  const Rigid3d world_from_weak = s.map.keyframe(s.weak()).world_from_left;
  int observations = 0, differ_from_current = 0;
  for (const auto& [id, p] : s.map.points()) {
    EXPECT_TRUE(p.synthetic);
    EXPECT_EQ(p.source_keyframe, s.weak());
    const Eigen::Vector3d in_weak = world_from_weak.Inverse() * p.position_in_world;
    EXPECT_GE(in_weak.z(), options.min_depth_m - 1e-9);
    EXPECT_LE(in_weak.z(), options.max_depth_m + 1e-9);
    std::set<KeyframeId> observers;
    for (const frontend::Observation& o : p.observations) {
      observers.insert(o.keyframe);
      const Rigid3d world_from_left =
          o.keyframe == s.weak() ? world_from_weak : world_from_weak * s.weak_from_keyframe.at(o.keyframe);
      Eigen::Vector3d in_cam = world_from_left.Inverse() * p.position_in_world;
      if (o.camera == CameraSide::kRight) in_cam = s.map.rig().right_from_left * in_cam;
      ASSERT_GT(in_cam.z(), 0.0);
      const PinholeCamera& camera = s.map.rig().camera(o.camera);
      // Exact: the stored pixel is the projection through the odometry-shifted pose.
      EXPECT_LT((camera.Project(in_cam) - o.pixel).norm(), 1e-9);
      EXPECT_TRUE(camera.InImage(o.pixel));
      // ... and not through the keyframe's current pose (a few cm off): pixels apart.
      Eigen::Vector3d in_current = s.map.CameraFromWorld(o.keyframe, o.camera) * p.position_in_world;
      if (o.keyframe != s.weak()) differ_from_current += (camera.Project(in_current) - o.pixel).norm() > 0.5;
      ++observations;
    }
    EXPECT_TRUE(observers.count(s.weak()));
    EXPECT_GE(observers.size(), 2u);  // linked to at least one other keyframe
  }
  EXPECT_EQ(observations, summary.observations);
  EXPECT_GT(differ_from_current, observations / 4);
}

TEST(SyntheticPoints, DeterministicPerSeed) {
  Scene a, b, c;
  SyntheticPointOptions options;
  AddSyntheticPoints(a.weak(), a.weak_from_keyframe, options, &a.map);
  AddSyntheticPoints(b.weak(), b.weak_from_keyframe, options, &b.map);
  options.seed = 2;
  AddSyntheticPoints(c.weak(), c.weak_from_keyframe, options, &c.map);
  ASSERT_EQ(a.map.points().size(), b.map.points().size());
  auto pa = a.map.points().begin(), pb = b.map.points().begin(), pc = c.map.points().begin();
  EXPECT_EQ(pa->second.position_in_world, pb->second.position_in_world);
  EXPECT_NE(pa->second.position_in_world, pc->second.position_in_world);
}

// What the points are for: a weak keyframe pushed 10 cm / 3 deg off is pulled back by local BA
// to where the odometry puts it relative to the (fixed) previous keyframes.
TEST(SyntheticPoints, LocalBaHoldsTheWeakKeyframeWhereOdometryPutsIt) {
  Scene s;
  s.weak_from_keyframe.clear();
  for (size_t i = 0; i + 1 < s.k.size(); ++i)
    s.weak_from_keyframe[s.k[i]] = s.truth.back().Inverse() * s.truth[i];
  AddSyntheticPoints(s.weak(), s.weak_from_keyframe, SyntheticPointOptions(), &s.map);
  frontend::LocalBaConfig config;
  config.free_keyframes = {s.weak()};
  for (size_t i = 0; i + 1 < s.k.size(); ++i) config.fixed_keyframes.insert(s.k[i]);
  for (const auto& [id, p] : s.map.points()) config.points.insert(id);
  std::mt19937 rng(8);
  s.map.mutable_keyframe(s.weak()).world_from_left =
      s.truth.back() *
      Rigid3d::Exp((Eigen::Matrix<double, 6, 1>() << 0.1, -0.05, 0.05, 0.0, 0.05, 0.0).finished());
  frontend::LocalBaOptions options;
  options.max_iterations = 30;
  options.remove_outliers = false;
  // Tukey's scale comes from the median residual, which the exact fixed keyframes make ~0: the
  // weak keyframe's 10 cm would be all "outliers". The geometry alone is tested here; in the
  // tracker the points are made at the keyframe's current pose (zero residuals) and the BA
  // weighs them against real points from there.
  options.tukey_c = 1e4;
  const frontend::LocalBaSummary summary = frontend::RunLocalBundleAdjustment(config, options, &s.map);
  ASSERT_TRUE(summary.success);
  const Rigid3d error = s.truth.back().Inverse() * s.map.keyframe(s.weak()).world_from_left;
  // The points are free too, but the fixed keyframes' exact observations pin them: the weak
  // keyframe returns to the millimetre (measured ~1e-6 m).
  EXPECT_LT(error.translation.norm(), 1e-3);
  EXPECT_LT(RotationAngle(error.rotation.toRotationMatrix()), 1e-3);
}

}  // namespace
}  // namespace vismap::fusion
