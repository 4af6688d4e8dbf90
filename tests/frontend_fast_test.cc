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
#include "pipeline/loop/loop_types.h"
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

// `vismap run` of the variant into a new scratch folder, on `threads` threads; the folder.
std::string RunInto(const std::string& descriptor, const std::string& variant_path, const std::string& name,
                    int threads) {
  RunInputs in;
  in.dataset_descriptor = descriptor;
  in.variant_path = variant_path;
  in.out_dir = testing::ScratchDir(name);
  in.threads = threads;
  RunPipeline(in);
  return in.out_dir;
}

// `vismap track --force` of the variant on the run folder's cached features.
void Retrack(const std::string& descriptor, const Variant& variant, const std::string& run_dir, int threads) {
  TrackStageInputs retrack;
  retrack.dataset_descriptor = descriptor;
  retrack.variant = variant;
  retrack.run_dir = run_dir;
  retrack.force = true;
  retrack.threads = threads;
  RunTrackStage(retrack);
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
  const std::string variants = testing::ScratchDir("fast_lazy_variants");
  variant["features"]["corner_descriptors"] = "stored";  // read from the features stage's files
  const std::string stored_path = variants + "/stored.json";
  std::ofstream(stored_path) << variant.dump(2);
  variant["features"]["corner_surf_scale"] = 0.0;
  const std::string lazy_path = variants + "/lazy.json";
  std::ofstream(lazy_path) << variant.dump(2);

  RunInputs in;
  in.dataset_descriptor = descriptor;
  in.variant_path = stored_path;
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

// features.corner_descriptors "memory": the features stage hands its corner descriptors to the
// tracker beside it and writes frame files without them. The bytes of stored descriptors through
// the feed, through `vismap track` on those files with the prefetch describing (2 threads) and
// with the tracker describing (1 thread), at a fraction of the disk.
TEST(FrontendFast, CornerDescriptorsKeptInMemoryGiveTheSameBytes) {
  const std::string descriptor = RenderTiny(40, "fast_memory_data");
  Json variant = Json::parse(std::ifstream(VariantPath("surf_ptam.json")));
  ASSERT_GT(variant["features"]["corner_surf_scale"].get<double>(), 0.0);
  const std::string variants = testing::ScratchDir("fast_memory_variants");
  variant["features"]["corner_descriptors"] = "memory";
  const std::string memory_path = variants + "/memory.json";
  std::ofstream(memory_path) << variant.dump(2);
  variant["features"]["corner_descriptors"] = "stored";
  const std::string stored_path = variants + "/stored.json";
  std::ofstream(stored_path) << variant.dump(2);

  const std::string stored = RunInto(descriptor, stored_path, "fast_memory_stored", 2);
  // Features beside the tracker: the feed's path.
  const std::string memory = RunInto(descriptor, memory_path, "fast_memory_memory", 2);
  const char* files[] = {"local_ba/trajectory_frames.tum", "local_ba/map.bin", "keyframes/keyframes.bin"};
  for (const char* file : files) {
    EXPECT_EQ(ReadFileBytes(memory + "/" + file), ReadFileBytes(stored + "/" + file)) << file;
  }
  const features::FrameFeatures on_disk = stages::ReadFeaturesFrame(memory + "/features", 3);
  EXPECT_FALSE(on_disk.left.corners.empty());
  EXPECT_TRUE(on_disk.left.corner_descriptors.empty());
  EXPECT_FALSE(stages::ReadFeaturesFrame(stored + "/features", 3).left.corner_descriptors.empty());
  // Corners only on disk (bicocca: 552 -> 19 KB a frame of features); here under a fifth.
  EXPECT_LT(FolderBytes(memory + "/features") * 5, FolderBytes(stored + "/features"));
  for (int threads : {2, 1}) {
    Retrack(descriptor, LoadVariant(memory_path), memory, threads);
    for (const char* file : files) {
      EXPECT_EQ(ReadFileBytes(memory + "/" + file), ReadFileBytes(stored + "/" + file))
          << file << " " << threads;
    }
  }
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
  Retrack(descriptor, LoadVariant(VariantPath("surf_ptam_fast.json")), keyframes, 2);
  for (const char* file : files) {
    EXPECT_EQ(ReadFileBytes(keyframes + "/" + file), ReadFileBytes(every + "/" + file)) << file;
  }
}

// The loop variants take the right camera at keyframes only (2026-12-25, sixth session), with
// the coarse SURF pass on every frame, fusion, online loop closing and full BA: every output is
// that of the right camera's features from the features stage, through the feed and through
// `vismap track` on the cached features.
TEST(FrontendFast, LoopVariantTakesTheRightCameraAtKeyframesWithTheSameBytes) {
  // tiny driven twice, past lap 2's first keyframe (frame 288, revisit_loops_tiny_test.cc).
  synth::SynthConfig config = synth::PresetConfig("tiny");
  config.motion.laps = 2;
  config.max_frames = 320;
  const std::string descriptor =
      synth::WriteSynthDataset(config, testing::ScratchDir("loops_right_data")).descriptor_path;
  Json variant = Json::parse(std::ifstream(VariantPath("surf_ptam_loops.json")));
  ASSERT_EQ(variant["features"]["right_camera"], "keyframes");
  ASSERT_EQ(variant["track"]["patch_tracking"]["coarse_when"], "always");
  variant["features"].erase("right_camera");
  const std::string every_path = testing::ScratchDir("loops_right_variant") + "/every_frame.json";
  std::ofstream(every_path) << variant.dump(2);

  const std::string every = RunInto(descriptor, every_path, "loops_right_every", 2);
  const std::string keyframes =
      RunInto(descriptor, VariantPath("surf_ptam_loops.json"), "loops_right_keyframes", 2);
  const char* files[] = {"local_ba/trajectory_frames.tum", "local_ba/map.bin", "keyframes/keyframes.bin",
                         "loop_candidates/loops.json",     "full_ba/map.bin",  "eval/errors.csv"};
  for (const char* file : files) {
    EXPECT_EQ(ReadFileBytes(keyframes + "/" + file), ReadFileBytes(every + "/" + file)) << file;
  }
  // A loop was closed, so the loop detector's and full BA's bytes are covered too.
  EXPECT_GE(loop::ReadLoopsFile(keyframes + "/loop_candidates/loops.json").size(), 1u);
  EXPECT_TRUE(stages::ReadFeaturesFrame(keyframes + "/features", 0).right.corners.empty());
  Retrack(descriptor, LoadVariant(VariantPath("surf_ptam_loops.json")), keyframes, 2);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(ReadFileBytes(keyframes + "/" + files[k]), ReadFileBytes(every + "/" + files[k])) << files[k];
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
