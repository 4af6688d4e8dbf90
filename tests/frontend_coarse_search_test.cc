// PTAM's coarse stage by patches (pipeline/frontend/coarse_patch_search.h) on two views of the
// `tiny` synthetic building rendered in memory: a stereo map from the first, then the camera
// jumps 1 m forward along its optical axis in one frame (a car's step on KITTI; the map's
// points then move up to ~80 px, most far beyond the 4 px of the fine search).
#include <gtest/gtest.h>

#include <cmath>

#include "datasets/synth/synth.h"
#include "pipeline/core/errors.h"
#include "pipeline/features/corners.h"
#include "pipeline/frontend/association.h"
#include "pipeline/frontend/coarse_patch_search.h"
#include "pipeline/frontend/pose_refinement.h"
#include "pipeline/frontend/test_scene.h"
#include "pipeline/frontend/tracker.h"
#include "pipeline/stages/variant.h"

namespace vismap {
namespace {

const std::string kStereoPtam = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/stereo_ptam.json";

class CoarseSearchScene : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = std::make_unique<synth::Scene>(synth::BuildScene(synth::PresetConfig("tiny")));
    variant_ = LoadVariant(kStereoPtam);
    const StereoCalibration& c = scene_->calibration;
    rig_.left = c.left;
    rig_.right = c.right;
    rig_.right_from_left = c.right_from_left;
    // 1 s into the first 6 m straight: the corridor runs on 5 m ahead.
    world_from_a_ = synth::WorldFromLeft(*scene_, 1.0);
    a_from_b_ = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 1.0));
    frame_a_ = Render(world_from_a_, 0, 0.0);
    frame_b_ = Render(world_from_a_ * a_from_b_, 1, 0.1);
  }

  frontend::StereoFrame Render(const Rigid3d& world_from_left, int index, double timestamp) const {
    const StereoCalibration& c = scene_->calibration;
    frontend::StereoFrame frame;
    frame.index = index;
    frame.timestamp = timestamp;
    synth::RenderOptions options;  // the preset's sensor noise, one seed per image
    options.noise_seed = 2 * index + 1;
    frame.image[0] = synth::Render(*scene_->world, synth::CameraRays(c.left), world_from_left, options);
    options.noise_seed = 2 * index + 2;
    frame.image[1] = synth::Render(*scene_->world, synth::CameraRays(c.right),
                                   world_from_left * c.right_from_left.Inverse(), options);
    for (int side = 0; side < 2; ++side)
      frame.corners[side] = features::DetectCorners(frame.image[side], variant_.features.corners);
    return frame;
  }

  // Translation error [m] of a cam_from_world in the tracker's world (= camera A).
  double ErrorToB(const Rigid3d& cam_from_world) const {
    return (cam_from_world.Inverse().translation - a_from_b_.translation).norm();
  }

  std::unique_ptr<synth::Scene> scene_;
  Variant variant_;
  frontend::StereoRig rig_;
  Rigid3d world_from_a_, a_from_b_;
  frontend::StereoFrame frame_a_, frame_b_;
};

TEST_F(CoarseSearchScene, FindsTheOneMetreJumpThatTheFinePassMisses) {
  ASSERT_EQ(variant_.track.patches.coarse, "pyramid");
  frontend::Tracker tracker(rig_, variant_.track);
  ASSERT_EQ(tracker.ProcessFrame(frame_a_).status, frontend::FrameStatus::kInitialized);
  const frontend::Map& map = tracker.map();
  std::vector<frontend::MapPointId> ids;
  for (const auto& [id, p] : map.points()) ids.push_back(id);
  ASSERT_GT(ids.size(), 200u);
  const Rigid3d prior;  // the unmoved camera A: no velocity at the first frame
  const double border = 5.0;

  frontend::CoarsePatchSearch coarse(variant_.track.CoarsePatches());
  coarse.AddKeyframe(map.keyframes().begin()->first, frame_a_.image[0]);
  const frontend::CoarsePatchResult found =
      coarse.Search(map, ids, frame_b_.image[0], frame_b_.corners[0], prior, border);
  ASSERT_TRUE(found.ok);
  // Measured: 600 map points, 581 with a coarse patch, 273 patch matches, 121 RANSAC inliers,
  // the RANSAC pose 5.2 cm from B. Bounds: a third of the inliers (40, the tracker's
  // min_inliers_good) and 3x the error, a tenth of the jump the other passes miss.
  EXPECT_GE(static_cast<int>(found.matches.size()), 40);
  EXPECT_LT(ErrorToB(found.cam_from_world), 0.15);

  // The fine pass alone (4 px at level 0 around the prior) and the level-0 coarse patch pass
  // Stereo PTAM had (20 px) do not reach B. Measured: 43 and 234 matches, both refinements
  // rejected (sigma 4.5 and 22 px > 3), the pose left 1 m from B.
  const std::vector<Eigen::Vector2d> corners = frontend::CornerPixels(frame_b_.corners[0]);
  const frontend::PointGrid grid(corners, rig_.left.width, rig_.left.height);
  const std::vector<frontend::ProjectedPoint> projected =
      frontend::ProjectPoints(map, ids, prior, rig_.left, border);
  for (double radius : {variant_.track.patches.fine_radius_px, 20.0}) {
    const std::vector<frontend::Association> matches = frontend::AssociateByPatches(
        map, projected, frame_b_.image[0], corners, grid, radius, variant_.track.patches.max_mean_zmssd);
    std::vector<frontend::Correspondence2d3d> correspondences;
    for (const frontend::Association& a : matches)
      correspondences.push_back({map.point(a.id).position_in_world, a.pixel});
    Rigid3d pose = prior;
    const frontend::PoseRefinementSummary s =
        frontend::RefinePose(rig_.left, correspondences, variant_.track.pose, &pose);
    EXPECT_TRUE(!s.success || ErrorToB(pose) > 0.5) << radius << " px: error " << ErrorToB(pose);
  }
}

TEST_F(CoarseSearchScene, TrackerFollowsTheJumpOnlyWithThePyramidPass) {
  frontend::Tracker pyramid(rig_, variant_.track);
  pyramid.ProcessFrame(frame_a_);
  const frontend::FrameResult& b = pyramid.ProcessFrame(frame_b_);
  EXPECT_EQ(b.status, frontend::FrameStatus::kTracked);
  // Measured 4.9 cm from B (217 inliers, sigma 1.4 px); bound 3x.
  EXPECT_LT((b.tracked_world_from_left.translation - a_from_b_.translation).norm(), 0.15);

  // The same variant with the level-0 coarse pass of 20 px it had before.
  frontend::TrackerOptions level0 = variant_.track;
  level0.patches.coarse = "patch";
  level0.patches.coarse_radius_px = 20;
  frontend::Tracker patch(rig_, level0);
  patch.ProcessFrame(frame_a_);
  EXPECT_EQ(patch.ProcessFrame(frame_b_).status, frontend::FrameStatus::kLost);
}

// A point whose keyframes' images were never handed over has no coarse patch: nothing is
// searched, and the prior is returned untouched.
TEST(CoarsePatchSearch, WithoutKeyframeImagesThePriorIsKept) {
  frontend::Map map(frontend::testing::MakeRig());
  frontend::Keyframe kf;
  const frontend::KeyframeId k = map.AddKeyframe(kf);
  frontend::MapPoint p;
  p.position_in_world = Eigen::Vector3d(0.1, 0.2, 4.0);
  p.patch.assign(64, 100);
  p.observations = {{k, frontend::CameraSide::kLeft, Eigen::Vector2d(332.0, 264.5)}};
  const frontend::MapPointId id = map.AddPoint(p);
  const cv::Mat image(480, 640, CV_8UC1, cv::Scalar(90));
  features::Corner c;
  c.x = 332.f;
  c.y = 264.f;
  const Rigid3d prior(So3Exp(Eigen::Vector3d(0.0, 0.01, 0.0)), Eigen::Vector3d(0.0, 0.0, -0.2));
  const frontend::CoarsePatchSearch coarse;
  const frontend::CoarsePatchResult r = coarse.Search(map, {id}, image, {c}, prior, 5.0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.projected, 0);
  EXPECT_TRUE(r.matches.empty());
  EXPECT_EQ(r.cam_from_world.translation, prior.translation);
}

// The variant's level is checked where it is read: a level the pyramid cannot have is an
// input error naming the key's object.
TEST(CoarsePatchSearch, BadLevelIsAnInputError) {
  Json track = LoadVariant(kStereoPtam).TrackJson();
  track["patch_tracking"]["coarse_level"] = 9;
  frontend::TrackerOptions options;
  try {
    options.FromJson(track, "v.json");
    FAIL() << "accepted coarse_level 9";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("coarse patch search"), std::string::npos) << e.what();
  }
  frontend::CoarsePatchSearchOptions o;
  std::string error;
  EXPECT_TRUE(o.Check(&error));
  o.radius_px = 0;
  EXPECT_FALSE(o.Check(&error));
}

}  // namespace
}  // namespace vismap
