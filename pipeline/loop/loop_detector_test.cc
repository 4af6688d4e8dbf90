#include "pipeline/loop/loop_detector.h"

#include <gtest/gtest.h>

#include "pipeline/core/errors.h"
#include "pipeline/loop/loop_test_scene.h"

namespace vismap::loop {
namespace {

using testing::kKeyframesPerLap;

VocabularyTree TrainOnMap(const frontend::Map& map) {
  std::vector<TrainingDocument> docs;
  for (const auto& [id, kf] : map.keyframes()) docs.push_back({kf.features[0].descriptors});
  VocabularyOptions o;
  o.branching = 8;
  o.depth = 3;
  return VocabularyTree::Train(docs, testing::kSceneDims, o);
}

std::vector<LoopQueryResult> RunDetector(const frontend::Map& map, const VocabularyTree& tree,
                                         const LoopDetectorOptions& options) {
  LoopDetector detector(&tree, options);
  std::vector<LoopQueryResult> results;
  for (const auto& [id, kf] : map.keyframes()) results.push_back(detector.AddKeyframe(map, id));
  return results;
}

// Keyframes apart on the circle, modulo a lap.
int PlaceDistance(int64_t a, int64_t b) {
  const int d = static_cast<int>(std::abs(a - b)) % kKeyframesPerLap;
  return std::min(d, kKeyframesPerLap - d);
}

TEST(LoopDetector, ClosesTheLoopOnLapTwoWithTheTrueRelativePose) {
  // Lap 2 drifted by 0.4 m and 3 degrees: the map poses alone would give a wrong relative pose.
  const Rigid3d drift(So3Exp(Eigen::Vector3d(0, 0.05, 0)), Eigen::Vector3d(0.4, 0.0, -0.3));
  const testing::LoopScene scene = testing::MakeLoopScene(45, drift, 1);
  const VocabularyTree tree = TrainOnMap(scene.map);
  const std::vector<LoopQueryResult> results = RunDetector(scene.map, tree, LoopDetectorOptions());
  int accepted = 0;
  for (const LoopQueryResult& r : results) {
    if (r.query.value < kKeyframesPerLap) {
      EXPECT_FALSE(r.accepted) << "lap 1 has no old keyframes, yet keyframe " << r.query.value << ": "
                               << r.verdict;
      for (const LoopCandidate& c : r.candidates) EXPECT_TRUE(c.recent);
      continue;
    }
    if (!r.accepted) continue;
    ++accepted;
    EXPECT_LE(PlaceDistance(r.loop.query.value, r.loop.match.value), 2)
        << r.loop.query.value << " -> " << r.loop.match.value;
    EXPECT_GE(r.loop.inliers, 40);
    EXPECT_EQ(static_cast<int>(r.loop.inlier_matches.size()), r.loop.inliers);
    // The true relative pose of the two cameras.
    const Rigid3d truth = scene.true_world_from_left[r.loop.match.value].Inverse() *
                          scene.true_world_from_left[r.loop.query.value];
    EXPECT_LT((r.loop.match_from_query.translation - truth.translation).norm(), 0.05);
    EXPECT_LT(r.loop.match_from_query.rotation.angularDistance(truth.rotation), 0.01);
    // ... which the drifted map poses do not give (the test would not see a wrong source).
    const Rigid3d from_map = scene.map.keyframe(r.loop.match).world_from_left.Inverse() *
                             scene.map.keyframe(r.loop.query).world_from_left;
    EXPECT_GT((from_map.translation - truth.translation).norm(), 0.3);
  }
  // The first lap-2 keyframes close the loop, then the separation holds the rest back:
  // 15 lap-2 keyframes, min_loop_separation 10 -> 1 or 2 loops.
  EXPECT_GE(accepted, 1);
  EXPECT_LE(accepted, 2);
  EXPECT_TRUE(results[kKeyframesPerLap].accepted || results[kKeyframesPerLap + 1].accepted)
      << results[kKeyframesPerLap].verdict;
}

TEST(LoopDetector, SimilarLookingPlaceElsewhereIsRejectedByVerification) {
  std::vector<testing::ScenePoint> points;
  testing::LoopScene scene = testing::MakeLoopScene(kKeyframesPerLap, Rigid3d(), 2, &points);
  // Far away, a place that shows the descriptors of keyframe 10's points in another layout
  // (the same posters in another corridor): each descriptor on a random point of another wall.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<testing::ScenePoint> lookalike;
  const Rigid3d place = testing::WorldFromCameraOnCircle(2.0 * M_PI * 10 / kKeyframesPerLap);
  for (frontend::MapPointId id : scene.map.PointsObservedBy(frontend::KeyframeId(10))) {
    const Eigen::Vector3d in_cam(6.0 * (u(rng) - 0.5), 4.0 * (u(rng) - 0.5), 3.0 + 4.0 * u(rng));
    lookalike.push_back({place * in_cam + Eigen::Vector3d(100, 0, 0), scene.map.point(id).descriptor});
  }
  std::map<int, frontend::MapPointId> fresh;
  const Rigid3d elsewhere(place.rotation, place.translation + Eigen::Vector3d(100, 0, 0));
  for (int k = 0; k < 3; ++k) {
    const Rigid3d pose(elsewhere.rotation, elsewhere.translation + Eigen::Vector3d(0, 0, 0.2 * k));
    testing::AddSceneKeyframe(&scene, lookalike, pose, pose, &fresh, &rng);
  }
  const VocabularyTree tree = TrainOnMap(scene.map);
  LoopDetectorOptions options;
  options.recent_keyframes = 5;  // so that keyframe 10 is "old" for the look-alikes
  const std::vector<LoopQueryResult> results = RunDetector(scene.map, tree, options);
  for (int q = kKeyframesPerLap; q < kKeyframesPerLap + 3; ++q) {
    const LoopQueryResult& r = results[q];
    ASSERT_FALSE(r.candidates.empty());
    // The tree is fooled: the look-alike's best old candidate is keyframe 10 or a neighbour ...
    bool saw_place = false;
    for (const LoopCandidate& c : r.candidates) {
      if (c.recent) continue;
      saw_place |= std::abs(c.keyframe.value - 10) <= 1;
      // ... with many descriptor matches, but no geometrically consistent pose.
      if (c.keyframe.value == 10) {
        EXPECT_GE(c.verification.matches, 40);
      }
      EXPECT_FALSE(c.verification.verified)
          << q << " vs " << c.keyframe.value << ": " << c.verification.inliers;
    }
    EXPECT_TRUE(saw_place);
    EXPECT_FALSE(r.accepted) << r.verdict;
  }
}

TEST(LoopDetector, SingleOldMatchFailsTheKbHeuristic) {
  const testing::LoopScene scene = testing::MakeLoopScene(kKeyframesPerLap + 2, Rigid3d(), 3);
  const VocabularyTree tree = TrainOnMap(scene.map);
  LoopDetectorOptions options;
  options.min_old_frames = 4;  // the revisit shows 2-3 old keyframes of the place: not enough
  options.neighbours = 4;
  for (const LoopQueryResult& r : RunDetector(scene.map, tree, options)) {
    EXPECT_FALSE(r.accepted);
    if (r.query.value == kKeyframesPerLap) {
      EXPECT_GE(r.old_verified, 1);
      EXPECT_NE(r.verdict.find("K_B group of"), std::string::npos) << r.verdict;
    }
  }
}

TEST(LoopDetector, DeterministicResults) {
  const testing::LoopScene scene = testing::MakeLoopScene(40, Rigid3d(), 4);
  const VocabularyTree tree = TrainOnMap(scene.map);
  const std::vector<LoopQueryResult> a = RunDetector(scene.map, tree, LoopDetectorOptions());
  const std::vector<LoopQueryResult> b = RunDetector(scene.map, tree, LoopDetectorOptions());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].candidates.size(), b[i].candidates.size());
    EXPECT_EQ(a[i].verdict, b[i].verdict);
    for (size_t j = 0; j < a[i].candidates.size(); ++j) {
      EXPECT_EQ(a[i].candidates[j].keyframe, b[i].candidates[j].keyframe);
      EXPECT_EQ(a[i].candidates[j].score, b[i].candidates[j].score);
      EXPECT_EQ(a[i].candidates[j].verification.inliers, b[i].candidates[j].verification.inliers);
    }
  }
}

// The candidates verified on threads (set_threads, the track stage's thread count): every
// candidate, verification and accepted loop bit for bit those of one thread.
TEST(LoopDetector, VerificationOnThreadsGivesTheOneThreadResults) {
  const testing::LoopScene scene = testing::MakeLoopScene(40, Rigid3d(), 4);
  const VocabularyTree tree = TrainOnMap(scene.map);
  auto run = [&](int threads) {
    LoopDetector detector(&tree, LoopDetectorOptions());
    detector.set_threads(threads);
    std::vector<LoopQueryResult> results;
    for (const auto& [id, kf] : scene.map.keyframes()) results.push_back(detector.AddKeyframe(scene.map, id));
    return results;
  };
  const std::vector<LoopQueryResult> one = run(1);
  int verified = 0, accepted = 0;
  for (int threads : {2, 3, 8}) {
    const std::vector<LoopQueryResult> many = run(threads);
    ASSERT_EQ(many.size(), one.size());
    for (size_t i = 0; i < one.size(); ++i) {
      EXPECT_EQ(many[i].verdict, one[i].verdict) << threads << " " << i;
      EXPECT_EQ(many[i].accepted, one[i].accepted);
      if (one[i].accepted) {
        EXPECT_EQ(many[i].loop.match, one[i].loop.match);
        EXPECT_EQ(many[i].loop.inliers, one[i].loop.inliers);
        EXPECT_EQ(many[i].loop.match_from_query.translation, one[i].loop.match_from_query.translation);
        EXPECT_EQ(many[i].loop.match_from_query.rotation.coeffs(),
                  one[i].loop.match_from_query.rotation.coeffs());
        accepted += threads == 2;
      }
      ASSERT_EQ(many[i].candidates.size(), one[i].candidates.size());
      for (size_t j = 0; j < one[i].candidates.size(); ++j) {
        const Verification& a = one[i].candidates[j].verification;
        const Verification& b = many[i].candidates[j].verification;
        EXPECT_EQ(many[i].candidates[j].keyframe, one[i].candidates[j].keyframe);
        EXPECT_EQ(b.verified, a.verified);
        EXPECT_EQ(b.matches, a.matches);
        EXPECT_EQ(b.inliers, a.inliers);
        EXPECT_EQ(b.cam_from_world.translation, a.cam_from_world.translation);
        EXPECT_EQ(b.inlier_matches, a.inlier_matches);
        verified += threads == 2 && a.verified;
      }
    }
  }
  EXPECT_GT(verified, 10);  // the verifications ran, on more than one candidate a query
  EXPECT_GT(accepted, 0);
}

// The online use (tracker_loop_closer.h): keyframes inserted unqueried before a tree existed,
// and a retraining midway, give the later queries exactly the results of the offline run
// when the tree is the same (a second, identically trained tree object).
TEST(LoopDetector, InsertAndRetrainKeepTheLaterQueries) {
  const Rigid3d drift(So3Exp(Eigen::Vector3d(0, 0.05, 0)), Eigen::Vector3d(0.4, 0.0, -0.3));
  const testing::LoopScene scene = testing::MakeLoopScene(45, drift, 1);
  const VocabularyTree tree = TrainOnMap(scene.map);
  const VocabularyTree same = TrainOnMap(scene.map);
  const std::vector<LoopQueryResult> offline = RunDetector(scene.map, tree, LoopDetectorOptions());
  LoopDetector online(&tree, LoopDetectorOptions());
  constexpr int kUnqueried = 10, kRetrainAt = 35;  // lap 1 has 30 keyframes: no loop lost
  int index = 0, accepted = 0;
  for (const auto& [id, kf] : scene.map.keyframes()) {
    if (index == kRetrainAt) online.Retrain(&same, scene.map);
    if (index < kUnqueried) {
      online.Insert(scene.map, id);
    } else {
      const LoopQueryResult r = online.AddKeyframe(scene.map, id);
      const LoopQueryResult& o = offline[index];
      ASSERT_EQ(r.candidates.size(), o.candidates.size()) << "keyframe " << id.value;
      for (size_t i = 0; i < r.candidates.size(); ++i) {
        EXPECT_EQ(r.candidates[i].keyframe, o.candidates[i].keyframe);
        EXPECT_EQ(r.candidates[i].score, o.candidates[i].score);
        EXPECT_EQ(r.candidates[i].recent, o.candidates[i].recent);
      }
      EXPECT_EQ(r.accepted, o.accepted) << "keyframe " << id.value;
      accepted += r.accepted;
    }
    ++index;
  }
  EXPECT_GE(accepted, 1);
  EXPECT_EQ(online.accepted_loops().size(), static_cast<size_t>(accepted));
}

// Online revisit queries (tracker_loop_closer.h): Probe answers as AddKeyframe would for the
// same image and inserts nothing.
TEST(LoopDetector, ProbeAnswersAsAddKeyframeAndInsertsNothing) {
  const Rigid3d drift(So3Exp(Eigen::Vector3d(0, 0.05, 0)), Eigen::Vector3d(0.4, 0.0, -0.3));
  const testing::LoopScene scene = testing::MakeLoopScene(45, drift, 1);
  const VocabularyTree tree = TrainOnMap(scene.map);
  LoopDetector detector(&tree, LoopDetectorOptions());
  int accepted = 0;
  for (const auto& [id, kf] : scene.map.keyframes()) {
    const frontend::ImageFeatures& left = kf.features[0];
    const LoopQueryResult probe =
        detector.Probe(scene.map, MakeQueryImage(tree, left.keypoints, left.descriptors), kf.frame_index,
                       kf.world_from_left);
    EXPECT_FALSE(detector.database().Has(id.value));
    const int size = detector.database().size();
    const LoopQueryResult added = detector.AddKeyframe(scene.map, id);
    EXPECT_EQ(detector.database().size(), size + 1);
    EXPECT_EQ(probe.verdict, added.verdict) << "keyframe " << id.value;
    ASSERT_EQ(probe.candidates.size(), added.candidates.size());
    for (size_t i = 0; i < probe.candidates.size(); ++i) {
      EXPECT_EQ(probe.candidates[i].keyframe, added.candidates[i].keyframe);
      EXPECT_EQ(probe.candidates[i].verification.inliers, added.candidates[i].verification.inliers);
    }
    EXPECT_EQ(probe.accepted, added.accepted);
    if (added.accepted) {
      EXPECT_EQ(probe.loop.match, added.loop.match);
      EXPECT_FALSE(probe.loop.query.valid());  // a probe is no keyframe
      EXPECT_EQ(added.loop.query, id);
    }
    accepted += added.accepted;
  }
  EXPECT_GE(accepted, 1);
}

// Map reuse makes few keyframes, so the loop separation can count metres and the recent/old
// split frames too (the scene: one frame per keyframe, 30 a lap, keyframes 0.63 m apart).
TEST(LoopDetector, SeparationInMetresAndRecencyInFrames) {
  const Rigid3d drift(So3Exp(Eigen::Vector3d(0, 0.05, 0)), Eigen::Vector3d(0.4, 0.0, -0.3));
  const testing::LoopScene scene = testing::MakeLoopScene(45, drift, 1);
  const VocabularyTree tree = TrainOnMap(scene.map);
  auto accepted_queries = [&](const LoopDetectorOptions& options) {
    std::vector<frontend::KeyframeId> queries;
    for (const LoopQueryResult& r : RunDetector(scene.map, tree, options)) {
      if (r.accepted) queries.push_back(r.query);
    }
    return queries;
  };
  // Separation: 100 keyframes holds every later loop of lap 2 back ...
  LoopDetectorOptions options;
  options.min_loop_separation = 100;
  EXPECT_EQ(accepted_queries(options).size(), 1u);
  // ... unless the camera is 2 m from the last loop's query (the chord of 4 keyframe steps).
  options.min_loop_separation_m = 2.0;
  const std::vector<frontend::KeyframeId> spaced = accepted_queries(options);
  EXPECT_GE(spaced.size(), 3u);  // 15 lap-2 keyframes
  for (size_t i = 1; i < spaced.size(); ++i) {
    EXPECT_GE((scene.map.keyframe(spaced[i]).world_from_left.translation -
               scene.map.keyframe(spaced[i - 1]).world_from_left.translation)
                  .norm(),
              2.0);
  }

  // Recency: with 100 recent keyframes every candidate is recent, no loop ...
  LoopDetectorOptions recent;
  recent.recent_keyframes = 100;
  EXPECT_TRUE(accepted_queries(recent).empty());
  // ... unless it is also 20 frames back or more (lap 1 seen from lap 2: 30 frames back).
  recent.recent_frames = 20;
  for (const LoopQueryResult& r : RunDetector(scene.map, tree, recent)) {
    for (const LoopCandidate& c : r.candidates) {
      const int back = scene.map.keyframe(r.query).frame_index - scene.map.keyframe(c.keyframe).frame_index;
      EXPECT_EQ(c.recent, back < 20) << r.query.value << " -> " << c.keyframe.value;
    }
  }
  EXPECT_FALSE(accepted_queries(recent).empty());
}

TEST(LoopDetectorOptions, UnknownKeysAndBadValuesAreErrors) {
  EXPECT_THROW(LoopDetectorOptions::FromJson(JsonFields(Json{{"neighbors", 3}}, "v.json")), InputError);
  EXPECT_THROW(LoopDetectorOptions::FromJson(JsonFields(Json{{"neighbours", 0}}, "v.json")), InputError);
  const LoopDetectorOptions o = LoopDetectorOptions::FromJson(
      JsonFields(Json{{"neighbours", 5}, {"verification", {{"min_inliers", 30}}}}, "v.json"));
  EXPECT_EQ(o.neighbours, 5);
  EXPECT_EQ(o.verification.min_inliers, 30);
  EXPECT_THROW(LoopDetectorOptions::FromJson(JsonFields(Json{{"recent_frames", -1}}, "v.json")), InputError);
  EXPECT_THROW(LoopDetectorOptions::FromJson(JsonFields(Json{{"min_loop_separation_m", -1.0}}, "v.json")),
               InputError);
}

}  // namespace
}  // namespace vismap::loop
