#include "pipeline/loop/relocalizer.h"

#include <gtest/gtest.h>

#include "pipeline/loop/loop_test_scene.h"

namespace vismap::loop {
namespace {

using testing::kKeyframesPerLap;

struct Fixture {
  std::vector<testing::ScenePoint> points;
  testing::LoopScene scene = testing::MakeLoopScene(kKeyframesPerLap, Rigid3d(), 6, &points);
  VocabularyTree tree;
  Fixture() {
    std::vector<TrainingDocument> docs;
    for (const auto& [id, kf] : scene.map.keyframes()) docs.push_back({kf.features[0].descriptors});
    VocabularyOptions o;
    o.branching = 8;
    o.depth = 3;
    tree = VocabularyTree::Train(docs, testing::kSceneDims, o);
  }
  // The left image's features seen from `pose` (through a scratch map).
  QueryImage View(const std::vector<testing::ScenePoint>& seen, const Rigid3d& pose, uint32_t seed) const {
    testing::LoopScene scratch;
    std::map<int, frontend::MapPointId> ids;
    std::mt19937 rng(seed);
    const frontend::KeyframeId id = testing::AddSceneKeyframe(&scratch, seen, pose, pose, &ids, &rng);
    const frontend::ImageFeatures& f = scratch.map.keyframe(id).features[0];
    return MakeQueryImage(tree, f.keypoints, f.descriptors);
  }
};

TEST(Relocalizer, LocalizesAnImageBetweenKeyframesInTheMapsGauge) {
  const Fixture fx;
  KeyframeDatabase db(&fx.tree);
  BuildKeyframeDatabase(fx.tree, fx.scene.map, &db);
  EXPECT_EQ(db.size(), kKeyframesPerLap);
  // Half-way between keyframes 12 and 13, 10 cm off the path, 3 degrees turned.
  const Rigid3d between = testing::WorldFromCameraOnCircle(2.0 * M_PI * 12.5 / kKeyframesPerLap);
  const Rigid3d truth(between.rotation * Eigen::Quaterniond(So3Exp(Eigen::Vector3d(0, 0.05, 0))),
                      between.translation + Eigen::Vector3d(0.1, 0.0, 0.0));
  const Relocalization r =
      Relocalize(fx.tree, db, fx.scene.map, fx.View(fx.points, truth, 9), RelocalizerOptions());
  ASSERT_TRUE(r.localized) << r.note;
  EXPECT_TRUE(r.keyframe.value == 12 || r.keyframe.value == 13) << r.keyframe.value;
  EXPECT_GE(r.inliers, 40);
  EXPECT_LT((r.world_from_left.translation - truth.translation).norm(), 0.03);
  EXPECT_LT(r.world_from_left.rotation.angularDistance(truth.rotation), 0.005);
}

TEST(Relocalizer, UnknownPlaceIsNotLocalized) {
  const Fixture fx;
  KeyframeDatabase db(&fx.tree);
  BuildKeyframeDatabase(fx.tree, fx.scene.map, &db);
  std::mt19937 rng(21);
  const std::vector<testing::ScenePoint> elsewhere = testing::CylinderPoints(4000, &rng);  // new descriptors
  const Relocalization r =
      Relocalize(fx.tree, db, fx.scene.map, fx.View(elsewhere, testing::WorldFromCameraOnCircle(0.3), 10),
                 RelocalizerOptions());
  EXPECT_FALSE(r.localized);
  EXPECT_NE(r.note.find("verified"), std::string::npos) << r.note;
  const Relocalization empty = Relocalize(fx.tree, db, fx.scene.map, QueryImage(), RelocalizerOptions());
  EXPECT_FALSE(empty.localized);
  EXPECT_EQ(empty.note, "the image has no features");
}

}  // namespace
}  // namespace vismap::loop
