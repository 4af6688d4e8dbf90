// Issue 12's two tracker-side levers on the `tiny` preset:
//  - corners described by the tracker where it reads them (features.corner_surf_scale 0)
//    give the bytes of descriptors read from the features stage, at a fraction of the disk;
//  - surf_ptam_fast (coarse_when "fine_fails") skips the SURF coarse pass on most frames
//    and still tracks within the end-to-end bound of SURF PTAM.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "datasets/synth/synth.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/log.h"
#include "pipeline/stages/features_stage.h"
#include "pipeline/stages/run_stage.h"
#include "pipeline/stages/track_stage.h"
#include "tests/test_data.h"

namespace vismap {
namespace {
namespace fs = std::filesystem;

std::string RenderTiny(int frames, const std::string& name) {
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.max_frames = frames;
  return synth::WriteSynthDataset(config, testing::ScratchDir(name)).descriptor_path;
}

std::string VariantPath(const std::string& file) {
  return std::string(VISMAP_SOURCE_DIR) + "/pipeline/variants/" + file;
}

uintmax_t FolderBytes(const std::string& dir) {
  uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += e.file_size();
  return bytes;
}

TEST(FrontendFast, CornersDescribedByTheTrackerGiveTheSameBytes) {
  const std::string descriptor = RenderTiny(40, "fast_lazy_data");
  Json variant = Json::parse(std::ifstream(VariantPath("surf_ptam.json")));
  ASSERT_GT(variant["features"]["corner_surf_scale"].get<double>(), 0.0);
  variant["features"]["corner_surf_scale"] = 0.0;
  const std::string lazy_path = testing::ScratchDir("fast_lazy_variant") + "/lazy.json";
  std::ofstream(lazy_path) << variant.dump(2);

  RunInputs in;
  in.dataset_descriptor = descriptor;
  in.variant_path = VariantPath("surf_ptam.json");
  in.out_dir = testing::ScratchDir("fast_lazy_stored");
  RunPipeline(in);
  const std::string stored = in.out_dir;
  in.variant_path = lazy_path;
  in.out_dir = testing::ScratchDir("fast_lazy_described");
  in.threads = 1;  // features, then track: the tracker describes on one thread here ...
  RunPipeline(in);
  const std::string described = in.out_dir;
  for (const char* file : {"local_ba/trajectory_frames.tum", "local_ba/map.bin", "keyframes/keyframes.bin"}) {
    EXPECT_EQ(ReadFileBytes(described + "/" + file), ReadFileBytes(stored + "/" + file)) << file;
  }
  // ... and on three in `vismap track`: the same bytes again.
  TrackStageInputs track;
  track.dataset_descriptor = descriptor;
  track.variant = LoadVariant(lazy_path);
  track.run_dir = described;
  track.force = true;
  track.threads = 3;
  RunTrackStage(track);
  EXPECT_EQ(ReadFileBytes(described + "/local_ba/map.bin"), ReadFileBytes(stored + "/local_ba/map.bin"));
  // Corners only on disk: measured 37 vs 537 KB a frame (bicocca); here under a fifth.
  EXPECT_LT(FolderBytes(described + "/features") * 5, FolderBytes(stored + "/features"));
}

TEST(FrontendFast, RightCornersDetectedAtKeyframesGiveTheSameBytes) {
  const std::string descriptor = RenderTiny(40, "fast_right_data");
  Json variant = Json::parse(std::ifstream(VariantPath("surf_ptam_fast.json")));
  ASSERT_EQ(variant["features"]["right_camera"], "keyframes");
  variant["features"].erase("right_camera");  // every frame's right corners from the features stage
  const std::string every_path = testing::ScratchDir("fast_right_variant") + "/every_frame.json";
  std::ofstream(every_path) << variant.dump(2);

  RunInputs in;
  in.dataset_descriptor = descriptor;
  in.variant_path = every_path;
  in.out_dir = testing::ScratchDir("fast_right_every");
  RunPipeline(in);
  const std::string every = in.out_dir;
  in.variant_path = VariantPath("surf_ptam_fast.json");
  in.out_dir = testing::ScratchDir("fast_right_keyframes");
  in.threads = 2;  // features beside the tracker: the feed's path; the right images made ahead
  const Verbosity verbosity = GetVerbosity();
  SetVerbosity(Verbosity::kVerbose);
  ::testing::internal::CaptureStderr();
  const Json m = RunPipeline(in);
  const std::string log = ::testing::internal::GetCapturedStderr();
  SetVerbosity(verbosity);
  const std::string keyframes = in.out_dir;
  // Keyframes the motion model foresaw had their right image's part made beside the tracker
  // (keyframe_inputs_ahead.h), and still the bytes below. (How many depends on timing: the first
  // one always starts.)
  EXPECT_NE(log.find("track: keyframe inputs made ahead for "), std::string::npos) << log;
  const char* files[] = {"local_ba/trajectory_frames.tum", "local_ba/map.bin", "keyframes/keyframes.bin"};
  for (const char* file : files) {
    EXPECT_EQ(ReadFileBytes(keyframes + "/" + file), ReadFileBytes(every + "/" + file)) << file;
  }
  // The tracker made keyframes, so it did detect right corners and triangulate from them.
  const Manifest track = ReadManifest(keyframes + "/local_ba", "local_ba", kLocalBaFormatVersion);
  EXPECT_GE(track.counts.at("keyframes"), 3);
  EXPECT_GT(track.counts.at("map_points"), 1000);
  // The features on disk hold no right camera: about half the bytes (measured 0.5x here).
  EXPECT_TRUE(stages::ReadFeaturesFrame(keyframes + "/features", 0).right.corners.empty());
  EXPECT_FALSE(stages::ReadFeaturesFrame(every + "/features", 0).right.corners.empty());
  EXPECT_LT(FolderBytes(keyframes + "/features") * 10, FolderBytes(every + "/features") * 6);
  // `vismap track` on those cached features (the reading path, 2 threads): the bytes again.
  TrackStageInputs retrack;
  retrack.dataset_descriptor = descriptor;
  retrack.variant = LoadVariant(VariantPath("surf_ptam_fast.json"));
  retrack.run_dir = keyframes;
  retrack.force = true;
  retrack.threads = 2;
  RunTrackStage(retrack);
  for (const char* file : files) {
    EXPECT_EQ(ReadFileBytes(keyframes + "/" + file), ReadFileBytes(every + "/" + file)) << file;
  }
}

TEST(FrontendFast, FineFirstSkipsTheCoarsePassOnMostFrames) {
  const Variant fast = LoadVariant(VariantPath("surf_ptam_fast.json"));
  ASSERT_EQ(fast.track.patches.coarse_when, "fine_fails");
  RunInputs in;
  in.dataset_descriptor = RenderTiny(80, "fast_fine_data");
  in.variant_path = VariantPath("surf_ptam_fast.json");
  in.out_dir = testing::ScratchDir("fast_fine_run");
  const Json m = RunPipeline(in);
  const Manifest track = ReadManifest(in.out_dir + "/local_ba", "local_ba", kLocalBaFormatVersion);
  EXPECT_EQ(track.counts.at("frames"), 80);
  EXPECT_EQ(track.counts.at("lost_frames"), 0);
  // Measured (seed 1): 60 of 80 frames by the fine pass alone, 13 keyframes; mean ATE 3.8 mm
  // and length ratio 1.009 (surf_ptam: 3.1 mm, 1.003). Bounds: 40 frames (two thirds of the
  // measured), SURF PTAM's end-to-end ATE bound (frontend_synth_test.cc: 15 mm, 4x the
  // measured) and the length within 2 % (twice the measured 0.9 %).
  EXPECT_GE(track.counts.at("fine_only_frames"), 40);
  EXPECT_LT(m["ate"]["mean"].get<double>(), 0.015);
  EXPECT_NEAR(m["length"]["ratio"].get<double>(), 1.0, 0.02);
}

}  // namespace
}  // namespace vismap
