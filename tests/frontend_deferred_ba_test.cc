// Local BA beside the tracker (track.local_ba.defer_frames, issue 12) on the `tiny` preset: each
// keyframe's BA solves on another thread and is applied at a fixed frame, so a tracker that
// always has to wait for it and one that never does give the same bytes; the option changes
// the trajectory (it is used) and every keyframe's BA still runs.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "pipeline/features/corners.h"
#include "pipeline/frontend/tracker.h"
#include "pipeline/stages/variant.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

constexpr int kFrames = 60;

struct TrackedRun {
  std::vector<frontend::FrameResult> results;
  std::vector<Rigid3d> anchored;  // each frame's pose after all BA
  frontend::Map map{frontend::StereoRig{}};
  size_t ba_runs = 0;
};

// `pause_ms` after each frame gives the BA beside the tracker time to finish before it is applied.
TrackedRun Track(int defer_frames, int pause_ms) {
  static const synth::SynthSummary data = [] {
    synth::SynthConfig config = synth::PresetConfig("tiny");
    config.max_frames = kFrames;
    return synth::WriteSynthDataset(config, testing::ScratchDir("deferred_ba_tiny"));
  }();
  const std::unique_ptr<StereoDataset> dataset = OpenDataset(data.descriptor_path);
  Variant variant = LoadVariant(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json");
  variant.track.local_ba_defer_frames = defer_frames;
  const StereoCalibration& c = dataset->calibration();
  frontend::Tracker tracker(frontend::StereoRig{c.left, c.right, c.right_from_left}, variant.track);
  for (int i = 0; i < kFrames; ++i) {
    frontend::StereoFrame frame;
    frame.index = dataset->frames()[i].index;
    frame.timestamp = dataset->frames()[i].timestamp;
    dataset->LoadFrame(i, &frame.image[0], &frame.image[1]);
    for (int side = 0; side < 2; ++side)
      frame.corners[side] = features::DetectCorners(frame.image[side], variant.features.corners);
    tracker.ProcessFrame(frame);
    if (pause_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
  }
  tracker.FinishPendingWork();
  TrackedRun run;
  run.results = tracker.results();
  for (const frontend::FrameResult& r : run.results) run.anchored.push_back(tracker.AnchoredPose(r));
  run.map = tracker.map();
  run.ba_runs = tracker.local_ba_summaries().size();
  return run;
}

void ExpectSamePose(const Rigid3d& a, const Rigid3d& b, int frame) {
  EXPECT_EQ(a.translation, b.translation) << "frame " << frame;
  EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs()) << "frame " << frame;
}

TEST(DeferredLocalBa, BytesDoNotDependOnHowFastItSolves) {
  const TrackedRun in_line = Track(0, 0);
  const TrackedRun waiting = Track(3, 0);  // tiny's frames track faster than a BA: the tracker waits
  const TrackedRun ahead = Track(3, 60);   // every BA done long before it is applied

  ASSERT_EQ(waiting.results.size(), static_cast<size_t>(kFrames));
  ASSERT_EQ(ahead.results.size(), waiting.results.size());
  int keyframes = 0, tracked = 0;
  for (size_t i = 0; i < waiting.results.size(); ++i) {
    const frontend::FrameResult& a = waiting.results[i];
    const frontend::FrameResult& b = ahead.results[i];
    EXPECT_EQ(a.status, b.status) << i;
    EXPECT_EQ(a.keyframe, b.keyframe) << i;
    EXPECT_EQ(a.inliers, b.inliers) << i;
    ExpectSamePose(a.world_from_left, b.world_from_left, a.index);
    ExpectSamePose(waiting.anchored[i], ahead.anchored[i], a.index);
    keyframes += a.keyframe;
    tracked += a.status == frontend::FrameStatus::kTracked;
  }
  EXPECT_GE(keyframes, 4);
  EXPECT_EQ(tracked, kFrames - 1);  // the first frame initializes
  ASSERT_EQ(waiting.map.points().size(), ahead.map.points().size());
  for (const auto& [id, p] : waiting.map.points())
    EXPECT_EQ(p.position_in_world, ahead.map.point(id).position_in_world);

  // Every keyframe's BA ran (the map's start has none), and the lag changed the result.
  EXPECT_EQ(waiting.ba_runs, static_cast<size_t>(keyframes - 1));
  EXPECT_EQ(in_line.ba_runs, waiting.ba_runs);
  double moved_m = 0.0;
  for (size_t i = 0; i < waiting.anchored.size(); ++i)
    moved_m = std::max(moved_m, (waiting.anchored[i].translation - in_line.anchored[i].translation).norm());
  EXPECT_GT(moved_m, 0.0);
}

}  // namespace
}  // namespace vismap
