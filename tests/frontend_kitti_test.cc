// The KITTI slice (51 frames, ~52 m, a 98 deg turn, rectified) through track -> eval with the
// SURF PTAM and Stereo PTAM variants, and determinism of the track stage.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "pipeline/core/artifact.h"
#include "pipeline/stages/run_stage.h"
#include "pipeline/stages/track_stage.h"
#include "tests/test_data.h"

namespace vismap {
namespace {

const std::string kDescriptor = std::string(VISMAP_SOURCE_DIR) + "/datasets/descriptors/kitti_01_slice.json";
const std::string kSurfPtam = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam.json";
const std::string kStereoPtam = std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/stereo_ptam.json";

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The slice through features -> track -> eval with Sim(3), as the README's KITTI table.
RunInputs SliceRun(const std::string& variant, const std::string& dir) {
  RunInputs in;
  in.dataset_descriptor = kDescriptor;
  in.variant_path = variant;
  in.out_dir = dir;
  in.align = "sim3";
  return in;
}

// All 51 frames tracked: none lost, no re-initialization, all matched to the ground truth,
// and the Sim(3) scale in range. Measured scale 0.946 with SURF PTAM (our path 5.7 % longer
// than the slice's ground truth, peers 10-12 %), 0.940 with Stereo PTAM: a scale outside
// [0.92, 0.98] means a stereo or calibration error.
void ExpectEveryFrameTracked(const std::string& dir, const Json& metrics) {
  const Manifest track = ReadManifest(dir + "/local_ba", "local_ba", kLocalBaFormatVersion);
  EXPECT_EQ(track.counts.at("frames"), 51);
  EXPECT_EQ(track.counts.at("lost_frames"), 0);
  EXPECT_EQ(track.counts.at("reinitializations"), 0);
  EXPECT_EQ(metrics["matched"].get<int>(), 51);
  EXPECT_GT(metrics["alignment"]["scale"].get<double>(), 0.92);
  EXPECT_LT(metrics["alignment"]["scale"].get<double>(), 0.98);
}

TEST(FrontendKitti, SurfPtamTracksEveryFrameWithinTheAteBound) {
  VISMAP_REAL_DATA(slice, "kitti/sequences/01_frames_000000-000050");
  const std::string dir = testing::ScratchDir("frontend_kitti");
  const RunInputs in = SliceRun(kSurfPtam, dir);
  const Json m = RunPipeline(in);
  ExpectEveryFrameTracked(dir, m);
  // Measured 0.148 m RMSE after Sim(3) (docs/tracking.md; 0.138 before map points took the
  // newest keyframe's appearance); the bound is the target, 0.15 m.
  EXPECT_LT(m["ate"]["rmse"].get<double>(), 0.15);
  // The files a user reads.
  for (const char* f : {"/keyframes/manifest.json", "/keyframes/frames.csv",
                        "/keyframes/trajectory_frames.tum", "/local_ba/trajectory_keyframes.tum",
                        "/local_ba/map.ply", "/local_ba/map.bin", "/eval/metrics.json", "/run.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + f)) << f;
  }
  // Resumable: a second run skips the track stage and leaves its outputs untouched.
  const std::string before = Slurp(dir + "/local_ba/trajectory_frames.tum");
  RunPipeline(in);
  EXPECT_EQ(Slurp(dir + "/local_ba/trajectory_frames.tum"), before);
  EXPECT_NE(Slurp(dir + "/run.json").find("skipped (manifest matches)"), std::string::npos);
}

// Stereo PTAM (patches only, no SURF) on the car's 1 m a frame: PTAM's coarse stage at pyramid
// level 2 (coarse_patch_search.h). Before it every frame after the first was lost (40 lost,
// a re-initialization every 5 frames, SE(3) RMSE 14.0 m; docs/tracking.md).
TEST(FrontendKitti, StereoPtamTracksTheSliceWithoutSurf) {
  VISMAP_REAL_DATA(slice, "kitti/sequences/01_frames_000000-000050");
  const std::string dir = testing::ScratchDir("frontend_kitti_stereo");
  const RunInputs in = SliceRun(kStereoPtam, dir);
  const Json m = RunPipeline(in);
  ExpectEveryFrameTracked(dir, m);
  // Measured 0.157 m RMSE after Sim(3); the neighbouring settings (RANSAC threshold 4-8 px,
  // level 1 or 2, radius 80-120 px, rotation pre-alignment on or off) gave 0.137-0.185 m
  // (docs/tracking.md). Bound 0.30 m: about 2x the measurement, below the 0.5 m.
  EXPECT_LT(m["ate"]["rmse"].get<double>(), 0.30);
}

// Same input, configuration and (one) thread -> the same bytes, for both variants: the SURF
// coarse pass and local BA (SURF PTAM), the pyramid coarse pass with its retries (Stereo PTAM).
TEST(FrontendKitti, TwoRunsGiveIdenticalTrajectories) {
  VISMAP_REAL_DATA(slice, "kitti/sequences/01_frames_000000-000050");
  for (const std::string& variant : {kSurfPtam, kStereoPtam}) {
    std::string outputs[2];
    for (int run = 0; run < 2; ++run) {
      TrackStageInputs in;
      in.dataset_descriptor = kDescriptor;
      in.variant = LoadVariant(variant);
      in.run_dir = testing::ScratchDir("frontend_determinism_" + std::to_string(run));
      in.max_frames = 8;
      RunTrackStage(in);
      outputs[run] = Slurp(in.run_dir + "/local_ba/trajectory_frames.tum") +
                     Slurp(in.run_dir + "/keyframes/trajectory_frames.tum") +
                     Slurp(in.run_dir + "/local_ba/map.ply") + Slurp(in.run_dir + "/local_ba/map.bin");
    }
    EXPECT_GT(outputs[0].size(), 1000u) << variant;
    EXPECT_TRUE(outputs[0] == outputs[1]) << variant;
  }
}

// Every KITTI frame is a keyframe, so from the third on each frame's keyframe inputs (its right
// image and corners, both sides' descriptors with surf_ptam_fast) are made beside the tracker
// while it tracks the frame before (keyframe_inputs_ahead.h): the bytes of the one-thread run,
// which makes them at the keyframe.
TEST(FrontendKitti, KeyframeInputsMadeAheadGiveTheOneThreadBytes) {
  VISMAP_REAL_DATA(slice, "kitti/sequences/01_frames_000000-000050");
  std::string outputs[2];
  for (int threads : {1, 2}) {
    RunInputs in = SliceRun(std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/surf_ptam_fast.json",
                            testing::ScratchDir("frontend_kitti_ahead_" + std::to_string(threads)));
    in.threads = threads;
    in.max_frames = 12;
    RunPipeline(in);
    const Manifest track = ReadManifest(in.out_dir + "/local_ba", "local_ba", kLocalBaFormatVersion);
    EXPECT_EQ(track.counts.at("keyframes"), 12) << threads;
    outputs[threads - 1] = Slurp(in.out_dir + "/local_ba/trajectory_frames.tum") +
                           Slurp(in.out_dir + "/keyframes/trajectory_frames.tum") +
                           Slurp(in.out_dir + "/keyframes/keyframes.bin") +
                           Slurp(in.out_dir + "/local_ba/map.bin");
  }
  EXPECT_GT(outputs[0].size(), 100000u);
  EXPECT_TRUE(outputs[1] == outputs[0]);
}

}  // namespace
}  // namespace vismap
