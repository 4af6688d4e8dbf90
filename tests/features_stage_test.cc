// The features stage on six real KITTI frames: deterministic across thread counts, resumes
// after an interruption with the same bytes, skips when up to date, reads back exactly.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "datasets/dataset.h"
#include "pipeline/core/artifact.h"
#include "pipeline/core/errors.h"
#include "pipeline/stages/features_stage.h"
#include "tests/test_data.h"

namespace vismap::stages {
namespace {

std::string TinyKittiDescriptor(const std::string& kitti_dir, const std::string& scratch) {
  const std::string path = scratch + "/kitti_tiny.json";
  std::ofstream(path) << R"({"name": "kitti_tiny", "reader": "kitti", "root": ")" << kitti_dir
                      << R"(", "rate_hz": 10.0, "ground_truth": "auto",
      "robot_from_left": {"translation": [0, 0, 1.65], "quaternion_xyzw": [0.5, -0.5, 0.5, -0.5]},
      "segments": {"tiny": {"first_frame": 0, "last_frame": 5}}, "segment": "tiny"})";
  return path;
}

std::vector<std::string> FrameBytes(const std::string& run, int n) {
  std::vector<std::string> bytes;
  for (int i = 0; i < n; ++i) bytes.push_back(ReadFileBytes(FeaturesFramePath(run + "/features", i)));
  return bytes;
}

TEST(FeaturesStage, DeterministicResumableAndReadable) {
  VISMAP_REAL_DATA(kitti, "kitti/sequences/01_frames_000000-000050");
  const std::string scratch = vismap::testing::ScratchDir("features_stage");
  const std::string descriptor = TinyKittiDescriptor(kitti, scratch);
  FeaturesStageOptions options;
  options.features.surf.max_keypoints = 300;  // keeps the test short; the format is the same
  options.features.surf_keypoints = true;      // every part of the format, as on request
  options.features.patches = true;
  options.features.corner_surf_scale = 2.0;

  options.threads = 2;
  const FeaturesStageSummary two = RunFeaturesStage(descriptor, scratch + "/two", options);
  ASSERT_TRUE(two.completed);
  EXPECT_EQ(two.frames, 6);
  EXPECT_EQ(two.computed, 6);
  options.threads = 1;
  RunFeaturesStage(descriptor, scratch + "/one", options);
  const std::vector<std::string> reference = FrameBytes(scratch + "/two", 6);
  EXPECT_EQ(FrameBytes(scratch + "/one", 6), reference);

  // Interrupted after two frames: nothing final, the partial folder holds them.
  options.threads = 2;
  options.stop_after = 2;
  const FeaturesStageSummary cut = RunFeaturesStage(descriptor, scratch + "/resume", options);
  EXPECT_FALSE(cut.completed);
  EXPECT_FALSE(std::filesystem::exists(scratch + "/resume/features/manifest.json"));
  EXPECT_TRUE(std::filesystem::exists(scratch + "/resume/features.partial"));
  options.stop_after = -1;
  const FeaturesStageSummary resumed = RunFeaturesStage(descriptor, scratch + "/resume", options);
  ASSERT_TRUE(resumed.completed);
  EXPECT_EQ(resumed.reused, 2);
  EXPECT_EQ(resumed.computed, 4);
  EXPECT_EQ(FrameBytes(scratch + "/resume", 6), reference);
  EXPECT_FALSE(std::filesystem::exists(scratch + "/resume/features.partial"));

  // Up to date: skipped. A changed option recomputes.
  EXPECT_TRUE(RunFeaturesStage(descriptor, scratch + "/resume", options).skipped);
  options.features.surf.max_keypoints = 200;
  const FeaturesStageSummary changed = RunFeaturesStage(descriptor, scratch + "/resume", options);
  EXPECT_FALSE(changed.skipped);
  EXPECT_EQ(changed.computed, 6);

  // Read back: what the stage stored is what the features code computes on the image.
  const features::FrameFeatures f = ReadFeaturesFrame(scratch + "/two/features", 3);
  const auto dataset = OpenDataset(descriptor);
  cv::Mat left, right;
  dataset->LoadFrame(3, &left, &right);
  features::FeatureOptions fo;
  fo.surf.max_keypoints = 300;
  fo.surf_keypoints = fo.patches = true;
  fo.corner_surf_scale = 2.0;
  const features::CameraFeatures direct = features::ComputeCameraFeatures(left, fo);
  EXPECT_EQ(f.frame_index, 3);
  ASSERT_EQ(f.left.surf.size(), direct.surf.size());
  EXPECT_EQ(f.left.surf.size(), 300u);
  EXPECT_EQ(cv::norm(f.left.surf_descriptors, direct.surf_descriptors, cv::NORM_INF), 0.0);
  EXPECT_EQ(f.left.patches, direct.patches);
  EXPECT_EQ(cv::norm(f.left.corner_descriptors, direct.corner_descriptors, cv::NORM_INF), 0.0);
  EXPECT_TRUE(f.right.corner_descriptors.empty());  // left only: the tracker's keyframes describe the right
  EXPECT_EQ(f.left.width, 1241);

  // A corrupted frame file is a clear input error.
  {
    std::fstream io(FeaturesFramePath(scratch + "/two/features", 1), std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(100);
    io.put('\x5a');
  }
  EXPECT_THROW(ReadFeaturesFrame(scratch + "/two/features", 1), InputError);
  EXPECT_THROW(ReadFeaturesFrame(scratch + "/two/features", 99), InputError);
}

}  // namespace
}  // namespace vismap::stages
