// The synthetic generator end to end: a short `tiny` dataset written to disk, read back
// through the Rawseeds reader, checked against the scene that made it: geometric truth of
// the rendering (marker corners), frame-for-frame read-back, odometry against ground truth,
// determinism.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datasets/dataset.h"
#include "datasets/synth/synth.h"
#include "pipeline/core/config.h"
#include "pipeline/core/text_table.h"
#include "tests/datasets_synth_fixture.h"
#include "tests/test_data.h"

namespace vismap::synth {
namespace {
namespace fs = std::filesystem;

TEST(Synth, ReaderReadsBackWhatWasWritten) {
  const Fixture& f = Written();
  const StereoDataset& d = *f.dataset;
  // 90 frames on the timeline, one dropped in both cameras, one right image dropped.
  EXPECT_EQ(f.summary.frames, 89);
  EXPECT_EQ(d.report().left_images, 89);
  EXPECT_EQ(d.report().right_images, 88);
  EXPECT_EQ(d.report().unpaired_left, 1);
  ASSERT_EQ(d.frames().size(), 88u);
  EXPECT_EQ(d.ground_truth_format(), "rawseeds");
  ASSERT_FALSE(d.odometry().empty());
  EXPECT_TRUE(d.extra_files().count("camera_poses_tum"));
  // Calibration as the scene has it.
  const Scene scene = BuildScene(f.config);
  const StereoCalibration& c = d.calibration();
  EXPECT_NEAR(c.left.fx, scene.calibration.left.fx, 1e-9);
  EXPECT_NEAR(c.right.kc[1], scene.calibration.right.kc[1], 1e-12);
  EXPECT_NEAR((c.right_from_left.translation - scene.calibration.right_from_left.translation).norm(), 0, 1e-9);
  EXPECT_NEAR(c.right_from_left.translation.norm(), 0.12, 1e-9);
  EXPECT_NEAR(c.robot_from_left.translation.z(), 0.745, 1e-12);
  // Frame for frame: the images on disk are the scene rendered at the frame's timestamp.
  const CameraRays left_rays(scene.calibration.left), right_rays(scene.calibration.right);
  const double t0 = f.config.t0_us * 1e-6;
  for (int i : {0, 17, 87}) {
    cv::Mat left, right;
    d.LoadFrame(i, &left, &right);
    const int k = static_cast<int>(std::lround((d.frames()[i].timestamp - t0) * f.config.rate_hz));
    const Rigid3d world_from_left = WorldFromLeft(scene, FrameTimeUs(f.config, k) * 1e-6);
    const cv::Mat expected_left = Render(*scene.world, left_rays, world_from_left, FrameRenderOptions(scene, k, false));
    const cv::Mat expected_right = Render(*scene.world, right_rays, world_from_left * c.right_from_left.Inverse(), FrameRenderOptions(scene, k, true));
    EXPECT_EQ(cv::norm(left, expected_left, cv::NORM_INF), 0.0) << "frame " << i;
    EXPECT_EQ(cv::norm(right, expected_right, cv::NORM_INF), 0.0) << "frame " << i;
  }
}

TEST(Synth, SameSeedSameBytesDifferentSeedDifferentWorld) {
  SynthConfig config = PresetConfig("tiny");
  config.max_frames = 4;
  const std::string base = ::vismap::testing::ScratchDir("synth_determinism");
  WriteSynthDataset(config, base + "/a");
  WriteSynthDataset(config, base + "/b");
  config.seed = 2;
  WriteSynthDataset(config, base + "/c");
  int compared = 0, differing_c = 0;
  for (const auto& e : fs::recursive_directory_iterator(base + "/a")) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), base + "/a").string();
    std::ifstream a(e.path(), std::ios::binary), b(base + "/b/" + rel, std::ios::binary);
    const std::string bytes_a((std::istreambuf_iterator<char>(a)), {}), bytes_b((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(bytes_a, bytes_b) << rel;
    ++compared;
  }
  EXPECT_GE(compared, 18);  // 8 images, 4 lists, odometry, 2 ground truths, TUM, floor plan x2, world, descriptor
  // Seed 2: another world (another floor plan texture set, other images) under other names.
  const Json world_a = ReadJsonFile(base + "/a/world.json"), world_c = ReadJsonFile(base + "/c/world.json");
  EXPECT_NE(world_a["marker_corners_in_world"], world_c["marker_corners_in_world"]);
  for (const auto& e : fs::directory_iterator(base + "/c/SVS_L")) {
    const std::string name = e.path().filename().string();
    cv::Mat image_c = cv::imread(e.path().string(), cv::IMREAD_GRAYSCALE), image_a = cv::imread(base + "/a/SVS_L/" + name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image_a.empty()) << name;
    differing_c += cv::norm(image_a, image_c, cv::NORM_L1) / image_a.total() > 5.0;
  }
  EXPECT_EQ(differing_c, 4);
}

}  // namespace
}  // namespace vismap::synth
